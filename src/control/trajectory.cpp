#include "splitloop/control/trajectory.hpp"

#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "splitloop/control/reference.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/motion/otg.hpp"

namespace splitloop::control {

void JerkTable::Joint::append(double duration, double j) {
  if (!(duration > 0.0)) return;
  const double t = duration, q0 = q.back(), v0 = v.back(), a0 = a.back();
  t_end.push_back((t_end.empty() ? 0.0 : t_end.back()) + t);
  jerk.push_back(j);
  q.push_back(q0 + t * (v0 + t * (a0 / 2 + t * j / 6)));
  v.push_back(v0 + t * (a0 + t * j / 2));
  a.push_back(a0 + t * j);
}

double JerkTable::end() const noexcept {
  double t = 0.0;
  for (const Joint& j : joints_)
    if (!j.t_end.empty()) t = std::max(t, j.t_end.back());
  return t0_ + t;
}

void JerkTable::sample(double t_abs, ReferenceSample& out) const noexcept {
  out.q.resize(n_);
  out.v.resize(n_);
  out.a.resize(n_);
  out.j.resize(n_);
  const double t = t_abs - t0_;
  for (int i = 0; i < n_; ++i) {
    const Joint& jt = joints_[static_cast<std::size_t>(i)];
    if (t < 0.0) {  // before the first waypoint: held there
      out.q[i] = jt.q.front();
      out.v[i] = 0.0;
      out.a[i] = 0.0;
      out.j[i] = 0.0;
      continue;
    }
    // the first arc that ends after t; past the last: at rest at the end state
    const auto k = static_cast<std::size_t>(std::upper_bound(jt.t_end.begin(), jt.t_end.end(), t) -
                                            jt.t_end.begin());
    if (k == jt.t_end.size()) {
      out.q[i] = jt.q.back();
      out.v[i] = jt.v.back();
      out.a[i] = jt.a.back();
      out.j[i] = 0.0;
      continue;
    }
    const double dt = t - (k == 0 ? 0.0 : jt.t_end[k - 1]), j = jt.jerk[k];
    out.q[i] = jt.q[k] + dt * (jt.v[k] + dt * (jt.a[k] / 2 + dt * j / 6));
    out.v[i] = jt.v[k] + dt * (jt.a[k] + dt * j / 2);
    out.a[i] = jt.a[k] + dt * j;
    out.j[i] = j;
  }
}

namespace {

void check_waypoints(const std::vector<double>& w, int n, std::size_t min_rows,
                     const WaypointLimits& lim, const std::string& source) {
  if (n <= 0 || n > kMaxJoints || w.size() % static_cast<std::size_t>(n) != 0)
    throw Error(
        expected_found(source, cat("rows of ", n, " joint values"), cat(w.size(), " values")));
  if (w.size() / static_cast<std::size_t>(n) < min_rows)
    throw Error(expected_found(source, cat("at least ", min_rows, " waypoints"),
                               cat(w.size() / static_cast<std::size_t>(n))));
  for (double x : w)
    if (!std::isfinite(x)) throw Error(expected_found(source, "finite waypoints", cat(x)));
  for (const Vec* v : {&lim.velocity, &lim.acceleration, &lim.jerk})
    if (v->size() != n || !v->allFinite() || (v->array() <= 0).any())
      throw Error(expected_found(cat(source, ": the limits"),
                                 cat(n, " finite values > 0 per limit"), "others"));
}

}  // namespace

namespace {

void check_times(const std::vector<double>& times, std::size_t count, const std::string& source) {
  if (times.size() != count)
    throw Error(expected_found(source, cat(count, " times (one per waypoint)"), cat(times.size())));
  for (std::size_t k = 0; k < count; ++k) {
    if (!std::isfinite(times[k]))
      throw Error(
          expected_found(cat(source, ": waypoint ", k + 1), "a finite time", cat(times[k])));
    if (k > 0 && !(times[k] > times[k - 1]))
      throw Error(expected_found(cat(source, ": waypoint ", k + 1),
                                 cat("a time after the previous one (", times[k - 1], " s)"),
                                 cat(times[k], " s")));
  }
}

/// The knots: the waypoints' times and one extra in the first and in the last
/// segment (their values are free: they buy the rest in q'' at both ends).
std::vector<double> spline_knots(const std::vector<double>& times) {
  const std::size_t count = times.size();
  std::vector<double> s{times[0]};
  if (count == 2) {
    const double h = times[1] - times[0];
    s.push_back(times[0] + h / 3);
    s.push_back(times[0] + 2 * h / 3);
  } else {
    s.push_back(0.5 * (times[0] + times[1]));
    for (std::size_t k = 1; k + 1 < count; ++k) s.push_back(times[k]);
    s.push_back(0.5 * (times[count - 2] + times[count - 1]));
  }
  s.push_back(times[count - 1]);
  return s;
}

/// The cubic spline's moment equations over the knots s (K intervals), at rest
/// at both ends. Unknowns: the second derivatives M_0..M_K, then the free
/// values y_1 and y_(K-1). Rows 0..K-2: C1 at the interior knots; K-1, K:
/// M_0 = M_K = 0; K+1, K+2: q' = 0 at both ends. Factored once; solve() per joint.
struct RestSpline {
  std::vector<double> s;
  int K, ya, yb;
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;

  double h(int k) const {
    return s[static_cast<std::size_t>(k + 1)] - s[static_cast<std::size_t>(k)];
  }
  bool free(int knot) const { return knot == 1 || knot == K - 1; }

  RestSpline(std::vector<double> knots, const std::string& source)
      : s(std::move(knots)), K(static_cast<int>(s.size()) - 1), ya(K + 1), yb(K + 2) {
    std::vector<Eigen::Triplet<double>> e;
    const auto y_coefficient = [&](int row, int knot, double c) {
      if (knot == 1)
        e.emplace_back(row, ya, c);
      else if (knot == K - 1)
        e.emplace_back(row, yb, c);
    };
    for (int k = 1; k < K; ++k) {
      const int row = k - 1;
      e.emplace_back(row, k - 1, h(k - 1) / 6);
      e.emplace_back(row, k, (h(k - 1) + h(k)) / 3);
      e.emplace_back(row, k + 1, h(k) / 6);
      // - [(y_(k+1) - y_k) / h_k - (y_k - y_(k-1)) / h_(k-1)]
      y_coefficient(row, k + 1, -1.0 / h(k));
      y_coefficient(row, k, 1.0 / h(k) + 1.0 / h(k - 1));
      y_coefficient(row, k - 1, -1.0 / h(k - 1));
    }
    e.emplace_back(K - 1, 0, 1.0);
    e.emplace_back(K, K, 1.0);
    // v(s_0) = -M_0 h0/3 - M_1 h0/6 + (y_1 - y_0)/h0; v(s_K) = M_K h/3 + M_(K-1) h/6 + (y_K -
    // y_(K-1))/h
    e.emplace_back(K + 1, 0, -h(0) / 3);
    e.emplace_back(K + 1, 1, -h(0) / 6);
    e.emplace_back(K + 1, ya, 1.0 / h(0));
    e.emplace_back(K + 2, K, h(K - 1) / 3);
    e.emplace_back(K + 2, K - 1, h(K - 1) / 6);
    e.emplace_back(K + 2, yb, -1.0 / h(K - 1));
    Eigen::SparseMatrix<double> A(K + 3, K + 3);
    A.setFromTriplets(e.begin(), e.end());
    lu.compute(A);
    if (lu.info() != Eigen::Success)
      throw Error(
          cat(source, ": the spline through the waypoints has no solution (times too close?)"));
  }

  /// The moments (and free values) for one joint whose known values are y(knot).
  template <typename KnownY>
  Eigen::VectorXd solve(KnownY&& y) const {
    const auto known = [&](int knot) { return free(knot) ? 0.0 : y(knot); };
    Eigen::VectorXd b = Eigen::VectorXd::Zero(K + 3);
    for (int k = 1; k < K; ++k)
      b[k - 1] =
          known(k + 1) / h(k) - known(k) * (1.0 / h(k) + 1.0 / h(k - 1)) + known(k - 1) / h(k - 1);
    b[K + 1] = known(0) / h(0);
    b[K + 2] = -known(K) / h(K - 1);
    return lu.solve(b);
  }
};

}  // namespace

void JerkTable::check_segment_limits(const Joint& jt, int i, const std::vector<double>& times,
                                     const std::vector<double>& knots, const WaypointLimits& lim,
                                     const std::string& source, int first) {
  const int count = static_cast<int>(times.size());
  for (std::size_t k = 0; k < jt.jerk.size(); ++k) {
    // the user's segment of each interval (the extra knots lie in the first and the last)
    const int local = std::clamp(k == 0 ? 1 : static_cast<int>(k), 1, count - 1);
    const int segment = first + local;
    const double v0 = jt.v[k], a0 = jt.a[k], j = jt.jerk[k], dur = knots[k + 1] - knots[k];
    double vmax = std::max(std::abs(v0), std::abs(jt.v[k + 1]));
    if (j != 0.0 && -a0 / j > 0 && -a0 / j < dur)
      vmax = std::max(vmax, std::abs(v0 - a0 * a0 / (2 * j)));
    const double amax = std::max(std::abs(a0), std::abs(jt.a[k + 1]));
    const auto last = static_cast<std::size_t>(local);
    const auto refuse = [&](const char* what, double need, double limit, const char* key) {
      char found[32], from[32], to[32];
      std::snprintf(found, sizeof found, "%.4g", need);
      std::snprintf(from, sizeof from, "%.6g", times[last - 1]);
      std::snprintf(to, sizeof to, "%.6g", times[last]);
      throw Error(expected_found(cat(source, ": segment ", segment, " (waypoints ", segment, " to ",
                                     segment + 1, ", t = ", from, " to ", to, " s), joint ", i + 1),
                                 cat(what, " <= ", limit, " (reference.limits.", key, ")"),
                                 cat(found, ": give the segment more time")));
    };
    if (vmax > lim.velocity[i] * (1 + 1e-12)) refuse("|q_d'|", vmax, lim.velocity[i], "velocity");
    if (amax > lim.acceleration[i] * (1 + 1e-12))
      refuse("|q_d''|", amax, lim.acceleration[i], "acceleration");
    if (std::abs(j) > lim.jerk[i] * (1 + 1e-12))
      refuse("|q_d'''|", std::abs(j), lim.jerk[i], "jerk");
  }
}

void JerkTable::append_spline(Joint& jt, int i, const std::vector<double>& q,
                              const std::vector<double>& times, int first,
                              const WaypointLimits& lim, const std::string& source) {
  const std::size_t count = q.size();
  const RestSpline spline(spline_knots(times), source);
  const int K = spline.K;
  // the waypoint at a knot: the first, the interior ones, the last
  const auto waypoint = [&](int knot) {
    return q[knot == 0 ? 0 : knot == K ? count - 1 : static_cast<std::size_t>(knot - 1)];
  };
  const Eigen::VectorXd x = spline.solve(waypoint);
  Joint piece;
  piece.q = {waypoint(0)};
  piece.v = {0.0};
  piece.a = {0.0};
  for (int k = 0; k < K; ++k) piece.append(spline.h(k), (x[k + 1] - x[k]) / spline.h(k));
  check_segment_limits(piece, i, times, spline.s, lim, source, first);
  const double start = jt.t_end.empty() ? 0.0 : jt.t_end.back();
  for (std::size_t k = 0; k < piece.jerk.size(); ++k) {
    jt.t_end.push_back(start + piece.t_end[k]);
    jt.jerk.push_back(piece.jerk[k]);
    jt.q.push_back(piece.q[k + 1]);
    jt.v.push_back(piece.v[k + 1]);
    jt.a.push_back(piece.a[k + 1]);
  }
  jt.q.back() = waypoint(K);  // the last waypoint at rest, exactly (not the sum's rounding)
  jt.v.back() = 0.0;
  jt.a.back() = 0.0;
}

JerkTable JerkTable::spline(const std::vector<double>& w, const std::vector<double>& times, int n,
                            const WaypointLimits& lim, const std::string& source) {
  check_waypoints(w, n, 2, lim, source);
  const std::size_t count = w.size() / static_cast<std::size_t>(n);
  check_times(times, count, source);
  JerkTable table;
  table.n_ = n;
  table.t0_ = times[0];
  table.joints_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto at = [&](std::size_t k) {
      return w[k * static_cast<std::size_t>(n) + static_cast<std::size_t>(i)];
    };
    Joint& jt = table.joints_[static_cast<std::size_t>(i)];
    jt.q = {at(0)};
    jt.v = {0.0};
    jt.a = {0.0};
    // pieces between holds (equal waypoints in a row), each at rest at its ends
    std::size_t start = 0;
    const auto piece = [&](std::size_t end) {  // waypoints start..end
      if (end == start) return;
      std::vector<double> q, t;
      for (std::size_t k = start; k <= end; ++k) {
        q.push_back(at(k));
        t.push_back(times[k]);
      }
      append_spline(jt, i, q, t, static_cast<int>(start), lim, source);
    };
    for (std::size_t k = 0; k + 1 < count; ++k)
      if (at(k + 1) == at(k)) {
        piece(k);
        jt.append(times[k + 1] - times[k], 0.0);  // the hold: at rest
        jt.q.back() = at(k + 1);
        start = k + 1;
      }
    piece(count - 1);
  }
  return table;
}

JerkTable JerkTable::rest_to_rest(const std::vector<double>& w, int n, const WaypointLimits& lim,
                                  const std::string& source) {
  check_waypoints(w, n, 1, lim, source);
  const std::size_t count = w.size() / static_cast<std::size_t>(n);
  JerkTable table;
  table.n_ = n;
  table.joints_.resize(static_cast<std::size_t>(n));
  motion::State from{Vec(n), Vec::Zero(n), Vec::Zero(n)};
  motion::Target to{Vec(n), Vec::Zero(n)};
  const motion::Limits limits{lim.velocity, lim.acceleration, lim.jerk};
  for (int i = 0; i < n; ++i) {
    from.q[i] = w[static_cast<std::size_t>(i)];
    Joint& jt = table.joints_[static_cast<std::size_t>(i)];
    jt.q = {from.q[i]};
    jt.v = {0.0};
    jt.a = {0.0};
  }
  auto motion_storage = std::make_unique<motion::Trajectory>();
  motion::Trajectory& t = *motion_storage;
  for (std::size_t k = 1; k < count; ++k) {
    for (int i = 0; i < n; ++i)
      to.q[i] = w[k * static_cast<std::size_t>(n) + static_cast<std::size_t>(i)];
    const motion::Status s = motion::plan(from, to, limits, t);
    if (s != motion::Status::kOk)
      throw Error(expected_found(cat(source, ": from waypoint ", k, " to ", k + 1), "a motion",
                                 cat("none (", name_of(motion::kStatusNames, s), ")")));
    for (int i = 0; i < n; ++i) {
      Joint& jt = table.joints_[static_cast<std::size_t>(i)];
      const motion::JointProfile& p = t.joint(i);
      for (int a = 0; a < p.arcs(); ++a)
        jt.append(p.arc_end(a) - (a ? p.arc_end(a - 1) : 0.0), p.arc_jerk(a));
      jt.q.back() = to.q[i];  // the waypoint, exactly
      jt.v.back() = 0.0;
      jt.a.back() = 0.0;
      jt.append(t.duration() - p.duration(), 0.0);  // rounding: all joints arrive together
    }
    from.q = to.q;
  }
  return table;
}

}  // namespace splitloop::control
