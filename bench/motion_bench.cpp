// The motion generator (splitloop::motion::plan) on random cases, checked
// and timed, beside Ruckig (pantor/ruckig, the reference online trajectory
// generator) run on the same cases in this same process when the build
// found it (-DCMAKE_PREFIX_PATH=<ruckig install>; bench/README.md).
//
// Cases: random limits per joint (v_max in [0.2, 4], a_max in [0.5, 20],
// j_max in [2, 200]), a start state within them (|v0| <= v_max, |a0| <=
// a_max and the velocity at which a0 can reach 0 within +-v_max: a state
// from which the limits can be kept), positions in [-3, 3], and a target
// velocity in (-v_max, v_max) for half of the cases (0 for the others).
//
// Checked per case: solved; the end state (q, q', q'' of the integrated
// arcs within 1e-8 of the target); every
// limit at 2000 samples, at every switching time and at every velocity
// extremum inside an arc; with Ruckig, the duration against Ruckig's.
// Timed per case: one plan() call (and one Ruckig calculate()).
//
//   motion_bench [--cases N] [--joints N] [--seed S] [--near] [--quick] [--dump K]
//   (--dump K: print case K as a file for `splitloop plan --cases`)
//   (--near: targets within v_max^2 / a_max of the start, where a joint moving
//   the wrong way must turn back: the cases with blocked durations)

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "splitloop/motion/otg.hpp"

#ifdef SPLITLOOP_HAVE_RUCKIG
#include <ruckig/ruckig.hpp>
#endif

namespace sl = splitloop;
namespace mo = splitloop::motion;

namespace {

struct Case {
  mo::State from;
  mo::Target to;
  mo::Limits limits;
};

Case random_case(std::mt19937_64& rng, int n, bool moving_target, bool near) {
  auto u = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  Case c;
  for (auto* v : {&c.from.q, &c.from.v, &c.from.a, &c.to.q, &c.to.v, &c.limits.velocity,
                  &c.limits.acceleration, &c.limits.jerk})
    v->resize(n);
  for (int i = 0; i < n; ++i) {
    const double V = u(0.2, 4), A = u(0.5, 20), J = u(2, 200);
    c.limits.velocity[i] = V;
    c.limits.acceleration[i] = A;
    c.limits.jerk[i] = J;
    double v, a;
    do {
      v = u(-V, V);
      a = u(-A, A);
    } while (std::abs(v + a * std::abs(a) / (2 * J)) > V);
    c.from.q[i] = u(-3, 3);
    c.from.v[i] = v;
    c.from.a[i] = a;
    // near: a target within what one velocity reversal covers (the hard cases)
    c.to.q[i] = near ? c.from.q[i] + u(-1, 1) * V * V / A : u(-3, 3);
    c.to.v[i] = moving_target ? u(-V, V) : 0.0;
  }
  return c;
}

struct Distribution {
  double median, p99, max;
};

Distribution distribution(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  auto at = [&](double q) {
    return x[static_cast<std::size_t>(q * static_cast<double>(x.size() - 1))];
  };
  return {at(0.5), at(0.99), x.back()};
}

/// The largest excess over a limit anywhere on the trajectory, relative to the limit.
double worst_excess(const mo::Trajectory& t, const Case& c) {
  double worst = 0.0;
  auto note = [&](double value, double limit) {
    worst = std::max(worst, std::abs(value) / limit - 1.0);
  };
  for (int i = 0; i < t.size(); ++i) {
    const mo::JointProfile& p = t.joint(i);
    const double V = c.limits.velocity[i], A = c.limits.acceleration[i], J = c.limits.jerk[i];
    for (int k = 0; k < p.arcs(); ++k) {
      note(p.arc_jerk(k), J);
      note(p.v_at(k + 1), V);
      note(p.a_at(k + 1), A);
      // a velocity extremum inside the arc, where q'' crosses 0
      const double a = p.a_at(k), j = p.arc_jerk(k);
      const double len = p.arc_end(k) - (k ? p.arc_end(k - 1) : 0.0);
      if (j != 0.0 && -a / j > 0 && -a / j < len) note(p.v_at(k) - a * a / (2 * j), V);
    }
    constexpr int kSamples = 2000;
    for (int s = 0; s <= kSamples; ++s) {
      double q, v, a, jk;
      p.sample(t.duration() * s / kSamples, q, v, a, jk);
      note(v, V);
      note(a, A);
      note(jk, J);
    }
  }
  return worst;
}

/// How far the integrated motion ends from the target (before the profile
/// sets its end state to the target exactly), and the end state sampled.
double end_error(const mo::Trajectory& t, const Case& c) {
  double worst = 0.0;
  for (int i = 0; i < t.size(); ++i) worst = std::max(worst, t.joint(i).snap());
  sl::Vec q, v, a, j;
  t.sample(t.duration(), q, v, a, j);
  return std::max({worst, (q - c.to.q).cwiseAbs().maxCoeff(), (v - c.to.v).cwiseAbs().maxCoeff(),
                   a.cwiseAbs().maxCoeff()});
}

#ifdef SPLITLOOP_HAVE_RUCKIG
/// Ruckig's duration and compute time for the same case (dynamic DOFs).
struct RuckigPeer {
  explicit RuckigPeer(int n)
      : otg(static_cast<std::size_t>(n)),
        input(static_cast<std::size_t>(n)),
        trajectory(static_cast<std::size_t>(n)) {}
  ruckig::Ruckig<ruckig::DynamicDOFs> otg;
  ruckig::InputParameter<ruckig::DynamicDOFs> input;
  ruckig::Trajectory<ruckig::DynamicDOFs> trajectory;
  bool solve(const Case& c, double& duration, double& us) {
    const auto n = static_cast<std::size_t>(c.from.q.size());
    for (std::size_t i = 0; i < n; ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      input.current_position[i] = c.from.q[k];
      input.current_velocity[i] = c.from.v[k];
      input.current_acceleration[i] = c.from.a[k];
      input.target_position[i] = c.to.q[k];
      input.target_velocity[i] = c.to.v[k];
      input.target_acceleration[i] = 0.0;
      input.max_velocity[i] = c.limits.velocity[k];
      input.max_acceleration[i] = c.limits.acceleration[k];
      input.max_jerk[i] = c.limits.jerk[k];
    }
    const auto t0 = std::chrono::steady_clock::now();
    const auto result = otg.calculate(input, trajectory);
    us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    duration = trajectory.get_duration();
    return result == ruckig::Result::Working || result == ruckig::Result::Finished;
  }
};
#endif

int usage(const char* why) {
  std::fprintf(stderr,
               "motion_bench: %s\nusage: motion_bench [--cases N] [--joints N] [--seed S] [--near] "
               "[--quick] [--dump K]\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int cases = 10000, joints = 7;
  bool near = false;
  long dump = 0;  // print case K as a `splitloop plan --cases` file
  unsigned long seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&](long lo, long hi, long& out) {
      if (i + 1 >= argc) return false;
      char* end = nullptr;
      out = std::strtol(argv[++i], &end, 10);
      return *end == '\0' && out >= lo && out <= hi;
    };
    long v = 0;
    if (flag == "--quick")
      cases = 300;
    else if (flag == "--near")
      near = true;
    else if (flag == "--dump") {
      if (!value(1, 10000000, v)) return usage("--dump expects a case number");
      dump = v;
    } else if (flag == "--cases") {
      if (!value(1, 10000000, v)) return usage("--cases expects 1..10^7");
      cases = static_cast<int>(v);
    } else if (flag == "--joints") {
      if (!value(1, sl::kMaxJoints, v)) return usage("--joints expects 1..12");
      joints = static_cast<int>(v);
    } else if (flag == "--seed") {
      if (!value(0, 1L << 40, v)) return usage("--seed expects a number >= 0");
      seed = static_cast<unsigned long>(v);
    } else
      return usage(("unknown flag " + flag).c_str());
  }
  std::mt19937_64 rng(seed);
  std::vector<double> ours_us, intercept_us;
  int intercept_failed = 0, intercept_violations = 0;
  mo::Trajectory intercepted;
  int failed = 0, limit_violations = 0, end_violations = 0;
  double worst_limit = 0.0, worst_end = 0.0;
  mo::Trajectory trajectory;
#ifdef SPLITLOOP_HAVE_RUCKIG
  // the peer's figures exist only when it was found at build time
  RuckigPeer peer(joints);
  std::vector<double> peer_us, rel_diff;
  int peer_failed = 0, slower = 0, faster = 0;
  double worst_rel = 0.0;
#endif
  for (int k = 0; k < cases; ++k) {
    const Case c = random_case(rng, joints, k % 2 == 1, near);
    if (k + 1 == dump) {
      for (int i = 1; i <= joints; ++i)
        std::printf("%sq0_%d,v0_%d,a0_%d,q1_%d,v1_%d,vmax_%d,amax_%d,jmax_%d", i > 1 ? "," : "", i,
                    i, i, i, i, i, i, i);
      std::printf("\n");
      for (int i = 0; i < joints; ++i)
        std::printf("%s%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", i ? "," : "", c.from.q[i],
                    c.from.v[i], c.from.a[i], c.to.q[i], c.to.v[i], c.limits.velocity[i],
                    c.limits.acceleration[i], c.limits.jerk[i]);
      std::printf("\n");
      return 0;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const mo::Status status = mo::plan(c.from, c.to, c.limits, trajectory);
    ours_us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    if (status != mo::Status::kOk) {
      ++failed;
      std::printf("case %d: %s\n", k + 1,
                  std::string(sl::name_of(mo::kStatusNames, status)).c_str());
      continue;
    }
    // what a stream's setpoint costs: every joint on its own to meet the
    // target moving on at its velocity (a hair below the limit)
    {
      Case m = c;
      m.to.v *= 0.99;
      const auto i0 = std::chrono::steady_clock::now();
      const mo::Status si = mo::plan_intercept(m.from, m.to, m.limits, intercepted);
      intercept_us.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - i0).count());
      if (si != mo::Status::kOk)
        ++intercept_failed;
      else if (worst_excess(intercepted, m) > 1e-9)
        ++intercept_violations;
    }
    const double excess = worst_excess(trajectory, c), end = end_error(trajectory, c);
    worst_limit = std::max(worst_limit, excess);
    worst_end = std::max(worst_end, end);
    if (excess > 1e-9) ++limit_violations;
    if (end > 1e-8) ++end_violations;
#ifdef SPLITLOOP_HAVE_RUCKIG
    double duration = 0.0, us = 0.0;
    if (!peer.solve(c, duration, us)) {
      ++peer_failed;
      continue;
    }
    peer_us.push_back(us);
    const double rel = (trajectory.duration() - duration) / duration;
    rel_diff.push_back(rel);
    worst_rel = std::max(worst_rel, std::abs(rel));
    if (rel > 1e-3) {
      ++slower;
      if (slower <= 5)
        std::printf("case %d: %.9g s, Ruckig %.9g s\n", k + 1, trajectory.duration(), duration);
    }
    if (rel < -1e-3) ++faster;
#endif
  }
  std::printf("motion_bench: %d random %d-joint cases (seed %lu%s), half with a moving target\n",
              cases, joints, seed, near ? ", near targets" : "");
  std::printf(
      "  solved: %d of %d; end state off by > 1e-8: %d (worst %.2g); limits exceeded: %d (worst "
      "%.2g relative)\n",
      cases - failed, cases, end_violations, worst_end, limit_violations, worst_limit);
  const Distribution ours = distribution(ours_us);
  std::printf("  %-24s %10s %10s %10s\n", "compute per case [us]", "median", "p99", "max");
  std::printf("  %-24s %10.2f %10.2f %10.2f\n", "splitloop::motion::plan", ours.median, ours.p99,
              ours.max);
  const Distribution inter = distribution(intercept_us);
  std::printf("  %-24s %10.2f %10.2f %10.2f   (streaming: %d failed, %d beyond a limit)\n",
              "motion::plan_intercept", inter.median, inter.p99, inter.max, intercept_failed,
              intercept_violations);
#ifdef SPLITLOOP_HAVE_RUCKIG
  if (!peer_us.empty()) {
    const Distribution theirs = distribution(peer_us);
    std::printf("  %-24s %10.2f %10.2f %10.2f\n", "ruckig calculate", theirs.median, theirs.p99,
                theirs.max);
    // as every benchmark here: peer / splitloop, > 1 when splitloop is faster
    std::printf("  %-24s %9.2fx %9.2fx %9.2fx\n", "ratio (Ruckig / ours)",
                theirs.median / ours.median, theirs.p99 / ours.p99, theirs.max / ours.max);
    std::vector<double> abs_rel(rel_diff.size());
    std::transform(rel_diff.begin(), rel_diff.end(), abs_rel.begin(),
                   [](double x) { return std::abs(x); });
    const Distribution d = distribution(abs_rel);
    std::printf(
        "  duration vs Ruckig's: |relative difference| median %.2g, p99 %.2g, max %.2g; "
        "longer by > 0.1 %%: %d; shorter by > 0.1 %%: %d; Ruckig failed: %d\n",
        d.median, d.p99, worst_rel, slower, faster, peer_failed);
  }
#else
  std::printf("  (Ruckig not found at build time: no peer; bench/README.md says how to add it)\n");
#endif
  return failed || limit_violations || end_violations || intercept_failed || intercept_violations
             ? 1
             : 0;
}
