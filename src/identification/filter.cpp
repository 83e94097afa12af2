#include "splitloop/identification/filter.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

#include "splitloop/core/error.hpp"

namespace splitloop::identification {

Butterworth::Butterworth(int order, double cutoff_hz, double rate_hz)
    : cutoff_hz_(cutoff_hz), rate_hz_(rate_hz), order_(order) {
  if (order < 2 || order > 8 || order % 2 != 0)
    throw Error(expected_found("Butterworth order", "2, 4, 6 or 8", cat(order)));
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw Error(expected_found("sample rate", "> 0 [Hz]", cat(rate_hz)));
  if (!(cutoff_hz > 0.0) || !(cutoff_hz < rate_hz / 2.0))
    throw Error(expected_found("cutoff frequency", cat("in (0, ", rate_hz / 2.0, ") Hz (Nyquist)"),
                               cat(cutoff_hz, " Hz")));
  const double K = std::tan(M_PI * cutoff_hz / rate_hz);  // pre-warped
  for (int k = 1; k <= order / 2; ++k) {
    // analog pole pair s^2 + c s + 1, c = 2 sin((2k - 1) pi / (2 N))
    const double c = 2.0 * std::sin((2.0 * k - 1.0) * M_PI / (2.0 * order));
    const double d = 1.0 + c * K + K * K;
    Biquad q;
    q.b0 = K * K / d;
    q.b1 = 2.0 * q.b0;
    q.b2 = q.b0;
    q.a1 = 2.0 * (K * K - 1.0) / d;
    q.a2 = (1.0 - c * K + K * K) / d;
    sections_.push_back(q);
  }
}

double Butterworth::gain(double f_hz) const noexcept {
  const std::complex<double> z = std::polar(1.0, 2.0 * M_PI * f_hz / rate_hz_);
  const std::complex<double> zi = 1.0 / z, zi2 = zi * zi;
  std::complex<double> h = 1.0;
  for (const Biquad& q : sections_)
    h *= (q.b0 + q.b1 * zi + q.b2 * zi2) / (1.0 + q.a1 * zi + q.a2 * zi2);
  return std::abs(h);
}

void Butterworth::pass(std::vector<double>& x) const noexcept {
  if (x.empty()) return;
  for (const Biquad& q : sections_) {
    // start in the steady state of the first value (unit DC gain)
    const double c = x.front();
    double z2 = (q.b2 - q.a2) * c;
    double z1 = (q.b1 - q.a1) * c + z2;
    for (double& v : x) {
      const double in = v;
      const double y = q.b0 * in + z1;
      z1 = q.b1 * in - q.a1 * y + z2;
      z2 = q.b2 * in - q.a2 * y;
      v = y;
    }
  }
}

void Butterworth::filtfilt(std::vector<double>& x, int pad) const {
  const auto n = static_cast<int>(x.size());
  if (n < 2) return;
  if (pad < 0) pad = static_cast<int>(std::ceil(3.0 * rate_hz_ / cutoff_hz_));
  pad = std::min(pad, n - 1);
  std::vector<double> e;
  e.reserve(static_cast<std::size_t>(n + 2 * pad));
  // odd reflection about each end keeps the value and the slope there
  for (int i = pad; i >= 1; --i) e.push_back(2.0 * x.front() - x[static_cast<std::size_t>(i)]);
  e.insert(e.end(), x.begin(), x.end());
  for (int i = 1; i <= pad; ++i)
    e.push_back(2.0 * x.back() - x[static_cast<std::size_t>(n - 1 - i)]);
  pass(e);
  std::reverse(e.begin(), e.end());
  pass(e);
  std::reverse(e.begin(), e.end());
  std::copy(e.begin() + pad, e.begin() + pad + n, x.begin());
}

void Butterworth::filtfilt(std::vector<double>& table, int stride, int col) const {
  const std::size_t rows = table.size() / static_cast<std::size_t>(stride);
  std::vector<double> x(rows);
  for (std::size_t k = 0; k < rows; ++k)
    x[k] = table[k * static_cast<std::size_t>(stride) + static_cast<std::size_t>(col)];
  filtfilt(x);
  for (std::size_t k = 0; k < rows; ++k)
    table[k * static_cast<std::size_t>(stride) + static_cast<std::size_t>(col)] = x[k];
}

void differentiate(const std::vector<double>& table, int stride, int col, double h,
                   std::vector<double>& d1, std::vector<double>& d2) {
  const std::size_t rows = table.size() / static_cast<std::size_t>(stride);
  d1.assign(rows, 0.0);
  d2.assign(rows, 0.0);
  if (rows < 3) return;
  const auto at = [&](std::size_t k) {
    return table[k * static_cast<std::size_t>(stride) + static_cast<std::size_t>(col)];
  };
  for (std::size_t k = 1; k + 1 < rows; ++k) {
    d1[k] = (at(k + 1) - at(k - 1)) / (2.0 * h);
    d2[k] = (at(k + 1) - 2.0 * at(k) + at(k - 1)) / (h * h);
  }
  // second-order one-sided at the ends
  d1[0] = (-3.0 * at(0) + 4.0 * at(1) - at(2)) / (2.0 * h);
  d1[rows - 1] = (3.0 * at(rows - 1) - 4.0 * at(rows - 2) + at(rows - 3)) / (2.0 * h);
  d2[0] = d2[1];
  d2[rows - 1] = d2[rows - 2];
}

}  // namespace splitloop::identification
