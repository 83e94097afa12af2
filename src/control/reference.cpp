#include "splitloop/control/reference.hpp"

#include <algorithm>
#include <cmath>

#include "splitloop/core/error.hpp"

namespace splitloop::control {

Smoothstep smoothstep(double x) noexcept {
  if (x <= 0.0) return {0.0, 0.0, 0.0, 0.0};
  if (x >= 1.0) return {1.0, 0.0, 0.0, 0.0};
  const double x2 = x * x, x3 = x2 * x;
  return {x3 * (10.0 - 15.0 * x + 6.0 * x2), 30.0 * x2 * (1.0 - x) * (1.0 - x),
          60.0 * x * (1.0 - x) * (1.0 - 2.0 * x), 60.0 * (1.0 - 6.0 * x + 6.0 * x2)};
}

double smoothstep_integral(double x) noexcept {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 0.5 + (x - 1.0);  // the integral over [0, 1] is 1/2
  const double x4 = x * x * x * x;
  return x4 * (2.5 - 3.0 * x + x * x);  // x^6 - 3 x^5 + 2.5 x^4
}

std::string to_string(ReferenceType t) { return std::string(name_of(kReferenceTypeNames, t)); }

Reference::Reference(ReferenceSpec spec) : spec_(std::move(spec)) {
  const auto n = spec_.base.size();
  if (n == 0) throw Error(expected_found("reference base", "one value per joint", "none"));
  if (spec_.type == ReferenceType::kTrajectory) {
    const std::string source = spec_.source.empty() ? "reference trajectory" : spec_.source;
    table_ = std::make_shared<const JerkTable>(
        spec_.waypoint_times.empty()
            ? JerkTable::rest_to_rest(spec_.waypoints, static_cast<int>(n), spec_.limits, source)
            : JerkTable::spline(spec_.waypoints, spec_.waypoint_times, static_cast<int>(n),
                                spec_.limits, source));
    spec_.amplitude = Vec::Zero(n);  // not used
    if (spec_.smooth_s != 0.0)
      throw Error(expected_found("reference smooth_s",
                                 "0 for a trajectory (it is smooth by construction)",
                                 cat(spec_.smooth_s)));
  }
  if (spec_.type == ReferenceType::kFourier) {
    const auto L = static_cast<std::size_t>(std::max(spec_.harmonics, 0));
    if (spec_.harmonics < 1)
      throw Error(expected_found("reference harmonics", ">= 1", cat(spec_.harmonics)));
    for (const auto* c : {&spec_.fourier_a, &spec_.fourier_b}) {
      if (c->size() != static_cast<std::size_t>(n) * L)
        throw Error(
            expected_found(c == &spec_.fourier_a ? "reference fourier_a" : "reference fourier_b",
                           cat(n, " x ", L, " coefficients"), cat(c->size())));
      for (double x : *c)
        if (!std::isfinite(x))
          throw Error(expected_found("reference Fourier coefficients", "finite values", cat(x)));
    }
    if (!(spec_.frequency_hz > 0.0) || !std::isfinite(spec_.frequency_hz))
      throw Error(expected_found("reference frequency_hz", "> 0", cat(spec_.frequency_hz)));
    if (spec_.smooth_s != 0.0)
      throw Error(expected_found("reference smooth_s",
                                 "0 for a Fourier series (it starts at rest by its coefficients)",
                                 cat(spec_.smooth_s)));
    spec_.amplitude = Vec::Zero(n);  // not used
  }
  if (spec_.amplitude.size() != n)
    throw Error(expected_found("reference amplitude", cat(n, " values (one per joint)"),
                               cat(spec_.amplitude.size())));
  if (!all_finite(spec_.base) || !all_finite(spec_.amplitude))
    throw Error(expected_found("reference", "finite base and amplitude", "NaN/Inf"));
  if (!(spec_.smooth_s >= 0.0) || !std::isfinite(spec_.smooth_s))
    throw Error(expected_found("reference smooth_s", ">= 0 [s]", cat(spec_.smooth_s)));
  if (spec_.type == ReferenceType::kSin &&
      (!(spec_.frequency_hz > 0.0) || !std::isfinite(spec_.frequency_hz)))
    throw Error(expected_found("reference frequency_hz", "> 0", cat(spec_.frequency_hz)));
  if (spec_.type == ReferenceType::kSpline) {
    if (!(spec_.period_s > 0.0) || !std::isfinite(spec_.period_s))
      throw Error(expected_found("reference period_s", "> 0", cat(spec_.period_s)));
    // corners at 1, 3, 4 s of a 6 s period (eq. 19), scaled with the period
    if (spec_.smooth_s > spec_.period_s / 6.0)
      throw Error(expected_found(
          "reference smooth_s",
          cat("<= period/6 = ", spec_.period_s / 6.0, " s (blends must not overlap)"),
          cat(spec_.smooth_s)));
  }
  if (spec_.type == ReferenceType::kStep && !std::isfinite(spec_.step_time_s))
    throw Error(expected_found("reference step_time_s", "a finite time", cat(spec_.step_time_s)));
}

namespace {

/// Velocity profile of eq. 19 in units of A: +1 on [0,1), 0 on [1,3), -1 on
/// [3,4), 0 on [4,6), scaled to the period. Each corner c has time t_c and
/// velocity jump dv_c (in units of A).
struct Corner {
  double t, dv;
};
constexpr Corner kCorners[] = {{0.0, 1.0}, {1.0, -1.0}, {3.0, -1.0}, {4.0, 1.0}};

}  // namespace

void Reference::sample(TimeNs t_ns, ReferenceSample& out) const noexcept {
  const int n = size();
  out.q.resize(n);
  out.v.resize(n);
  out.a.resize(n);
  out.j.resize(n);
  const double t = to_seconds(t_ns);
  const double T = spec_.smooth_s;
  switch (spec_.type) {
    case ReferenceType::kTrajectory:
      table_->sample(t, out);
      break;
    case ReferenceType::kStep: {
      double s = 1.0, d1 = 0.0, d2 = 0.0, d3 = 0.0;
      if (T > 0.0) {
        const Smoothstep ss = smoothstep((t - spec_.step_time_s) / T);
        s = ss.s;
        d1 = ss.d1 / T;
        d2 = ss.d2 / (T * T);
        d3 = ss.d3 / (T * T * T);
      } else if (t < spec_.step_time_s) {
        s = 0.0;
      }
      for (int i = 0; i < n; ++i) {
        const double A = spec_.amplitude[i];
        out.q[i] = spec_.base[i] + A * s;
        out.v[i] = A * d1;
        out.a[i] = A * d2;
        out.j[i] = A * d3;
      }
      break;
    }
    case ReferenceType::kSin: {
      const double w = 2.0 * M_PI * spec_.frequency_hz;
      double sn, cs;
      ::sincos(w * t, &sn, &cs);
      // fade-in envelope e(t) (1 when sharp) and its derivatives
      Smoothstep e{1.0, 0.0, 0.0, 0.0};
      if (T > 0.0) {
        const Smoothstep ss = smoothstep(t / T);
        e = {ss.s, ss.d1 / T, ss.d2 / (T * T), ss.d3 / (T * T * T)};
      }
      for (int i = 0; i < n; ++i) {
        const double A = spec_.amplitude[i];
        const double f0 = A * sn, f1 = A * w * cs, f2 = -A * w * w * sn, f3 = -A * w * w * w * cs;
        out.q[i] = spec_.base[i] + e.s * f0;
        out.v[i] = e.d1 * f0 + e.s * f1;
        out.a[i] = e.d2 * f0 + 2.0 * e.d1 * f1 + e.s * f2;
        out.j[i] = e.d3 * f0 + 3.0 * e.d2 * f1 + 3.0 * e.d1 * f2 + e.s * f3;
      }
      break;
    }
    case ReferenceType::kSpline: {
      const double P = spec_.period_s;
      const double scale = P / 6.0;  // eq. 19's corners at 1, 3, 4 of 6 s
      const double cycles = t >= 0.0 ? std::floor(t / P) : 0.0;
      const double tau = t >= 0.0 ? t - cycles * P : 0.0;
      // Over one full period the displacement is A * (1 - 1) * scale = 0.
      double pos = 0.0, vel = 0.0, acc = 0.0, jerk = 0.0;  // in units of A
      for (const Corner& c : kCorners) {
        const double tc = c.t * scale;
        if (T > 0.0) {
          const double x = (tau - tc) / T;
          const Smoothstep ss = smoothstep(x);
          pos += c.dv * T * smoothstep_integral(x);
          vel += c.dv * ss.s;
          acc += c.dv * ss.d1 / T;
          jerk += c.dv * ss.d2 / (T * T);
        } else if (tau >= tc) {
          pos += c.dv * (tau - tc);
          vel += c.dv;
        }
      }
      // Smoothed blends that start at a corner may spill past the period end
      // only for the last corner (4 s): its tail [4, 4 + T] lies inside the
      // period since T <= P/6. So each period is self-contained.
      for (int i = 0; i < n; ++i) {
        const double A = spec_.amplitude[i];
        out.q[i] = spec_.base[i] + A * pos;
        out.v[i] = A * vel;
        out.a[i] = A * acc;
        out.j[i] = A * jerk;
      }
      break;
    }
    case ReferenceType::kFourier: {
      const double w = 2.0 * M_PI * spec_.frequency_hz;
      const int L = spec_.harmonics;
      for (int i = 0; i < n; ++i) {
        double q = spec_.base[i], v = 0.0, a = 0.0, j = 0.0;
        const double* ca = spec_.fourier_a.data() + static_cast<std::ptrdiff_t>(i) * L;
        const double* cb = spec_.fourier_b.data() + static_cast<std::ptrdiff_t>(i) * L;
        for (int l = 1; l <= L; ++l) {
          const double wl = w * l;
          double sn, cs;
          ::sincos(wl * t, &sn, &cs);
          const double A = ca[l - 1], B = cb[l - 1];
          q += (A * sn - B * cs) / wl;
          v += A * cs + B * sn;
          a += wl * (B * cs - A * sn);
          j += -wl * wl * (A * cs + B * sn);
        }
        out.q[i] = q;
        out.v[i] = v;
        out.a[i] = a;
        out.j[i] = j;
      }
      break;
    }
  }
}

ReferenceSpec paper_reference(ReferenceType type, int n) {
  ReferenceSpec r;
  r.type = type;
  r.base = Vec::Zero(n);
  r.amplitude = Vec::Zero(n);
  const auto fill = [&](Vec& v, std::initializer_list<double> xs, double fallback) {
    int i = 0;
    for (double x : xs)
      if (i < n) v[i++] = x * (M_PI / 180.0);
    for (; i < n; ++i) v[i] = fallback * (M_PI / 180.0);
  };
  switch (type) {
    case ReferenceType::kStep:
      fill(r.amplitude, {2, 2, 2}, 2);
      r.step_time_s = 0.5;
      break;
    case ReferenceType::kSin:
      fill(r.amplitude, {30, 30, 40}, 30);
      r.frequency_hz = 0.25;
      break;
    case ReferenceType::kSpline:
      fill(r.amplitude, {70, 40, 60}, 40);
      fill(r.base, {-20, 0, 0}, 0);
      r.period_s = 6.0;
      break;
    case ReferenceType::kFourier:  // no paper values: the coefficients are required
      r.frequency_hz = 0.1;
      break;
    case ReferenceType::kTrajectory:  // from its file
      break;
  }
  return r;
}

}  // namespace splitloop::control
