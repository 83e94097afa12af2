#pragma once
// One joint's extremal motions (internal to the motion module; docs/motion.md,
// "How the generator works"):
//
//   velocity pulse  the fastest change from (v, a) to (v_t, 0): jerk s J, a
//                   plateau at s A when needed, jerk -s J (s the direction);
//   the brake       into the limits, from a state beyond them;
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
//
// Closed forms and bracketed root finding only: noexcept, no allocation.

#include <algorithm>
#include <array>
#include <cmath>

namespace splitloop::motion::extremal {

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

inline Pulse velocity_pulse(double v, double a, double vt, double A, double J) noexcept {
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
inline void brake(Kin& k, double V, double A, double J, Arcs& arcs) noexcept {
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
    if (vs > V || k.v > V)
      s = 1.0;
    else if (vs < -V || k.v < -V)
      s = -1.0;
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
  bool junction;      // the free-junction arc exists
  double tau_end;     // its length: |a0| / J
  double vc0;         // where the rise-fall part starts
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
    int part;  // 0: free junction (param tau), 1: rise-fall (param x), 2: cruise (param t_c)
    double param;
    double P;  // the displacement (side coordinates)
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

}  // namespace splitloop::motion::extremal
