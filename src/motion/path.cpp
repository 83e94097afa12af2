#include "splitloop/motion/path.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "splitloop/core/error.hpp"

namespace splitloop::motion {

void TimedPath::assign(const TimedPath& other) noexcept {
  n_ = other.n_;
  count_ = other.count_;
  std::copy_n(other.points_.begin(), count_, points_.begin());
}

void TimedPath::target(int k, Target& out) const noexcept {
  const Point& p = point(k);
  out.q.resize(n_);
  out.v.resize(n_);
  for (int i = 0; i < n_; ++i) {
    out.q[i] = p.q[static_cast<std::size_t>(i)];
    out.v[i] = p.v[static_cast<std::size_t>(i)];
  }
}

void fill_velocities(TimedPath& path, const Vec& v_max) noexcept {
  const int count = path.size(), n = path.joints();
  for (int k = 0; k < count; ++k)
    for (int i = 0; i < n; ++i) {
      const auto j = static_cast<std::size_t>(i);
      double v = 0.0;
      if (k > 0 && k + 1 < count) {
        const TimedPath::Point &a = path.point(k - 1), &b = path.point(k), &c = path.point(k + 1);
        const double s1 = (b.q[j] - a.q[j]) / (b.t - a.t), s2 = (c.q[j] - b.q[j]) / (c.t - b.t);
        if (s1 * s2 > 0.0) v = 2.0 * s1 * s2 / (s1 + s2);
        const double cap = i < v_max.size() ? 0.99 * v_max[i] : 0.0;
        v = std::clamp(v, -cap, cap);
      }
      path.point(k).v[j] = v;
    }
}

std::string check_path(const TimedPath& path, const Limits& limits, const Vec& lower,
                       const Vec& upper) {
  const int n = path.joints(), count = path.size();
  if (limits.velocity.size() != n || lower.size() != n || upper.size() != n)
    return cat("the robot has ", lower.size(), " joints, the path ", n);
  for (int k = 0; k < count; ++k) {
    const TimedPath::Point& p = path.point(k);
    if (!std::isfinite(p.t) || p.t < 0 || (k > 0 && !(p.t > path.point(k - 1).t)))
      return cat("point ", k + 1, ": time_from_start ", p.t,
                 " s: expected times >= 0, each later than the one before");
    for (int i = 0; i < n; ++i) {
      const auto j = static_cast<std::size_t>(i);
      if (!std::isfinite(p.q[j]) || !std::isfinite(p.v[j]))
        return cat("point ", k + 1, ", joint ", i + 1, ": not a finite number");
      if (p.q[j] < lower[i] || p.q[j] > upper[i])
        return cat("point ", k + 1, ", joint ", i + 1, ": position ", p.q[j],
                   " outside the joint's limits [", lower[i], ", ", upper[i], "]");
      if (std::abs(p.v[j]) > limits.velocity[i])
        return cat("point ", k + 1, ", joint ", i + 1, ": velocity ", p.v[j], " beyond the limit ",
                   limits.velocity[i]);
    }
  }
  // one Trajectory (kMaxJoints profiles) is too large for a small stack
  auto plan_out = std::make_unique<Trajectory>();
  State from{Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
  Target to{Vec::Zero(n), Vec::Zero(n)};
  for (int k = 0; k + 1 < count; ++k) {
    path.target(k, to);
    from.q = to.q;
    from.v = to.v;
    from.a.setZero();
    path.target(k + 1, to);
    const double dt = path.point(k + 1).t - path.point(k).t;
    const Status s = plan(from, to, limits, *plan_out, dt);
    if (s != Status::kOk)
      return cat("points ", k + 1, " to ", k + 2, ": no motion (", name_of(kStatusNames, s), ")");
    // plan() lasts at least dt; longer means the limits cannot make it in time
    if (plan_out->duration() > dt * (1 + 1e-9) + 1e-9)
      return cat("points ", k + 1, " to ", k + 2, ": ", dt, " s apart, but the limits need ",
                 plan_out->duration(), " s");
    for (int i = 0; i < n; ++i) {
      double lo = 0.0, hi = 0.0;
      plan_out->joint(i).position_range(lo, hi);
      if (lo < lower[i] || hi > upper[i])
        return cat("points ", k + 1, " to ", k + 2, ", joint ", i + 1,
                   ": the motion between them would pass the joint's limits [", lower[i], ", ",
                   upper[i], "] (", lo, " .. ", hi, ")");
    }
  }
  return {};
}

}  // namespace splitloop::motion
