// References through waypoints (control/trajectory.hpp): the spline through
// every waypoint at its time, continuous in q, q', q'', at rest at both ends;
// refused naming the segment beyond a limit; the rest-to-rest motions without
// times; sampling without allocation.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "splitloop/control/reference.hpp"
#include "splitloop/core/error.hpp"
#include "support/alloc_counter.hpp"

namespace splitloop::control {
namespace {

using ::testing::HasSubstr;

WaypointLimits limits(int n, double v, double a, double j) {
  return {Vec::Constant(n, v), Vec::Constant(n, a), Vec::Constant(n, j)};
}

const std::vector<double> kWaypoints = {0.0, 0.0,  0.6,  -0.4, 0.6, -0.7,
                                        0.6, -0.4, -0.5, -0.2, 0.0, 0.0};
const std::vector<double> kTimes = {0.0, 1.5, 2.5, 3.5, 5.5, 7.5};

TEST(TrajectorySpline, PassesThroughEveryWaypointAtItsTimeAndRestsAtBothEnds) {
  const JerkTable t = JerkTable::spline(kWaypoints, kTimes, 2, limits(2, 5, 50, 500), "test");
  ReferenceSample s;
  for (std::size_t k = 0; k < kTimes.size(); ++k) {
    t.sample(kTimes[k], s);
    for (int i = 0; i < 2; ++i)
      EXPECT_NEAR(s.q[i], kWaypoints[2 * k + static_cast<std::size_t>(i)], 1e-12) << k;
  }
  for (double at : {0.0, 7.5}) {
    t.sample(at, s);
    EXPECT_NEAR(s.v.cwiseAbs().maxCoeff(), 0.0, 1e-12);
    EXPECT_NEAR(s.a.cwiseAbs().maxCoeff(), 0.0, 1e-12);
  }
  // before the first and after the last waypoint: held, at rest
  for (double at : {-1.0, 9.0}) {
    t.sample(at, s);
    EXPECT_EQ(s.v.cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(s.j.cwiseAbs().maxCoeff(), 0.0);
  }
  EXPECT_DOUBLE_EQ(t.end(), 7.5);
}

// Two equal waypoints in a row of a joint are a hold: it rests there
// exactly (a spline through them overshot a quill's limit by 10-30 mm), and
// its splines on either side are at rest there.
TEST(TrajectorySpline, EqualWaypointsInARowAreAHold) {
  const JerkTable t = JerkTable::spline(kWaypoints, kTimes, 2, limits(2, 5, 50, 500), "test");
  ReferenceSample s;
  double highest = -1e9;
  for (double at = 0.0; at <= 7.5; at += 1e-3) {
    t.sample(at, s);
    highest = std::max(highest, s.q[0]);
    if (at >= 1.5 + 1e-9 && at <= 3.5 - 1e-9) {  // joint 1 holds 0.6 from 1.5 to 3.5 s
      EXPECT_EQ(s.q[0], 0.6) << at;
      EXPECT_EQ(s.v[0], 0.0) << at;
    }
  }
  EXPECT_LE(highest, 0.6 + 1e-12);  // never past the held waypoint
  // joint 2 (-0.4, -0.7, -0.4) still passes through its waypoints smoothly
  t.sample(2.5, s);
  EXPECT_NEAR(s.q[1], -0.7, 1e-12);
}

TEST(TrajectorySpline, PositionVelocityAndAccelerationAreContinuousJerkBounded) {
  const JerkTable t = JerkTable::spline(kWaypoints, kTimes, 2, limits(2, 5, 50, 500), "test");
  ReferenceSample a, b;
  const double h = 1e-7;
  double worst_jerk = 0.0;
  for (double at = 0.0; at <= 7.5; at += 0.0137) {
    t.sample(at, a);
    t.sample(at + h, b);
    EXPECT_LE((b.q - a.q).cwiseAbs().maxCoeff(), 10 * h);    // |q'| <= 5
    EXPECT_LE((b.v - a.v).cwiseAbs().maxCoeff(), 100 * h);   // |q''| <= 50
    EXPECT_LE((b.a - a.a).cwiseAbs().maxCoeff(), 1000 * h);  // |q'''| <= 500
    // the derivatives are those of the motion
    EXPECT_NEAR((b.q[0] - a.q[0]) / h, a.v[0], 1e-5);
    EXPECT_NEAR((b.v[1] - a.v[1]) / h, a.a[1], 1e-4);
    worst_jerk = std::max(worst_jerk, a.j.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(worst_jerk, 0.0);
}

TEST(TrajectorySpline, BeyondALimitIsRefusedNamingTheSegmentJointAndKey) {
  try {
    JerkTable::spline(kWaypoints, kTimes, 2, limits(2, 5, 50, 1.0), "wp.csv");
    FAIL() << "no refusal";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("wp.csv: segment "));
    EXPECT_THAT(std::string(e.what()), HasSubstr("(reference.limits.jerk)"));
    EXPECT_THAT(std::string(e.what()), HasSubstr("give the segment more time"));
  }
  // a fast segment: 1 rad in 0.1 s
  const std::vector<double> w = {0.0, 1.0};
  try {
    JerkTable::spline(w, {0.0, 0.1}, 1, limits(1, 2.5, 1e6, 1e9), "fast.csv");
    FAIL() << "no refusal";
  } catch (const Error& e) {
    EXPECT_THAT(
        std::string(e.what()),
        HasSubstr("fast.csv: segment 1 (waypoints 1 to 2, t = 0 to 0.1 s), joint 1: expected "
                  "|q_d'| <= 2.5 (reference.limits.velocity)"));
  }
}

TEST(TrajectorySpline, BadTimesAndShapesAreRefused) {
  EXPECT_THROW(JerkTable::spline(kWaypoints, {0, 1, 1, 2, 3, 4}, 2, limits(2, 5, 50, 500), "t"),
               Error);
  EXPECT_THROW(JerkTable::spline(kWaypoints, {0, 1, 2}, 2, limits(2, 5, 50, 500), "t"), Error);
  EXPECT_THROW(JerkTable::spline({0.0, 1.0}, {0.0}, 2, limits(2, 5, 50, 500), "t"), Error);
  EXPECT_THROW(JerkTable::spline(kWaypoints, kTimes, 2, limits(2, 5, 0, 500), "t"), Error);
  try {
    JerkTable::spline(kWaypoints, {0, 1, 0.5, 2, 3, 4}, 2, limits(2, 5, 50, 500), "t.csv");
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()),
                HasSubstr("t.csv: waypoint 3: expected a time after the previous one"));
  }
}

TEST(TrajectoryRestToRest, StopsAtEveryWaypointWithinTheLimits) {
  const WaypointLimits lim = limits(2, 1.0, 3.0, 20.0);
  const JerkTable t = JerkTable::rest_to_rest(kWaypoints, 2, lim, "test");
  ReferenceSample s;
  int at_waypoint = 0;
  std::size_t next = 1;
  double worst_v = 0, worst_a = 0, worst_j = 0;
  for (double at = 0.0; at <= t.end() + 0.01; at += 0.001) {
    t.sample(at, s);
    worst_v = std::max(worst_v, s.v.cwiseAbs().maxCoeff());
    worst_a = std::max(worst_a, s.a.cwiseAbs().maxCoeff());
    worst_j = std::max(worst_j, s.j.cwiseAbs().maxCoeff());
    if (next < 6 && std::abs(s.q[0] - kWaypoints[2 * next]) < 1e-6 &&
        std::abs(s.q[1] - kWaypoints[2 * next + 1]) < 1e-6 && s.v.cwiseAbs().maxCoeff() < 1e-3) {
      ++at_waypoint;
      ++next;
    }
  }
  EXPECT_EQ(at_waypoint, 5);  // every waypoint after the first, in order, at rest
  EXPECT_LE(worst_v, 1.0 * (1 + 1e-9));
  EXPECT_LE(worst_a, 3.0 * (1 + 1e-9));
  EXPECT_LE(worst_j, 20.0 * (1 + 1e-9));
  t.sample(t.end() + 1.0, s);
  EXPECT_EQ(s.q[0], 0.0);
  EXPECT_EQ(s.q[1], 0.0);
}

TEST(TrajectoryReference, SamplingAllocatesNothing) {
  ReferenceSpec spec;
  spec.type = ReferenceType::kTrajectory;
  spec.base = Vec::Zero(2);
  spec.waypoints = kWaypoints;
  spec.waypoint_times = kTimes;
  spec.limits = limits(2, 5, 50, 500);
  const Reference ref(spec);
  ReferenceSample s;
  ref.sample(0, s);
  test::AllocCounter counter;
  for (TimeNs t = 0; t < from_seconds(8.0); t += kNsPerMs) ref.sample(t, s);
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
}  // namespace splitloop::control
