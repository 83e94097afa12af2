// The motion generator (splitloop::motion::plan): closed-form durations,
// limits and end states on random cases, synchronisation, the brake from
// beyond the limits, the stop, the statuses, and no allocation.
// (Time-optimality against Ruckig and against a linear program: bench/motion_bench
// and tests/motion/test_plan_lp.py.)

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "splitloop/motion/otg.hpp"
#include "support/alloc_counter.hpp"

namespace splitloop::motion {
namespace {

struct Case {
  State from;
  Target to;
  Limits limits;
};

Case rest_to_rest(double q0, double q1, double V, double A, double J) {
  Case c;
  c.from.q = Vec::Constant(1, q0);
  c.from.v = Vec::Zero(1);
  c.from.a = Vec::Zero(1);
  c.to.q = Vec::Constant(1, q1);
  c.to.v = Vec::Zero(1);
  c.limits.velocity = Vec::Constant(1, V);
  c.limits.acceleration = Vec::Constant(1, A);
  c.limits.jerk = Vec::Constant(1, J);
  return c;
}

/// A random case; `within`: a start from which the limits can be kept.
/// `!within`: a start up to twice beyond the limits, with limits under which
/// it can be brought back (a swing of the acceleration, A^2 / 2J, costs at most
/// half the velocity limit).
Case random_case(std::mt19937_64& rng, int n, bool within, bool near) {
  auto u = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  Case c;
  for (Vec* v : {&c.from.q, &c.from.v, &c.from.a, &c.to.q, &c.to.v, &c.limits.velocity,
                 &c.limits.acceleration, &c.limits.jerk})
    v->resize(n);
  for (int i = 0; i < n; ++i) {
    const double V = u(0.1, 5), J = u(1, 500);
    const double A = within ? u(0.2, 30) : u(0.2, std::sqrt(V * J));
    c.limits.velocity[i] = V;
    c.limits.acceleration[i] = A;
    c.limits.jerk[i] = J;
    double v, a;
    do {
      v = within ? u(-V, V) : u(-2 * V, 2 * V);
      a = within ? u(-A, A) : u(-2 * A, 2 * A);
    } while (within && std::abs(v + a * std::abs(a) / (2 * J)) > V);
    c.from.q[i] = u(-2, 2);
    c.from.v[i] = v;
    c.from.a[i] = a;
    c.to.q[i] = near ? c.from.q[i] + u(-1, 1) * V * V / A : u(-2, 2);
    c.to.v[i] = u(0, 1) < 0.5 ? u(-V, V) : 0.0;
  }
  return c;
}

/// The largest excess over a limit (relative) from time `from_t` on: at every
/// arc end, at every velocity extremum inside an arc, and on a fine grid.
double worst_excess(const Trajectory& t, const Limits& lim, double from_t = 0.0) {
  double worst = 0.0;
  for (int i = 0; i < t.size(); ++i) {
    const JointProfile& p = t.joint(i);
    const double V = lim.velocity[i], A = lim.acceleration[i], J = lim.jerk[i];
    auto note = [&](double t_at, double value, double limit) {
      if (t_at >= from_t) worst = std::max(worst, std::abs(value) / limit - 1.0);
    };
    for (int k = 0; k < p.arcs(); ++k) {
      const double t0 = k ? p.arc_end(k - 1) : 0.0, t1 = p.arc_end(k);
      note(t1, p.arc_jerk(k), J);
      note(t1, p.v_at(k + 1), V);
      note(t1, p.a_at(k + 1), A);
      const double a = p.a_at(k), j = p.arc_jerk(k);
      if (j != 0.0 && -a / j > 0 && -a / j < t1 - t0)
        note(t0 - a / j, p.v_at(k) - a * a / (2 * j), V);
    }
    for (int s = 0; s <= 500; ++s) {
      const double ts = t.duration() * s / 500;
      double q, v, a, j;
      p.sample(ts, q, v, a, j);
      note(ts, v, V);
      note(ts, a, A);
      note(ts, j, J);
    }
  }
  return worst;
}

/// The end state, exactly; and the integrated arcs arriving there (within
/// rounding of the way travelled).
void expect_end_state(const Trajectory& t, const Target& to, double tolerance = 1e-10) {
  Vec q, v, a, j;
  t.sample(t.duration(), q, v, a, j);
  for (int i = 0; i < t.size(); ++i) {
    EXPECT_EQ(q[i], to.q[i]) << "joint " << i + 1;
    EXPECT_EQ(v[i], to.v[i]) << "joint " << i + 1;
    EXPECT_EQ(a[i], 0.0) << "joint " << i + 1;
  }
  for (int i = 0; i < t.size(); ++i) {
    double way = 0.0;  // the way travelled, bounded by the arcs' end positions
    for (int k = 0; k <= t.joint(i).arcs(); ++k) way = std::max(way, std::abs(t.joint(i).q_at(k)));
    // the integrated arcs reach it within rounding
    EXPECT_LE(t.joint(i).snap(), tolerance * (1 + way)) << "joint " << i + 1;
  }
}

TEST(Otg, RestToRestWithEveryLimitReachedTakesTheClosedFormTime) {
  // T = dq / V + V / A + A / J when the motion reaches V and A
  const Case c = rest_to_rest(0.0, 10.0, 1.0, 2.0, 10.0);
  Trajectory t;
  ASSERT_EQ(plan(c.from, c.to, c.limits, t), Status::kOk);
  EXPECT_NEAR(t.duration(), 10.0 / 1.0 + 1.0 / 2.0 + 2.0 / 10.0, 1e-12);
  expect_end_state(t, c.to);
}

TEST(Otg, ShortRestToRestReachingNoLimitTakesFourJerkArcs) {
  // jerk +J, -J, -J, +J for T / 4 each: dq = 2 J (T / 4)^3
  const double dq = 0.01, J = 10.0;
  const Case c = rest_to_rest(1.0, 1.0 + dq, 1.0, 2.0, J);
  Trajectory t;
  ASSERT_EQ(plan(c.from, c.to, c.limits, t), Status::kOk);
  EXPECT_NEAR(t.duration(), 4.0 * std::cbrt(dq / (2 * J)), 1e-12);
  EXPECT_EQ(t.joint(0).arcs(), 4);
  expect_end_state(t, c.to);
}

TEST(Otg, AlreadyThereTakesNoTime) {
  Case c = rest_to_rest(0.5, 0.5, 1.0, 1.0, 1.0);
  Trajectory t;
  ASSERT_EQ(plan(c.from, c.to, c.limits, t), Status::kOk);
  EXPECT_EQ(t.duration(), 0.0);
  expect_end_state(t, c.to);
}

TEST(Otg, RandomCasesKeepEveryLimitAndEndExactlyAtTheTarget) {
  std::mt19937_64 rng(7);
  Trajectory t;
  for (int k = 0; k < 3000; ++k) {
    const int n = 1 + k % 7;
    const Case c = random_case(rng, n, true, k % 3 == 0);
    ASSERT_EQ(plan(c.from, c.to, c.limits, t), Status::kOk) << "case " << k;
    ASSERT_LE(worst_excess(t, c.limits), 1e-9) << "case " << k;
    expect_end_state(t, c.to);
    if (HasFailure()) FAIL() << "case " << k;
  }
}

TEST(Otg, EveryJointFinishesAtTheCommonDurationNoSoonerThanItsOwnOptimum) {
  std::mt19937_64 rng(11);
  Trajectory t;
  for (int k = 0; k < 2000; ++k) {
    const Case c = random_case(rng, 6, true, k % 2 == 0);
    ASSERT_EQ(plan(c.from, c.to, c.limits, t), Status::kOk);
    double slowest = 0.0;
    for (int i = 0; i < 6; ++i) {
      const double alone =
          joint_duration(c.from.q[i], c.from.v[i], c.from.a[i], c.to.q[i], c.to.v[i],
                         c.limits.velocity[i], c.limits.acceleration[i], c.limits.jerk[i]);
      slowest = std::max(slowest, alone);
      ASSERT_NEAR(t.joint(i).duration(), t.duration(), 1e-9 * (1 + t.duration()))
          << "case " << k << " joint " << i + 1;
    }
    ASSERT_GE(t.duration(), slowest - 1e-12 * (1 + slowest)) << "case " << k;
  }
}

// A minimum duration: the motion lasts at least that long, exactly that long
// when every joint can arrive then, keeps the limits and ends on the target;
// between the time-optimal duration and the one found no joint set could
// arrive (checked at the time-optimal one and at the minimum).
TEST(Otg, AMinimumDurationIsKeptWithTheLimitsAndTheTarget) {
  std::mt19937_64 rng(23);
  Trajectory fastest, t;
  int exact = 0;
  for (int k = 0; k < 2000; ++k) {
    const int n = 1 + k % 7;
    const Case c = random_case(rng, n, true, k % 3 == 0);
    ASSERT_EQ(plan(c.from, c.to, c.limits, fastest), Status::kOk) << "case " << k;
    const double stretch = std::uniform_real_distribution<double>(0.5, 3.0)(rng);
    const double minimum = fastest.duration() * stretch;
    ASSERT_EQ(plan(c.from, c.to, c.limits, t, minimum), Status::kOk) << "case " << k;
    ASSERT_GE(t.duration(), std::max(minimum, fastest.duration()) - 1e-12 * (1 + minimum))
        << "case " << k;
    if (stretch <= 1.0) {
      ASSERT_NEAR(t.duration(), fastest.duration(), 1e-12 * (1 + minimum)) << "case " << k;
    }
    if (std::abs(t.duration() - std::max(minimum, fastest.duration())) < 1e-9) ++exact;
    ASSERT_LE(worst_excess(t, c.limits), 1e-9) << "case " << k;
    expect_end_state(t, c.to);
    if (HasFailure()) FAIL() << "case " << k;
  }
  // rest-to-rest and most moving cases can be slowed to any duration
  EXPECT_GT(exact, 1900);
  Trajectory bad;
  const Case c = rest_to_rest(0, 1, 1, 1, 1);
  EXPECT_EQ(plan(c.from, c.to, c.limits, bad, -1.0), Status::kNotFinite);
  EXPECT_EQ(plan(c.from, c.to, c.limits, bad, HUGE_VAL), Status::kNotFinite);
}

// The position range over a motion: every sampled position inside it, and
// its ends reached (to within a fine grid's resolution).
TEST(Otg, ThePositionRangeHoldsEverySampleAndIsReached) {
  std::mt19937_64 rng(31);
  Trajectory t;
  for (int k = 0; k < 500; ++k) {
    const Case c = random_case(rng, 3, true, k % 2 == 0);
    ASSERT_EQ(plan(c.from, c.to, c.limits, t), Status::kOk);
    for (int i = 0; i < 3; ++i) {
      double lo = 0, hi = 0;
      t.joint(i).position_range(lo, hi);
      double smin = HUGE_VAL, smax = -HUGE_VAL;
      const int grid = 4000;
      for (int g = 0; g <= grid; ++g) {
        double q, v, a, j;
        t.joint(i).sample(t.duration() * g / grid, q, v, a, j);
        smin = std::min(smin, q);
        smax = std::max(smax, q);
      }
      const double step = c.limits.velocity[i] * t.duration() / grid;
      ASSERT_LE(lo, smin + 1e-12) << "case " << k;
      ASSERT_GE(hi, smax - 1e-12) << "case " << k;
      ASSERT_GE(lo, smin - step) << "case " << k;
      ASSERT_LE(hi, smax + step) << "case " << k;
    }
  }
}

// Each joint on its own: at its own optimum (joint_duration), on its target,
// within the limits; intercepting a moving target: meeting it where it is by
// then, at its velocity, within the limits in the world frame.
TEST(Otg, PlanEachAndInterceptKeepTheLimitsAndMeetTheirTargets) {
  std::mt19937_64 rng(37);
  Trajectory t;
  for (int k = 0; k < 1000; ++k) {
    Case c = random_case(rng, 4, true, k % 2 == 0);
    ASSERT_EQ(plan_each(c.from, c.to, c.limits, t), Status::kOk) << "case " << k;
    ASSERT_LE(worst_excess(t, c.limits), 1e-9) << "case " << k;
    for (int i = 0; i < 4; ++i) {
      const JointProfile& p = t.joint(i);
      EXPECT_NEAR(p.duration(),
                  joint_duration(c.from.q[i], c.from.v[i], c.from.a[i], c.to.q[i], c.to.v[i],
                                 c.limits.velocity[i], c.limits.acceleration[i], c.limits.jerk[i]),
                  1e-9 * (1 + p.duration()))
          << "case " << k << " joint " << i + 1;
      EXPECT_DOUBLE_EQ(p.q_at(p.arcs()), c.to.q[i]);
      EXPECT_DOUBLE_EQ(p.v_at(p.arcs()), c.to.v[i]);
    }
    // the target moves on at to.v (strictly below the limit)
    for (int i = 0; i < 4; ++i) c.to.v[i] *= 0.99;
    ASSERT_EQ(plan_intercept(c.from, c.to, c.limits, t), Status::kOk) << "case " << k;
    ASSERT_LE(worst_excess(t, c.limits), 1e-9) << "case " << k;
    for (int i = 0; i < 4; ++i) {
      const JointProfile& p = t.joint(i);
      EXPECT_NEAR(p.q_at(p.arcs()), c.to.q[i] + c.to.v[i] * p.duration(),
                  1e-9 * (1 + p.duration()));
      EXPECT_DOUBLE_EQ(p.v_at(p.arcs()), c.to.v[i]);
      EXPECT_LE(p.snap(), 1e-8);
    }
    // a joint that meets its target before the slowest moves on with it,
    // through the trajectory's end too (it once jumped back there)
    Vec q0, v0, a0, j0, q1, v1, a1, j1;
    t.sample(t.duration() - 1e-7, q0, v0, a0, j0);
    t.sample(t.duration() + 1e-7, q1, v1, a1, j1);
    for (int i = 0; i < 4; ++i)
      EXPECT_NEAR(q1[i], q0[i], 2e-7 * (1 + std::abs(v0[i]))) << "case " << k << " joint " << i + 1;
    if (HasFailure()) FAIL() << "case " << k;
  }
}

TEST(Otg, LooserLimitsNeverMakeAJointSlower) {
  // the set of motions only grows: a shorter optimum must never appear with
  // tighter limits (catches a missed earlier solution)
  std::mt19937_64 rng(5);
  auto u = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  for (int k = 0; k < 5000; ++k) {
    const Case c = random_case(rng, 1, true, k % 2 == 0);
    const double V = c.limits.velocity[0], A = c.limits.acceleration[0], J = c.limits.jerk[0];
    const double base =
        joint_duration(c.from.q[0], c.from.v[0], c.from.a[0], c.to.q[0], c.to.v[0], V, A, J);
    ASSERT_GE(base, 0.0);
    const double f = u(1.0, 2.0);
    for (int which = 0; which < 3; ++which) {
      const double looser =
          joint_duration(c.from.q[0], c.from.v[0], c.from.a[0], c.to.q[0], c.to.v[0],
                         which == 0 ? V * f : V, which == 1 ? A * f : A, which == 2 ? J * f : J);
      ASSERT_LE(looser, base * (1 + 1e-9) + 1e-12) << "case " << k << " limit " << which;
    }
  }
}

TEST(Otg, AStartBeyondTheLimitsBrakesIntoThemAndThenKeepsThem) {
  std::mt19937_64 rng(3);
  Trajectory t;
  int braked = 0;
  for (int k = 0; k < 2000; ++k) {
    const Case c = random_case(rng, 3, false, false);
    ASSERT_EQ(plan(c.from, c.to, c.limits, t), Status::kOk) << "case " << k;
    expect_end_state(t, c.to);
    // the brake is the first arcs at the largest jerk; after it, every limit holds
    double brake_end = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double V = c.limits.velocity[i], A = c.limits.acceleration[i], J = c.limits.jerk[i];
      const double v0 = c.from.v[i], a0 = c.from.a[i];
      if (std::abs(a0) <= A && std::abs(v0 + a0 * std::abs(a0) / (2 * J)) <= V && std::abs(v0) <= V)
        continue;
      ++braked;
      // the brake ends at the first switch where the state is within the limits
      const JointProfile& p = t.joint(i);
      const double e = 1 + 1e-12;
      int arc = 0;
      while (arc < p.arcs() &&
             (std::abs(p.a_at(arc)) > A * e || std::abs(p.v_at(arc)) > V * e ||
              std::abs(p.v_at(arc) + p.a_at(arc) * std::abs(p.a_at(arc)) / (2 * J)) > V * e)) {
        EXPECT_NEAR(std::abs(p.arc_jerk(arc)) + (p.arc_jerk(arc) == 0 ? J : 0), J, 1e-12 * J)
            << "a brake arc at neither the largest jerk nor a plateau";
        ++arc;
      }
      brake_end = std::max(brake_end, arc ? p.arc_end(arc - 1) : 0.0);
    }
    ASSERT_LE(worst_excess(t, c.limits, brake_end + 1e-9), 1e-6) << "case " << k;
    if (HasFailure()) FAIL() << "case " << k;
  }
  EXPECT_GT(braked, 1000);  // the cases did start beyond the limits
}

TEST(Otg, AStartNoMotionCanBringIntoTheLimitsStillEndsAtTheTarget) {
  // A^2 / 2J far above V: near the acceleration limit, every motion overshoots
  std::mt19937_64 rng(4);
  auto u = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  Trajectory t;
  for (int k = 0; k < 1000; ++k) {
    Case c = rest_to_rest(u(-1, 1), u(-1, 1), u(0.05, 0.5), u(5, 30), u(5, 50));
    c.from.v[0] = u(-3, 3) * c.limits.velocity[0];
    c.from.a[0] = u(-2, 2) * c.limits.acceleration[0];
    ASSERT_EQ(plan(c.from, c.to, c.limits, t), Status::kOk) << "case " << k;
    expect_end_state(t, c.to, 1e-9);  // motions of hundreds of rad: rounding grows with the way
    if (HasFailure()) FAIL() << "case " << k;
  }
}

TEST(Otg, TheStopBringsEveryJointToRestWithinItsLimits) {
  std::mt19937_64 rng(9);
  Trajectory t;
  for (int k = 0; k < 1000; ++k) {
    const Case c = random_case(rng, 5, true, false);
    ASSERT_EQ(plan_stop(c.from, c.limits, t), Status::kOk);
    ASSERT_LE(worst_excess(t, c.limits), 1e-9);
    Vec q, v, a, j;
    t.sample(t.duration(), q, v, a, j);
    EXPECT_LE(v.cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LE(a.cwiseAbs().maxCoeff(), 1e-9);
    double slowest = 0.0;
    for (int i = 0; i < 5; ++i) slowest = std::max(slowest, t.joint(i).duration());
    EXPECT_DOUBLE_EQ(t.duration(), slowest);
  }
}

TEST(Otg, BadInputGetsItsStatusAndAnEmptyTrajectory) {
  const Case good = rest_to_rest(0, 1, 1, 1, 1);
  Trajectory t;
  Case c = good;
  c.to.q = Vec::Zero(2);
  EXPECT_EQ(plan(c.from, c.to, c.limits, t), Status::kBadSize);
  EXPECT_EQ(t.size(), 0);
  c = good;
  c.from.v[0] = std::nan("");
  EXPECT_EQ(plan(c.from, c.to, c.limits, t), Status::kNotFinite);
  c = good;
  c.limits.jerk[0] = HUGE_VAL;
  EXPECT_EQ(plan(c.from, c.to, c.limits, t), Status::kNotFinite);
  c = good;
  c.limits.acceleration[0] = 0.0;
  EXPECT_EQ(plan(c.from, c.to, c.limits, t), Status::kBadLimits);
  c = good;
  c.limits.velocity[0] = -1.0;
  EXPECT_EQ(plan_stop(c.from, c.limits, t), Status::kBadLimits);
  c = good;
  c.to.v[0] = 1.5;
  EXPECT_EQ(plan(c.from, c.to, c.limits, t), Status::kTargetTooFast);
  c = good;
  for (Vec* v : {&c.from.q, &c.from.v, &c.from.a, &c.to.q, &c.to.v, &c.limits.velocity,
                 &c.limits.acceleration, &c.limits.jerk})
    v->resize(0);
  EXPECT_EQ(plan(c.from, c.to, c.limits, t), Status::kBadSize);
  EXPECT_EQ(t.size(), 0);
  EXPECT_LT(joint_duration(0, 0, 0, 1, 0, 1, 0, 1), 0.0);
  for (const auto& [status, word] : kStatusNames) EXPECT_FALSE(word.empty());
}

TEST(Otg, PlanningAndSamplingAllocateNothing) {
  std::mt19937_64 rng(1);
  std::vector<Case> cases;
  for (int k = 0; k < 200; ++k) cases.push_back(random_case(rng, 7, k % 2 == 0, k % 3 == 0));
  Trajectory t;
  Vec q(7), v(7), a(7), j(7);
  test::AllocCounter counter;
  for (const Case& c : cases) {
    (void)plan(c.from, c.to, c.limits, t);
    t.sample(0.5 * t.duration(), q, v, a, j);
    (void)plan_stop(c.from, c.limits, t);
  }
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
// plan() never returns a motion one of whose joints ends before the common
// duration (it would move on at its target velocity, away from its target):
// the fuzzer's case, limits far beyond any arm's, is planned consistently or
// refused as no solution.
TEST(Plan, EveryJointLastsTheCommonDurationOrThereIsNoSolution) {
  const State from{Vec(Eigen::Vector2d(0, 2.2222222222e11)), Vec(Eigen::Vector2d(3, 0)),
                   Vec(Eigen::Vector2d(9, 4))};
  const Target to{Vec(Eigen::Vector2d(0.16, 0)), Vec(Eigen::Vector2d(1, 0))};
  const Limits lim{Vec(Eigen::Vector2d(6.67e88, 1999999)), Vec(Eigen::Vector2d(0.1, 39992)),
                   Vec(Eigen::Vector2d(1, 3.67e30))};
  Trajectory t;
  const Status s = plan(from, to, lim, t);
  if (s == Status::kOk) {
    for (int i = 0; i < 2; ++i)
      EXPECT_NEAR(t.joint(i).duration(), t.duration(), 1e-9 * t.duration()) << "joint " << i + 1;
  } else {
    EXPECT_EQ(s, Status::kNoSolution);
  }
}

}  // namespace splitloop::motion
