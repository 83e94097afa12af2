#include "splitloop/results/metrics.hpp"

#include <algorithm>
#include <cmath>

#include "splitloop/dynamics/units.hpp"

namespace splitloop::results {

Distribution distribution(std::vector<double> v) {
  Distribution d;
  d.count = v.size();
  if (v.empty()) return d;
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  d.mean = sum / static_cast<double>(v.size());
  const auto at = [&](double p) {
    const double rank = p * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(rank);
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (rank - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  d.p50 = at(0.5);
  d.p99 = at(0.99);
  d.max = v.back();
  return d;
}

Vec display_scale(const node::RunLog& log) {
  Vec s(log.n);
  for (int i = 0; i < log.n; ++i)
    s[i] = dynamics::display_unit(joint_type(log, i), dynamics::Dim::kPosition).per_si;
  return s;
}

Metrics compute_metrics(const node::RunRecord& r, double settling_s) {
  const node::RunLog& log = r.log;
  const int n = log.n;
  const std::size_t N = log.rows();
  Metrics m;
  m.samples = N;
  m.types = log.types;
  const Vec scale = display_scale(log);
  Vec sum2 = Vec::Zero(n), sum2_settled = Vec::Zero(n), max_abs = Vec::Zero(n);
  Vec chatter = Vec::Zero(n), torque2 = Vec::Zero(n);
  std::size_t settled = 0;
  for (std::size_t k = 0; k < N; ++k) {
    const bool after = log.t[k] >= settling_s;
    settled += after;
    for (int i = 0; i < n; ++i) {
      const std::size_t at = k * static_cast<std::size_t>(n) + static_cast<std::size_t>(i);
      const double e = (log.qd[at] - log.q[at]) * scale[i];
      if (!std::isfinite(e) || !std::isfinite(log.u[at])) m.finite = false;
      sum2[i] += e * e;
      if (after) sum2_settled[i] += e * e;
      max_abs[i] = std::max(max_abs[i], std::abs(e));
      torque2[i] += log.u[at] * log.u[at];
      if (k >= 2) {
        const double d2 = log.u[at] - 2.0 * log.u[at - n] + log.u[at - 2 * n];
        chatter[i] += d2 * d2;
      }
    }
  }
  const auto root = [](const Vec& s, std::size_t count) {
    return count > 1 ? Vec((s / static_cast<double>(count - 1)).cwiseSqrt())
                     : Vec(Vec::Zero(s.size()));
  };
  m.rms_deg = root(sum2, N);  // eq. 20: N - 1
  m.rms_settled_deg = root(sum2_settled, settled);
  m.max_abs_deg = max_abs;
  m.chattering_nm =
      N > 2 ? Vec((chatter / static_cast<double>(N - 2)).cwiseSqrt()) : Vec(Vec::Zero(n));
  m.rms_torque_nm = N > 0 ? Vec((torque2 / static_cast<double>(N)).cwiseSqrt()) : Vec(Vec::Zero(n));
  m.command_age_ms = distribution(r.tick_age_ms);
  m.uplink = r.uplink;
  m.downlink = r.downlink;
  m.saturated_writes = r.plant.saturated_writes;
  m.end_stop_hits = r.plant.end_stop_hits;
  m.first_end_stop_s = r.plant.first_end_stop_t >= 0 ? to_seconds(r.plant.first_end_stop_t) : -1;
  m.first_end_stop_joint = r.plant.first_end_stop_joint;
  m.rejected_writes = r.plant.rejected_writes;
  m.controller_faults = r.controller_faults();
  m.rc = r.rc;
  m.safety = r.safety;
  if (!r.model_term_error.empty()) {
    const std::size_t rows = r.model_term_error.size() / static_cast<std::size_t>(n);
    m.model_term_error_rms_nm = Vec::Zero(n);
    m.model_term_error_p99_nm = Vec::Zero(n);
    for (int i = 0; i < n; ++i) {
      std::vector<double> col(rows);
      double s2 = 0;
      for (std::size_t k = 0; k < rows; ++k) {
        col[k] = r.model_term_error[k * n + i];
        s2 += col[k] * col[k];
      }
      m.model_term_error_rms_nm[i] = std::sqrt(s2 / static_cast<double>(rows));
      m.model_term_error_p99_nm[i] = distribution(std::move(col)).p99;
    }
  }
  return m;
}

}  // namespace splitloop::results
