// The time-optimal synchronised jerk-limited motion (docs/motion.md, "How
// the generator works"). Per joint, after an optional brake into the limits,
// the two sides of extremal motions (extremal.hpp); then:
//
//   duration        the joint's own optimum is the first T at which a side
//                   reaches the displacement; the common one the first T
//                   >= every joint's optimum at which every joint can reach
//                   its displacement (a joint may be blocked for a while
//                   after its optimum: such intervals are found from the
//                   roots of both sides);
//   the motion      at that T, the convex blend of the two sides' jerk
//                   functions that lands on the displacement: jerk, the
//                   acceleration and the velocity stay within the limits
//                   because each side keeps them, and the end state is exact
//                   because the blend is linear.
//
// Everything lives on the stack in fixed-size arrays: no allocation.

#include <algorithm>
#include <array>
#include <cmath>

#include "extremal.hpp"
#include "splitloop/motion/otg.hpp"

namespace splitloop::motion {
namespace {

using namespace extremal;

/// Durations (after the brake) at which a side reaches the displacement, and where.
struct Roots {
  static constexpr int kCapacity = 16;
  struct Root {
    double T;
    int side;  // 0: upper, 1: lower
    Side::Located at;
  };
  std::array<Root, kCapacity> r{};
  int n = 0;
  void add(const Root& root) noexcept {
    if (n < kCapacity) r[static_cast<std::size_t>(n++)] = root;
  }
};

/// Roots of g(u) = P(u) - target on one part of a side, u in [0, 1] mapped by
/// `point`; found between the part's extrema (sampled, then refined).
// Few samples find them in all but rare cases (checked against Ruckig on 10^6
// random cases, bench/README.md); plan() retries with many when a joint's
// roots leave no common duration. Two samples a hair inside the ends give
// the slope there: a bump right at an end (the displacement first rising,
// then falling within the first interval) is an extremum like any other.
constexpr int kSamples = 5, kManySamples = 48;
constexpr double kEndSample = 1e-6;

template <typename PointOf, typename OnRoot>
void part_roots(PointOf&& point, double p_first, double p_last, double target, double ptol,
                int samples, OnRoot&& on_root) noexcept {
  std::array<double, kManySamples + 3> u{}, g{};
  const int last = samples + 2;  // 0, kEndSample, 1/samples, ..., 1 - kEndSample, 1
  for (int k = 0; k <= last; ++k) {
    const auto i = static_cast<std::size_t>(k);
    u[i] = k == 0          ? 0.0
           : k == 1        ? kEndSample
           : k == last - 1 ? 1.0 - kEndSample
           : k == last     ? 1.0
                           : static_cast<double>(k - 1) / samples;
    g[i] = k == 0 ? p_first - target : k == last ? p_last - target : point(u[i]).P - target;
  }
  // monotone pieces: the part's ends and every extremum between samples
  std::array<double, 2 * kManySamples + 6> bu{}, bg{};
  int m = 0;
  bu[0] = u[0];
  bg[0] = g[0];
  m = 1;
  for (int k = 1; k < last; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double d1 = g[i] - g[i - 1], d2 = g[i + 1] - g[i];
    if (!(d1 * d2 < 0)) continue;
    const double dir = d1 > 0 ? 1.0 : -1.0;  // +1: a maximum
    double lo = u[i - 1], hi = u[i + 1];
    constexpr double kGolden = 0.6180339887498949;
    double x1 = hi - kGolden * (hi - lo), x2 = lo + kGolden * (hi - lo);
    double f1 = dir * point(x1).P, f2 = dir * point(x2).P;
    for (int it = 0; it < 40; ++it) {
      if (f1 > f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - kGolden * (hi - lo);
        f1 = dir * point(x1).P;
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + kGolden * (hi - lo);
        f2 = dir * point(x2).P;
      }
    }
    const double ue = 0.5 * (lo + hi);
    if (ue <= bu[static_cast<std::size_t>(m - 1)] || ue >= u[static_cast<std::size_t>(last)])
      continue;
    bu[static_cast<std::size_t>(m)] = ue;
    bg[static_cast<std::size_t>(m)] = point(ue).P - target;
    ++m;
  }
  bu[static_cast<std::size_t>(m)] = u[static_cast<std::size_t>(last)];
  bg[static_cast<std::size_t>(m)] = g[static_cast<std::size_t>(last)];
  ++m;
  auto f = [&](double x) { return point(x).P - target; };
  for (int i = 0; i < m; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (std::abs(bg[k]) <= ptol) {
      on_root(bu[k], point(bu[k]));
    } else if (i + 1 < m && std::abs(bg[k + 1]) > ptol && (bg[k] > 0) != (bg[k + 1] > 0)) {
      const double x = solve_bracketed(f, bu[k], bu[k + 1], bg[k], bg[k + 1], ptol * 1e-2);
      on_root(x, point(x));
    }
  }
}

/// Everything plan() knows about one joint.
struct JointPlan {
  Kin start;      // the state plan() was given (p absolute)
  Arcs braking;   // the brake into the limits (real jerk)
  double tb = 0;  // its duration
  double dp = 0;  // displacement left after the brake
  double target_q = 0, target_v = 0;
  double ptol = 0;
  Side up, low;
  Roots roots;         // every duration (after the brake) at which a side reaches dp
  double optimum = 0;  // the joint's own shortest duration (absolute, with the brake)

  void init(double q0, double v0, double a0, double q1, double v1, double V, double A, double J,
            int samples) noexcept {
    start = {q0, v0, a0};
    target_q = q1;
    target_v = v1;
    braking.n = 0;
    Kin k{0.0, v0, a0};
    brake(k, V, A, J, braking);
    tb = braking.total();
    dp = (q1 - q0) - k.p;
    up.init(1.0, k.v, k.a, v1, V, A, J);
    low.init(-1.0, k.v, k.a, v1, V, A, J);
    ptol = 1e-10 * (1e-3 + std::abs(dp) + V * up.D0);
    roots.n = 0;
    side_roots(up, 0, dp, samples);
    side_roots(low, 1, -dp, samples);
    double best = HUGE_VAL;
    for (int i = 0; i < roots.n; ++i) best = std::min(best, roots.r[static_cast<std::size_t>(i)].T);
    optimum = tb + best;
  }

  // A part's displacements are bounded by its slowest and fastest velocity
  // times its shortest and longest duration: a target outside has no root there.
  static bool outside(double target, double v_lo, double v_hi, double d_lo, double d_hi,
                      double tol) noexcept {
    return target < std::min(v_lo * d_lo, v_lo * d_hi) - tol ||
           target > std::max(v_hi * d_lo, v_hi * d_hi) + tol;
  }

  void side_roots(const Side& s, int side, double target, int samples) noexcept {
    // the free junction decelerates all along: from v0 down to vf
    if (s.junction && !outside(target, s.vf, s.v0, s.D0, s.D1, ptol))
      part_roots([&](double x) { return s.junction_point(x * s.tau_end); }, s.P0, s.P1, target,
                 ptol, samples,
                 [&](double x, Side::Point p) {
                   roots.add({p.D, side, {0, x * s.tau_end, p.P}});
                 });
    // rise (dipping to the stop velocity first when decelerating) to vc <= V, fall to vf
    const double v_lo = std::min({s.v0, stop_velocity(s.v0, s.a0, s.J), s.vf});
    if (!outside(target, v_lo, s.V, s.D1, s.Dc, ptol))
      part_roots([&](double x) { return s.rise_fall_point(s.vc_of(x)); }, s.P1, s.Pc, target, ptol,
                 samples,
                 [&](double x, Side::Point p) {
                   roots.add({p.D, side, {1, x, p.P}});
                 });
    if (target > s.Pc + ptol) {  // while cruising
      const double tc = (target - s.Pc) / s.V;
      roots.add({s.Dc + tc, side, {2, tc, target}});
    }
  }

  // the sides located at the last time reaches() or on_root() was asked (build()
  // reuses them); on a root, one side alone is the motion
  double located_at = -1.0;
  int single = -1;  // -1: blend both sides; 0 / 1: the upper / lower side alone
  Side::Located at_up{}, at_low{};

  /// The joint's motion at one of its own roots: that side alone.
  void on_root(int r) noexcept {
    const Roots::Root& root = roots.r[static_cast<std::size_t>(r)];
    located_at = tb + root.T;
    single = root.side;
    (root.side == 0 ? at_up : at_low) = root.at;
  }

  /// Whether the joint can be at its target exactly at absolute time T.
  bool reaches(double T) noexcept {
    const double t = T - tb;
    if (t < up.D0 - 1e-12 * (1.0 + t)) return false;
    const double tt = std::max(t, up.D0);
    at_up = up.locate(tt);
    at_low = low.locate(tt);
    located_at = T;
    single = -1;
    const double pu = at_up.P, pl = -at_low.P;
    return dp >= std::min(pu, pl) - ptol && dp <= std::max(pu, pl) + ptol;
  }

  /// The motion that reaches the target at absolute time T (reaches(T) true).
  bool build(double T, JointProfile& out) noexcept {
    if (located_at != T && !reaches(T)) return false;  // (a joint located at another candidate)
    Arcs au, al;
    double lambda = 1.0;
    if (single == 0) {
      up.arcs(at_up, au);
    } else if (single == 1) {
      low.arcs(at_low, au);
    } else {
      up.arcs(at_up, au);
      low.arcs(at_low, al);
      const double pu = at_up.P, pl = -at_low.P;
      if (std::abs(pu - pl) > 1e-300) lambda = std::clamp((dp - pl) / (pu - pl), 0.0, 1.0);
    }
    out.reset(start.p, start.v, start.a);
    for (int i = 0; i < braking.n; ++i)
      if (!out.append(braking.t[static_cast<std::size_t>(i)],
                      braking.j[static_cast<std::size_t>(i)]))
        return false;
    // the blend of two piecewise-constant jerk functions: cut at both's switches
    const double eps = 1e-15 * (1.0 + T);
    int iu = 0, il = 0;
    double ru = au.n ? au.t[0] : 0.0, rl = al.n ? al.t[0] : 0.0;  // what is left of each arc
    while (iu < au.n || il < al.n) {
      const double ju = iu < au.n ? au.j[static_cast<std::size_t>(iu)] : 0.0;
      const double jl = il < al.n ? al.j[static_cast<std::size_t>(il)] : 0.0;
      double dt;
      if (iu < au.n && il < al.n)
        dt = std::min(ru, rl);
      else
        dt = iu < au.n ? ru : rl;
      if (!out.append(dt, lambda * ju + (1.0 - lambda) * jl)) return false;
      if (iu < au.n) {
        ru -= dt;
        if (ru <= eps && ++iu < au.n) ru += au.t[static_cast<std::size_t>(iu)];
      }
      if (il < al.n) {
        rl -= dt;
        if (rl <= eps && ++il < al.n) rl += al.t[static_cast<std::size_t>(il)];
      }
    }
    out.finish(target_q, target_v);
    return true;
  }
};

bool finite_all(const Vec& x) noexcept { return x.allFinite(); }

Status check(const State& from, const Vec* to_q, const Vec* to_v, const Limits& lim) noexcept {
  const auto n = from.q.size();
  if (n == 0 || n > kMaxJoints || from.v.size() != n || from.a.size() != n ||
      lim.velocity.size() != n || lim.acceleration.size() != n || lim.jerk.size() != n ||
      (to_q && to_q->size() != n) || (to_v && to_v->size() != n))
    return Status::kBadSize;
  if (!finite_all(from.q) || !finite_all(from.v) || !finite_all(from.a) ||
      !finite_all(lim.velocity) || !finite_all(lim.acceleration) || !finite_all(lim.jerk) ||
      (to_q && !finite_all(*to_q)) || (to_v && !finite_all(*to_v)))
    return Status::kNotFinite;
  if ((lim.velocity.array() <= 0).any() || (lim.acceleration.array() <= 0).any() ||
      (lim.jerk.array() <= 0).any())
    return Status::kBadLimits;
  if (to_v && (to_v->array().abs() > lim.velocity.array()).any()) return Status::kTargetTooFast;
  return Status::kOk;
}

/// The smallest duration every joint can reach its target in; -1 when the
/// roots found leave none.
double common_duration(const State& from, const Target& to, const Limits& limits, int n,
                       double min_duration, int samples,
                       std::array<JointPlan, kMaxJoints>& joints) noexcept {
  double t_min = 0.0;
  for (int i = 0; i < n; ++i) {
    JointPlan& jp = joints[static_cast<std::size_t>(i)];
    jp.init(from.q[i], from.v[i], from.a[i], to.q[i], to.v[i], limits.velocity[i],
            limits.acceleration[i], limits.jerk[i], samples);
    if (!std::isfinite(jp.optimum)) return -1.0;
    t_min = std::max(t_min, jp.optimum);
  }
  // a longer motion asked for: at its duration if every joint can be there
  // then; otherwise at the first root after it, where the blocked joint's
  // interval ends (beyond its last root a joint reaches its target at any T)
  if (min_duration > t_min) {
    t_min = min_duration;
    bool all = true;
    for (int i = 0; i < n && all; ++i) all = joints[static_cast<std::size_t>(i)].reaches(t_min);
    if (all) return t_min;
  }
  // the candidates: every root from the slowest joint's optimum on, in order
  struct Candidate {
    double T;
    int joint, root;
  };
  std::array<Candidate, kMaxJoints * Roots::kCapacity> candidates{};
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const JointPlan& jp = joints[static_cast<std::size_t>(i)];
    for (int r = 0; r < jp.roots.n; ++r) {
      const double T = jp.tb + jp.roots.r[static_cast<std::size_t>(r)].T;
      if (T >= t_min) candidates[static_cast<std::size_t>(m++)] = {T, i, r};
    }
  }
  std::sort(candidates.begin(), candidates.begin() + m,
            [](const Candidate& a, const Candidate& b) { return a.T < b.T; });
  for (int c = 0; c < m; ++c) {
    const Candidate& cand = candidates[static_cast<std::size_t>(c)];
    bool all = true;
    for (int i = 0; i < n && all; ++i) {
      JointPlan& jp = joints[static_cast<std::size_t>(i)];
      if (i == cand.joint)
        jp.on_root(cand.root);
      else
        all = jp.reaches(cand.T);
    }
    if (all) return cand.T;
  }
  return -1.0;
}

}  // namespace

Status plan(const State& from, const Target& to, const Limits& limits, Trajectory& out,
            double min_duration) noexcept {
  out.n_ = 0;
  out.duration_ = 0.0;
  const Status status = check(from, &to.q, &to.v, limits);
  if (status != Status::kOk) return status;
  if (!(min_duration >= 0.0 && min_duration < HUGE_VAL)) return Status::kNotFinite;
  const int n = static_cast<int>(from.q.size());
  std::array<JointPlan, kMaxJoints> joints;
  // every joint's profile must last the common duration (a joint that ended
  // sooner would move on at its target velocity, away from its target):
  // with the finer search when the coarse one's is not so, else no solution
  for (const int samples : {kSamples, kManySamples}) {
    const double T = common_duration(from, to, limits, n, min_duration, samples, joints);
    if (T < 0) continue;
    bool built = true;
    for (int i = 0; i < n && built; ++i) {
      JointProfile& p = out.joints_[static_cast<std::size_t>(i)];
      built = joints[static_cast<std::size_t>(i)].build(T, p) &&
              std::abs(p.duration() - T) <= 1e-9 * std::max(1.0, T);
    }
    if (!built) continue;
    out.n_ = n;
    out.duration_ = T;
    return Status::kOk;
  }
  return Status::kNoSolution;
}

Status plan_each(const State& from, const Target& to, const Limits& limits,
                 Trajectory& out) noexcept {
  out.n_ = 0;
  out.duration_ = 0.0;
  const Status status = check(from, &to.q, &to.v, limits);
  if (status != Status::kOk) return status;
  const int n = static_cast<int>(from.q.size());
  double T = 0.0;
  for (int i = 0; i < n; ++i) {
    JointPlan jp;
    bool built = false;
    for (const int samples : {kSamples, kManySamples}) {
      jp.init(from.q[i], from.v[i], from.a[i], to.q[i], to.v[i], limits.velocity[i],
              limits.acceleration[i], limits.jerk[i], samples);
      if (!std::isfinite(jp.optimum)) continue;
      // the joint's own optimum is one of its roots: that side alone
      for (int r = 0; r < jp.roots.n; ++r)
        if (jp.tb + jp.roots.r[static_cast<std::size_t>(r)].T == jp.optimum) {
          jp.on_root(r);
          break;
        }
      built = jp.build(jp.optimum, out.joints_[static_cast<std::size_t>(i)]);
      if (built) break;
    }
    if (!built) return Status::kNoSolution;
    T = std::max(T, jp.optimum);
  }
  out.n_ = n;
  out.duration_ = T;
  return Status::kOk;
}

Status plan_intercept(const State& from, const Target& moving, const Limits& limits,
                      Trajectory& out) noexcept {
  out.n_ = 0;
  out.duration_ = 0.0;
  Status status = check(from, &moving.q, &moving.v, limits);
  if (status != Status::kOk) return status;
  const int n = static_cast<int>(from.q.size());
  // in the target's frame (moving at its velocity) the target rests at 0:
  // the same accelerations and jerks, the velocity limit less the target's
  // speed (so that, back in the world, |q'| <= V); a constant velocity adds
  // no jerk, so the world's motion has the same arcs from the world's start
  State rel{from.q - moving.q, from.v - moving.v, from.a};
  Target zero{Vec::Zero(n), Vec::Zero(n)};
  Limits lim = limits;
  for (int i = 0; i < n; ++i) {
    lim.velocity[i] = limits.velocity[i] - std::abs(moving.v[i]);
    if (!(lim.velocity[i] > 0.0)) return Status::kTargetTooFast;
  }
  status = plan_each(rel, zero, lim, out);
  if (status != Status::kOk) return status;
  for (int i = 0; i < n; ++i) {
    JointProfile& p = out.joints_[static_cast<std::size_t>(i)];
    const JointProfile r = p;
    p.reset(from.q[i], from.v[i], from.a[i]);
    for (int k = 0; k < r.arcs(); ++k)
      p.append(r.arc_end(k) - (k == 0 ? 0.0 : r.arc_end(k - 1)), r.arc_jerk(k));
    p.finish(moving.q[i] + moving.v[i] * r.duration(), moving.v[i]);
  }
  return Status::kOk;
}

Status plan_stop(const State& from, const Limits& limits, Trajectory& out) noexcept {
  out.n_ = 0;
  out.duration_ = 0.0;
  const Status status = check(from, nullptr, nullptr, limits);
  if (status != Status::kOk) return status;
  const int n = static_cast<int>(from.q.size());
  double T = 0.0;
  for (int i = 0; i < n; ++i) {
    const double V = limits.velocity[i], A = limits.acceleration[i], J = limits.jerk[i];
    Arcs arcs;
    Kin k{0.0, from.v[i], from.a[i]};
    brake(k, V, A, J, arcs);
    add_pulse(arcs, velocity_pulse(k.v, k.a, 0.0, A, J), 1.0);
    JointProfile& p = out.joints_[static_cast<std::size_t>(i)];
    p.reset(from.q[i], from.v[i], from.a[i]);
    for (int a = 0; a < arcs.n; ++a)
      p.append(arcs.t[static_cast<std::size_t>(a)], arcs.j[static_cast<std::size_t>(a)]);
    p.finish(p.q_at(p.arcs()), 0.0);
    T = std::max(T, p.duration());
  }
  out.n_ = n;
  out.duration_ = T;
  return Status::kOk;
}

double joint_duration(double q0, double v0, double a0, double q1, double v1, double v_max,
                      double a_max, double j_max) noexcept {
  const double in[] = {q0, v0, a0, q1, v1, v_max, a_max, j_max};
  for (double x : in)
    if (!std::isfinite(x)) return -1.0;
  if (v_max <= 0 || a_max <= 0 || j_max <= 0 || std::abs(v1) > v_max) return -1.0;
  JointPlan jp;
  jp.init(q0, v0, a0, q1, v1, v_max, a_max, j_max, kManySamples);
  return std::isfinite(jp.optimum) ? jp.optimum : -1.0;
}

}  // namespace splitloop::motion
