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
    throw Error(expected_found(source, cat("rows of ", n, " joint values"), cat(w.size(), " values")));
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

JerkTable JerkTable::spline(const std::vector<double>& w, const std::vector<double>& times, int n,
                            const WaypointLimits& lim, const std::string& source) {
  check_waypoints(w, n, 2, lim, source);
  const std::size_t count = w.size() / static_cast<std::size_t>(n);
  if (times.size() != count)
    throw Error(expected_found(source, cat(count, " times (one per waypoint)"), cat(times.size())));
  for (std::size_t k = 0; k < count; ++k) {
    if (!std::isfinite(times[k]))
      throw Error(expected_found(cat(source, ": waypoint ", k + 1), "a finite time", cat(times[k])));
    if (k > 0 && !(times[k] > times[k - 1]))
      throw Error(expected_found(cat(source, ": waypoint ", k + 1),
                                 cat("a time after the previous one (", times[k - 1], " s)"),
                                 cat(times[k], " s")));
  }
  // knots: the waypoints' times and one extra in the first and in the last segment
  std::vector<double> s;
  s.push_back(times[0]);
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
  const int K = static_cast<int>(s.size()) - 1;  // intervals; knots 0..K, free values at 1 and K - 1
  // unknowns: the second derivatives M_0..M_K, then y_1 and y_(K-1)
  const int m = K + 3;
  std::vector<Eigen::Triplet<double>> entries;
  auto h = [&](int k) { return s[static_cast<std::size_t>(k + 1)] - s[static_cast<std::size_t>(k)]; };
  const int ya = K + 1, yb = K + 2;
  // rows 0..K-2: C1 at interior knots 1..K-1; the known y's go to the right-hand side
  // (per joint), the unknown ones (knots 1 and K-1) get a coefficient here
  auto y_coefficient = [&](int row, int knot, double c) {
    if (knot == 1) entries.emplace_back(row, ya, c);
    else if (knot == K - 1) entries.emplace_back(row, yb, c);
  };
  for (int k = 1; k < K; ++k) {
    const int row = k - 1;
    entries.emplace_back(row, k - 1, h(k - 1) / 6);
    entries.emplace_back(row, k, (h(k - 1) + h(k)) / 3);
    entries.emplace_back(row, k + 1, h(k) / 6);
    // - [(y_(k+1) - y_k) / h_k - (y_k - y_(k-1)) / h_(k-1)]
    y_coefficient(row, k + 1, -1.0 / h(k));
    y_coefficient(row, k, 1.0 / h(k) + 1.0 / h(k - 1));
    y_coefficient(row, k - 1, -1.0 / h(k - 1));
  }
  // M_0 = 0, M_K = 0: at rest in acceleration at both ends
  entries.emplace_back(K - 1, 0, 1.0);
  entries.emplace_back(K, K, 1.0);
  // v(s_0) = -M_0 h0/3 - M_1 h0/6 + (y_1 - y_0)/h0 = 0; v(s_K) = M_K h/3 + M_(K-1) h/6 + (y_K - y_(K-1))/h = 0
  entries.emplace_back(K + 1, 0, -h(0) / 3);
  entries.emplace_back(K + 1, 1, -h(0) / 6);
  entries.emplace_back(K + 1, ya, 1.0 / h(0));
  entries.emplace_back(K + 2, K, h(K - 1) / 3);
  entries.emplace_back(K + 2, K - 1, h(K - 1) / 6);
  entries.emplace_back(K + 2, yb, -1.0 / h(K - 1));
  Eigen::SparseMatrix<double> A(m, m);
  A.setFromTriplets(entries.begin(), entries.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(A);
  if (lu.info() != Eigen::Success)
    throw Error(cat(source, ": the spline through the waypoints has no solution (times too close?)"));

  JerkTable table;
  table.n_ = n;
  table.t0_ = times[0];
  table.joints_.resize(static_cast<std::size_t>(n));
  // the known values at every knot (0 where the value is unknown)
  auto known_y = [&](int i, int knot) -> double {
    if (knot == 1 || knot == K - 1) return 0.0;
    const std::size_t row = knot == 0 ? 0 : knot == K ? count - 1 : static_cast<std::size_t>(knot - 1);
    return w[row * static_cast<std::size_t>(n) + static_cast<std::size_t>(i)];
  };
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
    for (int k = 1; k < K; ++k) {
      double r = 0.0;
      if (k + 1 != 1 && k + 1 != K - 1) r += known_y(i, k + 1) / h(k);
      if (k != 1 && k != K - 1) r -= known_y(i, k) * (1.0 / h(k) + 1.0 / h(k - 1));
      if (k - 1 != 1 && k - 1 != K - 1) r += known_y(i, k - 1) / h(k - 1);
      b[k - 1] = r;
    }
    b[K + 1] = known_y(i, 0) / h(0);
    b[K + 2] = -known_y(i, K) / h(K - 1);
    const Eigen::VectorXd x = lu.solve(b);
    auto y = [&](int knot) { return knot == 1 ? x[ya] : knot == K - 1 ? x[yb] : known_y(i, knot); };
    Joint& jt = table.joints_[static_cast<std::size_t>(i)];
    jt.q = {y(0)};
    jt.v = {0.0};
    jt.a = {0.0};
    for (int k = 0; k < K; ++k) jt.append(h(k), (x[k + 1] - x[k]) / h(k));
    jt.q.back() = y(K);  // the last waypoint at rest, exactly (not the sum's rounding)
    jt.v.back() = 0.0;
    jt.a.back() = 0.0;
    // the user's segment of each interval (the extra knots lie in the first and the last)
    for (int k = 0; k < K; ++k) {
      const int segment = std::clamp(k == 0 ? 1 : k, 1, static_cast<int>(count) - 1);
      const auto ku = static_cast<std::size_t>(k);
      const double v0 = jt.v[ku], a0 = jt.a[ku], j = jt.jerk[ku], dur = h(k);
      double vmax = std::max(std::abs(v0), std::abs(jt.v[ku + 1]));
      if (j != 0.0 && -a0 / j > 0 && -a0 / j < dur) vmax = std::max(vmax, std::abs(v0 - a0 * a0 / (2 * j)));
      const double amax = std::max(std::abs(a0), std::abs(jt.a[ku + 1]));
      const auto last = static_cast<std::size_t>(segment);
      const std::string where =
          cat(source, ": segment ", segment, " (waypoints ", segment, " to ", segment + 1, ", t = ",
              times[last - 1], " to ", times[last], " s), joint ", i + 1);
      const auto refuse = [&](const char* what, double need, double limit, const char* key) {
        char found[32];
        std::snprintf(found, sizeof found, "%.4g", need);
        throw Error(expected_found(where, cat(what, " <= ", limit, " (reference.limits.", key, ")"),
                                   cat(found, ": give the segment more time")));
      };
      if (vmax > lim.velocity[i] * (1 + 1e-12)) refuse("|q_d'|", vmax, lim.velocity[i], "velocity");
      if (amax > lim.acceleration[i] * (1 + 1e-12))
        refuse("|q_d''|", amax, lim.acceleration[i], "acceleration");
      if (std::abs(j) > lim.jerk[i] * (1 + 1e-12)) refuse("|q_d'''|", std::abs(j), lim.jerk[i], "jerk");
    }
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
    for (int i = 0; i < n; ++i) to.q[i] = w[k * static_cast<std::size_t>(n) + static_cast<std::size_t>(i)];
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
