// The time-optimal synchronised jerk-limited motion (docs/motion.md, "How
// the generator works"). Per joint, after an optional brake into the limits:
//
//   velocity pulse  the fastest change from (v, a) to (v_t, 0): jerk s J, a
//                   plateau at s A when needed, jerk -s J (s the direction);
//   the two sides   the extremal motions of every duration T >= D0 (D0: the
//                   direct pulse to the target velocity): the upper side
//                   goes from the direct pulse through "rise to v_c, fall to
//                   v_f" for v_c up to +V, then cruises at +V for longer T;
//                   when the target velocity lies below the stopping
//                   velocity and the joint decelerates, a "free junction"
//                   arc (jerk +J for tau) leads from the direct pulse to
//                   the first of those. The lower side is its mirror image.
//                   Along a side the duration D grows strictly; the
//                   positions reachable at T are those between the sides'.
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

#include "splitloop/motion/otg.hpp"

namespace splitloop::motion {
namespace {

struct Kin {
  double p, v, a;
};

inline void advance(Kin& s, double t, double j) noexcept {
  s.p += t * (s.v + t * (s.a / 2 + t * j / 6));
  s.v += t * (s.a + t * j / 2);
  s.a += t * j;
}

/// A short list of constant-jerk arcs.
struct Arcs {
  static constexpr int kCapacity = 12;
  std::array<double, kCapacity> t{}, j{};
  int n = 0;
  void add(double duration, double jerk) noexcept {
    if (duration > 0.0 && n < kCapacity) {
      t[static_cast<std::size_t>(n)] = duration;
      j[static_cast<std::size_t>(n)] = jerk;
      ++n;
    }
  }
  double total() const noexcept {
    double s = 0.0;
    for (int i = 0; i < n; ++i) s += t[static_cast<std::size_t>(i)];
    return s;
  }
};

/// The fastest change from (v, a) to (vt, 0): jerk `j` for t1, 0 for t2, -j for t3.
struct Pulse {
  double t1, t2, t3, j;
  double duration() const noexcept { return t1 + t2 + t3; }
};

inline double stop_velocity(double v, double a, double J) noexcept {
  return v + a * std::abs(a) / (2 * J);
}

Pulse velocity_pulse(double v, double a, double vt, double A, double J) noexcept {
  const double s = vt >= stop_velocity(v, a, J) ? 1.0 : -1.0;
  const double as = s * a, dv = s * (vt - v);
  const double peak2 = std::max(J * dv + as * as / 2, 0.0);
  const double peak = std::sqrt(peak2);
  Pulse p{};
  if (peak <= A) {
    p.t1 = std::max((peak - as) / J, 0.0);
    p.t2 = 0.0;
    p.t3 = peak / J;
  } else {
    p.t1 = std::max((A - as) / J, 0.0);
    p.t2 = (peak2 - A * A) / (J * A);
    p.t3 = A / J;
  }
  p.j = s * J;
  return p;
}

inline void run_pulse(Kin& k, const Pulse& p) noexcept {
  advance(k, p.t1, p.j);
  advance(k, p.t2, 0.0);
  advance(k, p.t3, -p.j);
}

inline void add_pulse(Arcs& arcs, const Pulse& p, double sign) noexcept {
  arcs.add(p.t1, sign * p.j);
  arcs.add(p.t2, 0.0);
  arcs.add(p.t3, -sign * p.j);
}

/// The brake into the limits: the largest jerk (and a plateau at -+A) until
/// |a| <= A, |v| <= V and the velocity at which the acceleration can reach 0
/// lies within +-V. First |a| back to A (which leaves that velocity as it
/// is), then the velocity back to +-V as fast as the jerk allows.
///
/// When a swing of the acceleration costs more velocity than the range
/// (A^2 / 2J > 2V), braking the velocity that fast would overshoot the
/// opposite limit: then the brake is the velocity pulse to (+-V, 0) instead,
/// slower back under the limit but within all of them at its end.
void brake(Kin& k, double V, double A, double J, Arcs& arcs) noexcept {
  for (int step = 0; step < 3; ++step) {
    if (k.a > A || k.a < -A) {
      const double sa = k.a > 0 ? 1.0 : -1.0;
      const double t = (std::abs(k.a) - A) / J;
      arcs.add(t, -sa * J);
      advance(k, t, -sa * J);
      k.a = sa * A;
      continue;
    }
    const double vs = stop_velocity(k.v, k.a, J);
    // s = +1: too fast upwards (brake with jerk -J); -1: downwards
    double s = 0.0;
    if (vs > V || k.v > V) s = 1.0;
    else if (vs < -V || k.v < -V) s = -1.0;
    if (s == 0.0) return;
    const double a = s * k.a, v = s * k.v;  // the brake upwards, mirrored if need be
    const double r = std::sqrt(std::max(a * a + 2 * J * (v - V), 0.0));
    const double a_end = std::min(r, A);  // |a| where the velocity is back at V
    if (V - a_end * a_end / (2 * J) < -V) {
      const Pulse p = velocity_pulse(v, a, V, A, J);
      add_pulse(arcs, p, s);
      k = {k.p, k.v, k.a};
      Kin m{0.0, v, a};
      run_pulse(m, p);
      k.p += s * m.p;
      k.v = s * V;
      k.a = 0.0;
      return;
    }
    if (r <= A) {
      const double t = (a + r) / J;
      arcs.add(t, -s * J);
      advance(k, t, -s * J);
    } else {
      const double t1 = std::max((a + A) / J, 0.0);
      arcs.add(t1, -s * J);
      advance(k, t1, -s * J);
      const double t2 = std::max((s * k.v - V) / A, 0.0);
      arcs.add(t2, 0.0);
      advance(k, t2, 0.0);
    }
    k.v = s * std::min(s * k.v, V);  // rounding must not leave it a hair above
  }
}

/// Illinois (modified regula falsi) on a bracket with f(a) f(b) < 0.
template <typename F>
double solve_bracketed(F&& f, double a, double b, double fa, double fb, double ftol) noexcept {
  for (int it = 0; it < 100; ++it) {
    double c = (a * fb - b * fa) / (fb - fa);
    if (!(c >= std::min(a, b) && c <= std::max(a, b))) c = 0.5 * (a + b);
    const double fc = f(c);
    if (std::abs(fc) <= ftol) return c;
    if ((fc > 0) != (fb > 0)) {
      a = b;
      fa = fb;
    } else {
      fa *= 0.5;
    }
    b = c;
    fb = fc;
    if (std::abs(b - a) <= 1e-15 * (std::abs(a) + std::abs(b)) + 1e-300) return b;
  }
  return b;
}

/// One side of one joint, in coordinates where it is the upper side
/// (velocities and positions multiplied by `sign`).
struct Side {
  double sign;
  double v0, a0, vf, V, A, J;
  bool junction;   // the free-junction arc exists
  double tau_end;  // its length: |a0| / J
  double vc0;      // where the rise-fall part starts
  double D0, D1, Dc;  // D at the direct pulse, at vc0, at vc = V
  double P0, P1, Pc;  // P there

  struct Point {
    double D, P;
  };

  Point junction_point(double tau) const noexcept {
    Kin k{0.0, v0, a0};
    advance(k, tau, J);
    const Pulse p = velocity_pulse(k.v, k.a, vf, A, J);
    run_pulse(k, p);
    return {tau + p.duration(), k.p};
  }
  Point rise_fall_point(double vc) const noexcept {
    Kin k{0.0, v0, a0};
    const Pulse p1 = velocity_pulse(v0, a0, vc, A, J);
    run_pulse(k, p1);
    k.a = 0.0;
    const Pulse p2 = velocity_pulse(vc, 0.0, vf, A, J);
    run_pulse(k, p2);
    return {p1.duration() + p2.duration(), k.p};
  }
  // the rise-fall part, parametrised by x in [0, 1]: dense where it changes fast
  double vc_of(double x) const noexcept { return vc0 + (V - vc0) * x * x; }

  void init(double s, double v, double a, double v_target, double v_max, double a_max,
            double j_max) noexcept {
    sign = s;
    v0 = s * v;
    a0 = s * a;
    vf = s * v_target;
    V = v_max;
    A = a_max;
    J = j_max;
    const double vs = std::min(stop_velocity(v0, a0, J), V);
    junction = vf < vs && a0 < 0;
    tau_end = junction ? -a0 / J : 0.0;
    vc0 = std::max(vs, vf);
    const Pulse direct = velocity_pulse(v0, a0, vf, A, J);
    D0 = direct.duration();
    Kin k{0.0, v0, a0};
    run_pulse(k, direct);
    P0 = k.p;
    const Point first = junction ? junction_point(tau_end) : Point{D0, P0};
    D1 = first.D;
    P1 = first.P;
    const Point end = rise_fall_point(V);
    Dc = std::max(end.D, D1);
    Pc = end.P;
  }

  /// Where on the side the motion of duration T >= D0 lies.
  struct Located {
    int part;      // 0: free junction (param tau), 1: rise-fall (param x), 2: cruise (param t_c)
    double param;
    double P;      // the displacement (side coordinates)
  };
  Located locate(double T) const noexcept {
    const double dtol = 1e-13 * (1.0 + T);
    if (T >= Dc) return {2, T - Dc, Pc + V * (T - Dc)};
    if (junction && T <= D1) {
      double tau = 0.0;
      if (T > D0) {
        auto f = [&](double y) { return junction_point(y).D - T; };
        tau = solve_bracketed(f, 0.0, tau_end, D0 - T, D1 - T, dtol);
      }
      return {0, tau, junction_point(tau).P};
    }
    double x = 0.0;
    if (T > D1) {
      auto f = [&](double y) { return rise_fall_point(vc_of(y)).D - T; };
      x = solve_bracketed(f, 0.0, 1.0, D1 - T, Dc - T, dtol);
    }
    return {1, x, rise_fall_point(vc_of(x)).P};
  }
  /// The arcs of a located motion, jerk in real coordinates.
  void arcs(const Located& at, Arcs& out) const noexcept {
    if (at.part == 2) {
      add_pulse(out, velocity_pulse(v0, a0, V, A, J), sign);
      out.add(at.param, 0.0);
      add_pulse(out, velocity_pulse(V, 0.0, vf, A, J), sign);
    } else if (at.part == 0) {
      out.add(at.param, sign * J);
      Kin k{0.0, v0, a0};
      advance(k, at.param, J);
      add_pulse(out, velocity_pulse(k.v, k.a, vf, A, J), sign);
    } else {
      const double vc = vc_of(at.param);
      add_pulse(out, velocity_pulse(v0, a0, vc, A, J), sign);
      add_pulse(out, velocity_pulse(vc, 0.0, vf, A, J), sign);
    }
  }
};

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
    u[i] = k == 0 ? 0.0 : k == 1 ? kEndSample : k == last - 1 ? 1.0 - kEndSample : k == last ? 1.0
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
    if (ue <= bu[static_cast<std::size_t>(m - 1)] || ue >= u[static_cast<std::size_t>(last)]) continue;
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
  Roots roots;     // every duration (after the brake) at which a side reaches dp
  double optimum = 0;  // the joint's own shortest duration (absolute, with the brake)

  void init(double q0, double v0, double a0, double q1, double v1, double V, double A,
            double J, int samples) noexcept {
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
                 ptol, samples, [&](double x, Side::Point p) {
                   roots.add({p.D, side, {0, x * s.tau_end, p.P}});
                 });
    // rise (dipping to the stop velocity first when decelerating) to vc <= V, fall to vf
    const double v_lo = std::min({s.v0, stop_velocity(s.v0, s.a0, s.J), s.vf});
    if (!outside(target, v_lo, s.V, s.D1, s.Dc, ptol))
      part_roots([&](double x) { return s.rise_fall_point(s.vc_of(x)); }, s.P1, s.Pc, target, ptol,
                 samples, [&](double x, Side::Point p) { roots.add({p.D, side, {1, x, p.P}}); });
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
      if (!out.append(braking.t[static_cast<std::size_t>(i)], braking.j[static_cast<std::size_t>(i)]))
        return false;
    // the blend of two piecewise-constant jerk functions: cut at both's switches
    const double eps = 1e-15 * (1.0 + T);
    int iu = 0, il = 0;
    double ru = au.n ? au.t[0] : 0.0, rl = al.n ? al.t[0] : 0.0;  // what is left of each arc
    while (iu < au.n || il < al.n) {
      const double ju = iu < au.n ? au.j[static_cast<std::size_t>(iu)] : 0.0;
      const double jl = il < al.n ? al.j[static_cast<std::size_t>(il)] : 0.0;
      double dt;
      if (iu < au.n && il < al.n) dt = std::min(ru, rl);
      else dt = iu < au.n ? ru : rl;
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
                       int samples, std::array<JointPlan, kMaxJoints>& joints) noexcept {
  double t_min = 0.0;
  for (int i = 0; i < n; ++i) {
    JointPlan& jp = joints[static_cast<std::size_t>(i)];
    jp.init(from.q[i], from.v[i], from.a[i], to.q[i], to.v[i], limits.velocity[i],
            limits.acceleration[i], limits.jerk[i], samples);
    if (!std::isfinite(jp.optimum)) return -1.0;
    t_min = std::max(t_min, jp.optimum);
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
      if (i == cand.joint) jp.on_root(cand.root);
      else all = jp.reaches(cand.T);
    }
    if (all) return cand.T;
  }
  return -1.0;
}

}  // namespace

Status plan(const State& from, const Target& to, const Limits& limits, Trajectory& out) noexcept {
  out.n_ = 0;
  out.duration_ = 0.0;
  const Status status = check(from, &to.q, &to.v, limits);
  if (status != Status::kOk) return status;
  const int n = static_cast<int>(from.q.size());
  std::array<JointPlan, kMaxJoints> joints;
  double T = common_duration(from, to, limits, n, kSamples, joints);
  if (T < 0) T = common_duration(from, to, limits, n, kManySamples, joints);
  if (T < 0) return Status::kNoSolution;
  for (int i = 0; i < n; ++i)
    if (!joints[static_cast<std::size_t>(i)].build(T, out.joints_[static_cast<std::size_t>(i)]))
      return Status::kNoSolution;
  out.n_ = n;
  out.duration_ = T;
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
