// Timed paths (a ROS 2 JointTrajectory's waypoints, docs/motion.md "ROS 2"):
// motion::check_path refuses what the limits cannot make, naming the point;
// fill_velocities gives a positions-only path velocities that never
// overshoot; the Tracker follows a path from its own state without a jump,
// passing every waypoint at its time within the limits, at rest at the last;
// a new path replaces the one followed; points already due are skipped.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "splitloop/control/controller.hpp"
#include "splitloop/control/reference.hpp"
#include "splitloop/motion/path.hpp"

namespace splitloop::control {
namespace {

constexpr double kDt = 1e-3;
using ::testing::HasSubstr;

const motion::Limits kLimits{Vec3(1.0, 2.0, 3.0), Vec3(4.0, 6.0, 9.0), Vec3(40.0, 60.0, 90.0)};
const Vec kLower = Vec3(-2.0, -2.0, -2.0), kUpper = Vec3(2.0, 2.0, 2.0);

motion::TimedPath path_of(const std::vector<std::pair<double, Vec3>>& points) {
  motion::TimedPath p;
  p.reset(3);
  for (const auto& [t, q] : points) {
    motion::TimedPath::Point pt;
    pt.t = t;
    for (int i = 0; i < 3; ++i) pt.q[static_cast<std::size_t>(i)] = q[i];
    EXPECT_TRUE(p.append(pt));
  }
  motion::fill_velocities(p, kLimits.velocity);
  return p;
}

TEST(TimedPath, CheckRefusesWhatTheLimitsCannotMakeNamingThePoint) {
  // fine: slow enough
  EXPECT_EQ(motion::check_path(path_of({{1.0, Vec3(0.1, 0, 0)},
                                        {2.0, Vec3(0.3, 0.2, -0.1)},
                                        {3.5, Vec3(0.2, 0.0, 0.0)}}),
                               kLimits, kLower, kUpper),
            "");
  // joint 1 cannot move 1.5 rad in 0.5 s at 1 rad/s
  EXPECT_THAT(motion::check_path(path_of({{1.0, Vec3(0, 0, 0)}, {1.5, Vec3(1.5, 0, 0)}}), kLimits,
                                 kLower, kUpper),
              HasSubstr("points 1 to 2: 0.5 s apart, but the limits need"));
  EXPECT_THAT(motion::check_path(path_of({{1.0, Vec3(0, 0, 0)}, {1.0, Vec3(0.1, 0, 0)}}), kLimits,
                                 kLower, kUpper),
              HasSubstr("point 2: time_from_start 1 s"));
  EXPECT_THAT(motion::check_path(path_of({{1.0, Vec3(0, 2.5, 0)}}), kLimits, kLower, kUpper),
              HasSubstr("point 1, joint 2: position 2.5 outside the joint's limits"));
  motion::TimedPath fast = path_of({{1.0, Vec3(0, 0, 0)}, {3.0, Vec3(0.1, 0, 0)}});
  fast.point(0).v[2] = 3.5;
  EXPECT_THAT(motion::check_path(fast, kLimits, kLower, kUpper),
              HasSubstr("point 1, joint 3: velocity 3.5 beyond the limit 3"));
  motion::TimedPath nan = path_of({{1.0, Vec3(0, 0, 0)}});
  nan.point(0).q[0] = std::nan("");
  EXPECT_THAT(motion::check_path(nan, kLimits, kLower, kUpper), HasSubstr("not a finite number"));
  // arriving fast at a point near the limit carries the motion past it
  motion::TimedPath over =
      path_of({{1.0, Vec3(1.5, 0, 0)}, {2.2, Vec3(1.95, 0, 0)}, {6.0, Vec3(1.0, 0, 0)}});
  over.point(1).v[0] = 0.9;
  EXPECT_THAT(motion::check_path(over, kLimits, kLower, kUpper),
              HasSubstr("would pass the joint's limits"));
}

TEST(TimedPath, VelocitiesForPositionsOnlyRestAtTurnsAndNeverExceedASlope) {
  const motion::TimedPath p = path_of({{0.0, Vec3(0, 0, 0)},
                                       {1.0, Vec3(0.4, 0.2, 0)},
                                       {2.0, Vec3(0.6, -0.2, 0)},
                                       {3.0, Vec3(0.7, -0.4, 0)}});
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(p.point(0).v[static_cast<std::size_t>(i)], 0.0);
    EXPECT_EQ(p.point(3).v[static_cast<std::size_t>(i)], 0.0);
  }
  EXPECT_NEAR(p.point(1).v[0], 2 * 0.4 * 0.2 / 0.6, 1e-12);  // harmonic mean of 0.4 and 0.2
  EXPECT_EQ(p.point(1).v[1], 0.0);                           // joint 2 turns at point 2
  EXPECT_LE(p.point(2).v[0], 0.2);
  EXPECT_GE(p.point(2).v[0], 0.1);
  EXPECT_EQ(p.point(1).v[2], 0.0);  // joint 3 rests
}

struct Follower {
  Tracker tracker;
  Vec q = Vec::Zero(3), v = Vec::Zero(3), y = Vec::Zero(3);
  ReferenceSample last;
  bool have_last = false;
  double worst_excess = 0.0, worst_jump = 0.0;
  Follower() {
    LawSpec law;
    law.sosm.w_max = Vec3(230, 1330, 10220);
    tracker.configure(control::paper_reference(ReferenceType::kSin, 3), law, 3, kDt, kLimits);
  }
  void step(int k, bool within_limits = true) {
    ASSERT_EQ(tracker.update(k * kNsPerMs, q, v, y), Status::kOk);
    const ReferenceSample& r = tracker.reference();
    if (have_last)
      for (int i = 0; i < 3; ++i)
        worst_jump =
            std::max({worst_jump, std::abs(r.q[i] - last.q[i]) / (4.0 * kDt),
                      std::abs(r.v[i] - last.v[i]) / (kLimits.acceleration[i] * kDt * 1.001),
                      std::abs(r.a[i] - last.a[i]) / (kLimits.jerk[i] * kDt * 1.001)});
    if (within_limits)
      for (int i = 0; i < 3; ++i)
        worst_excess = std::max({worst_excess, std::abs(r.v[i]) / kLimits.velocity[i] - 1.0,
                                 std::abs(r.a[i]) / kLimits.acceleration[i] - 1.0,
                                 std::abs(r.j[i]) / kLimits.jerk[i] - 1.0});
    last = r;
    have_last = true;
    q = r.q;
    v = r.v;
  }
};

TEST(FollowPath, FromTheSinusoidThroughEveryWaypointAtItsTimeToRest) {
  Follower f;
  for (int k = 0; k < 600; ++k) f.step(k, false);  // the scenario's sinusoid
  const TimeNs start = 600 * kNsPerMs;
  const std::vector<std::pair<double, Vec3>> pts = {{1.0, Vec3(0.2, -0.3, 0.4)},
                                                    {2.0, Vec3(0.5, 0.1, 0.0)},
                                                    {2.8, Vec3(0.6, 0.4, -0.5)},
                                                    {4.0, Vec3(0.1, 0.2, 0.1)}};
  const motion::TimedPath path = path_of(pts);
  ASSERT_EQ(motion::check_path(path, kLimits, kLower, kUpper), "");
  ASSERT_EQ(f.tracker.follow(start, path, start, kLower, kUpper), Tracker::PathResult::kFollowed);
  EXPECT_TRUE(f.tracker.on_path());
  EXPECT_NEAR(f.tracker.goal_remaining(start), 4.0, 1e-9);
  std::size_t next = 0;
  for (int k = 600; k < 600 + 4500; ++k) {
    f.step(k);
    const double since = (k - 600) * kDt;
    if (next < pts.size() && std::abs(since - pts[next].first) < 1e-9) {
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(f.last.q[i], pts[next].second[i], 1e-9) << "point " << next + 1;
      ++next;
    }
  }
  EXPECT_EQ(next, pts.size());
  EXPECT_FALSE(f.tracker.on_path());
  EXPECT_LT(f.worst_jump, 1.0);
  EXPECT_LT(f.worst_excess, 1e-9);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(f.last.q[i], pts.back().second[i], 1e-12);
    EXPECT_EQ(f.last.v[i], 0.0);
  }
}

TEST(FollowPath, ANewPathReplacesTheOneFollowedAndDuePointsAreSkipped) {
  Follower f;
  const motion::TimedPath first =
      path_of({{1.0, Vec3(0.5, 0.5, 0.5)}, {3.0, Vec3(-0.5, -0.5, -0.5)}});
  ASSERT_EQ(f.tracker.follow(0, first, 0, kLower, kUpper), Tracker::PathResult::kFollowed);
  for (int k = 0; k < 1500; ++k) f.step(k);
  // a path that started 1 s ago: its first point is due, the second is 0.5 s away
  const motion::TimedPath second =
      path_of({{0.5, Vec3(0.1, 0.1, 0.1)}, {2.0, Vec3(0.3, -0.2, 0.0)}, {3.0, Vec3(0, 0, 0)}});
  const TimeNs now = 1500 * kNsPerMs, start = now - kNsPerS;
  ASSERT_EQ(f.tracker.follow(now, second, start, kLower, kUpper), Tracker::PathResult::kFollowed);
  for (int k = 1500; k < 4000; ++k) {
    f.step(k);
    if (k == 2500) {  // start + 2 s: the second point, on time
      EXPECT_NEAR(f.last.q[0], 0.3, 1e-9);
      EXPECT_NEAR(f.last.q[1], -0.2, 1e-9);
    }
  }
  EXPECT_LT(f.worst_jump, 1.0);
  EXPECT_LT(f.worst_excess, 1e-9);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f.last.q[i], 0.0, 1e-12);
  // every point due: straight to the last
  const TimeNs late = 4000 * kNsPerMs;
  ASSERT_EQ(f.tracker.follow(late, first, 0, kLower, kUpper), Tracker::PathResult::kFollowed);
  for (int k = 4000; k < 8000; ++k) f.step(k);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f.last.q[i], -0.5, 1e-12);
}

TEST(FollowPath, AGoalEndsAPathAndARefusedPathChangesNothing) {
  Follower f;
  const motion::TimedPath path = path_of({{1.0, Vec3(0.5, 0.5, 0.5)}, {3.0, Vec3(0, 0, 0)}});
  ASSERT_EQ(f.tracker.follow(0, path, 0, kLower, kUpper), Tracker::PathResult::kFollowed);
  for (int k = 0; k < 500; ++k) f.step(k);
  ASSERT_EQ(f.tracker.move_to(500 * kNsPerMs, Vec3(-0.2, 0.1, 0.3), 0.0), motion::Status::kOk);
  EXPECT_FALSE(f.tracker.on_path());
  for (int k = 500; k < 4000; ++k) f.step(k);
  EXPECT_NEAR(f.last.q[0], -0.2, 1e-12);
  // its first point out of reach of the range on its way: refused, the arm rests
  motion::TimedPath wrong = path;
  wrong.reset(2);
  EXPECT_EQ(f.tracker.follow(4000 * kNsPerMs, wrong, 0, kLower, kUpper),
            Tracker::PathResult::kRefused);
  const Vec narrow_upper = Vec3(0.4, 2, 2);
  EXPECT_EQ(f.tracker.follow(4000 * kNsPerMs, path, 4000 * kNsPerMs, kLower, narrow_upper),
            Tracker::PathResult::kPassesLimits);
  EXPECT_FALSE(f.tracker.on_path());
  for (int k = 4000; k < 4500; ++k) f.step(k);
  EXPECT_NEAR(f.last.q[0], -0.2, 1e-12);
}

}  // namespace
}  // namespace splitloop::control
