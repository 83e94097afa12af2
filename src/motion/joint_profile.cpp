#include <algorithm>
#include <array>
#include <cmath>

#include "splitloop/motion/otg.hpp"

namespace splitloop::motion {

void JointProfile::reset(double q, double v, double a) noexcept {
  count_ = 0;
  snap_ = 0.0;
  q_[0] = q;
  v_[0] = v;
  a_[0] = a;
}

bool JointProfile::append(double duration, double jerk) noexcept {
  if (!(duration > 0.0)) return true;  // an empty arc changes nothing
  if (count_ == kCapacity) return false;
  const int i = count_;
  const double t = duration, q = q_[i], v = v_[i], a = a_[i];
  t_end_[i] = (i == 0 ? 0.0 : t_end_[i - 1]) + t;
  jerk_[i] = jerk;
  q_[i + 1] = q + t * (v + t * (a / 2 + t * jerk / 6));
  v_[i + 1] = v + t * (a + t * jerk / 2);
  a_[i + 1] = a + t * jerk;
  ++count_;
  return true;
}

void JointProfile::finish(double q, double v) noexcept {
  snap_ = std::max({std::abs(q_[count_] - q), std::abs(v_[count_] - v), std::abs(a_[count_])});
  q_[count_] = q;
  v_[count_] = v;
  a_[count_] = 0.0;
}

void JointProfile::sample(double t, double& q, double& v, double& a, double& j) const noexcept {
  t = std::max(t, 0.0);
  // the arc that holds t (profiles have a few dozen arcs at most)
  int i = 0;
  while (i < count_ && t > t_end_[i]) ++i;
  if (i == count_ || t >= t_end_[count_ - 1]) {  // the end and past it: on at the final velocity
    i = count_;
    const double dt = t - duration();
    q = q_[i] + v_[i] * dt;
    v = v_[i];
    a = 0.0;
    j = 0.0;
    return;
  }
  const double dt = t - (i == 0 ? 0.0 : t_end_[i - 1]);
  j = jerk_[i];
  q = q_[i] + dt * (v_[i] + dt * (a_[i] / 2 + dt * j / 6));
  v = v_[i] + dt * (a_[i] + dt * j / 2);
  a = a_[i] + dt * j;
}

void Trajectory::sample(double t, Vec& q, Vec& v, Vec& a, Vec& j) const noexcept {
  q.resize(n_);
  v.resize(n_);
  a.resize(n_);
  j.resize(n_);
  for (int i = 0; i < n_; ++i) {
    const JointProfile& p = joints_[static_cast<std::size_t>(i)];
    // from the common duration on, a joint that ends with it is at (or on
    // from) its end state, whatever rounding left between its arcs' sum and
    // the duration; one that ended sooner (plan_each, plan_intercept, the
    // stop) moves on from its own end, on its own clock
    const bool with_it = std::abs(p.duration() - duration_) <= 1e-9 * (1.0 + duration_);
    const double tj = t >= duration_ && with_it ? p.duration() + (t - duration_) : t;
    p.sample(tj, q[i], v[i], a[i], j[i]);
  }
}

void JointProfile::position_range(double& lo, double& hi) const noexcept {
  lo = hi = q_[0];
  for (int i = 0; i <= count_; ++i) {
    lo = std::min(lo, q_[i]);
    hi = std::max(hi, q_[i]);
  }
  // inside arc i: v(t) = v + a t + j t^2 / 2 = 0 for t in (0, dt)
  for (int i = 0; i < count_; ++i) {
    const double dt = t_end_[i] - (i == 0 ? 0.0 : t_end_[i - 1]);
    const double v = v_[i], a = a_[i], j = jerk_[i];
    std::array<double, 2> roots{-1.0, -1.0};
    if (j == 0.0) {
      if (a != 0.0) roots[0] = -v / a;
    } else {
      const double disc = a * a - 2.0 * j * v;
      if (disc >= 0.0) {
        const double r = std::sqrt(disc);
        roots = {(-a - r) / j, (-a + r) / j};
      }
    }
    for (const double t : roots) {
      if (!(t > 0.0 && t < dt)) continue;
      const double q = q_[i] + v * t + a * t * t / 2.0 + j * t * t * t / 6.0;
      lo = std::min(lo, q);
      hi = std::max(hi, q);
    }
  }
}

}  // namespace splitloop::motion
