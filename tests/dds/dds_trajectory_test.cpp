// JointTrajectory into the loop the way a ROS 2 planner sends it: a
// publisher of the test's own in the bridge's domain writes
// trajectory_msgs/JointTrajectory on /<ns>/robot_<id>/joint_trajectory; the
// bridge matches the joints by name, takes time_from_start, checks the path
// and posts it to the robot's inbox, where the loop takes the newest. The
// bytes are checked both ways against XCDR1 written here from the CDR rules:
// the generated type encodes as ROS 2 does, and bytes made here (not by
// Cyclone DDS) decode into the path they describe. Every refusal names what
// is wrong, is counted, and posts nothing.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "splitloop/dds/bridge.hpp"
#include "splitloop/runtime/path_inbox.hpp"
#include "support/dds_subscriber.hpp"
#include "support/ros2_cdr.hpp"

namespace splitloop {
namespace {

using ::testing::HasSubstr;

using test::trajectory_point;
using test::xcdr1;

dds::RobotJoints robot(runtime::PathInbox* inbox) {
  dds::RobotJoints j;
  j.robot_id = 2;
  j.names = {"a", "bc", "def"};
  j.paths = inbox;
  j.lower = Vec3(-2, -2, -2);
  j.upper = Vec3(2, 2, 2);
  j.limits = {Vec3(1, 1, 1), Vec3(4, 4, 4), Vec3(40, 40, 40)};
  return j;
}

class DdsTrajectory : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { test::keep_dds_on_loopback(); }
  DdsTrajectory() : sub(domain) {
    rc.robots[0].robot_id = 2;
    config.domain = domain;
    config.ns = ns;
  }
  /// The newest path the loop would take within `seconds` (nullptr: none).
  const motion::TimedPath* newest(double seconds, TimeNs& start) {
    const motion::TimedPath* got = nullptr;
    (void)test::eventually(seconds, [&] {
      if (const motion::TimedPath* p = inbox.take(start)) got = p;
      return got != nullptr;
    });
    return got;
  }
  const int domain = test::own_dds_domain();
  const std::string ns = "t" + std::to_string(getpid()) + "/cell";
  const std::string topic = "rt/" + ns + "/robot_2/joint_trajectory";
  test::DdsSubscriber sub;
  runtime::RcLive rc{1};
  runtime::PathInbox inbox;
  dds::BridgeConfig config;
};

TEST_F(DdsTrajectory, Ros2BytesBothWaysJointsByNameTimesFromStart) {
  EXPECT_EQ(dds::joint_trajectory_topic(ns, 2), "/" + ns + "/robot_2/joint_trajectory");
  dds::Bridge bridge(rc, {robot(&inbox)}, "host rc", config);
  const dds_entity_t w = sub.trajectory_writer(topic), r = sub.joint_trajectories(topic);
  ASSERT_TRUE(test::eventually(10, [&] { return test::DdsSubscriber::matched(w, 2); }))
      << "the bridge's reader and the test's were not both found";

  // the generated type, written as a planner writes it: the bytes ROS 2 writes
  dds::TrajectoryMessage first;
  first.joint_names = {"def", "a", "bc"};  // not the robot's order
  first.points = {trajectory_point({0.3, 0.1, 0.2}, 1.0), trajectory_point({0.5, 0.4, -0.1}, 2.5)};
  test::JointTrajectoryC c(first);
  ASSERT_EQ(dds_write(w, &c.msg), DDS_RETCODE_OK);
  std::vector<std::vector<std::uint8_t>> seen;
  ASSERT_TRUE(test::eventually(10, [&] {
    seen = sub.take_serialized(r);
    return !seen.empty();
  }));
  EXPECT_EQ(seen.front(), xcdr1(first));
  TimeNs start = -1;
  const motion::TimedPath* p = newest(10, start);
  ASSERT_TRUE(p);
  EXPECT_EQ(start, 0);  // header.stamp zero: from when the loop takes it
  ASSERT_EQ(p->size(), 2);
  EXPECT_EQ(p->point(0).t, 1.0);
  EXPECT_EQ(p->point(1).t, 2.5);
  const std::array<double, 3> q0 = {0.1, 0.2, 0.3}, q1 = {0.4, -0.1, 0.5};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(p->point(0).q[i], q0[i]) << "joint " << i + 1;
    EXPECT_EQ(p->point(1).q[i], q1[i]) << "joint " << i + 1;
    EXPECT_EQ(p->point(1).v[i], 0.0);  // at rest at the last
  }

  // bytes made here, not by Cyclone DDS, with velocities and a stamp
  ASSERT_EQ(dds_write(w, &c.msg), DDS_RETCODE_OK);  // (its sample gives the type)
  ASSERT_TRUE(test::eventually(10, [&] { return newest(0, start) != nullptr; }));
  dds::TrajectoryMessage second;
  second.stamp_sec = 1'900'000'000;
  second.stamp_nanosec = 250'000'000;
  second.joint_names = {"bc", "def", "a"};
  second.points = {trajectory_point({0.0, 0.0, 0.0}, 0.5, {0.1, 0.0, -0.2}),
                   trajectory_point({0.2, 0.3, -0.3}, 1.75, {0.3, 0.2, 0.1}),
                   trajectory_point({0.4, 0.5, -0.4}, 3.0, {0.0, 0.0, 0.0})};
  ASSERT_TRUE(test::eventually(
      10, [&] { return test::DdsSubscriber::write_serialized(w, r, xcdr1(second)); }));
  p = newest(10, start);
  ASSERT_TRUE(p);
  EXPECT_EQ(start, 1'900'000'000LL * kNsPerS + 250'000'000);
  ASSERT_EQ(p->size(), 3);
  EXPECT_EQ(p->point(1).t, 1.75);
  EXPECT_EQ(p->point(0).v[0], -0.2);  // a
  EXPECT_EQ(p->point(0).v[1], 0.1);   // bc
  EXPECT_EQ(p->point(1).q[2], 0.3);   // def
  EXPECT_EQ(p->point(1).v[0], 0.1);
  EXPECT_EQ(bridge.trajectories_received(), 3u);
  EXPECT_EQ(bridge.trajectories_refused(), 0u);
  EXPECT_EQ(inbox.counters().received, 3u);
}

TEST_F(DdsTrajectory, ARefusedMessageIsCountedAndPostsNothing) {
  dds::Bridge bridge(rc, {robot(&inbox)}, "host rc", config);
  const dds_entity_t w = sub.trajectory_writer(topic);
  ASSERT_TRUE(test::eventually(10, [&] { return test::DdsSubscriber::matched(w, 1); }));
  dds::TrajectoryMessage m;
  m.joint_names = {"a", "bc", "elbow"};
  m.points = {trajectory_point({0.1, 0.2, 0.3}, 1.0)};
  test::JointTrajectoryC c(m);
  ASSERT_EQ(dds_write(w, &c.msg), DDS_RETCODE_OK);
  ASSERT_TRUE(test::eventually(10, [&] { return bridge.trajectories_refused() == 1; }));
  // more points than a path holds: refused before the bridge copies them
  dds::TrajectoryMessage many;
  many.joint_names = {"a", "bc", "def"};
  for (int k = 0; k < 300; ++k) many.points.push_back(trajectory_point({0.0, 0.0, 0.0}, 1.0 + k));
  test::JointTrajectoryC big(many);
  ASSERT_EQ(dds_write(w, &big.msg), DDS_RETCODE_OK);
  ASSERT_TRUE(test::eventually(10, [&] { return bridge.trajectories_refused() == 2; }));
  TimeNs start = 0;
  EXPECT_EQ(inbox.take(start), nullptr);
  EXPECT_EQ(inbox.counters().invalid, 2u);
  EXPECT_EQ(inbox.counters().received, 2u);
}

TEST(TrajectoryMessage, EveryRefusalNamesWhatIsWrong) {
  const dds::RobotJoints j = robot(nullptr);
  const auto says = [&](dds::TrajectoryMessage m) {
    motion::TimedPath p;
    TimeNs start = 0;
    return dds::to_path(m, j, p, start);
  };
  dds::TrajectoryMessage ok;
  ok.joint_names = {"a", "bc", "def"};
  ok.points = {trajectory_point({0.1, 0.2, 0.3}, 1.0), trajectory_point({0.2, 0.2, 0.3}, 2.0)};
  EXPECT_EQ(says(ok), "");
  const auto edited = [&](auto edit) {
    dds::TrajectoryMessage m = ok;
    edit(m);
    return says(m);
  };
  using M = dds::TrajectoryMessage;
  EXPECT_THAT(edited([](M& m) { m.joint_names[2] = "elbow"; }),
              HasSubstr("'elbow' is not a joint of robot 2 (a, bc, def)"));
  EXPECT_THAT(edited([](M& m) { m.joint_names[2] = "a"; }), HasSubstr("'a' given twice"));
  EXPECT_THAT(edited([](M& m) { m.joint_names.pop_back(); }), HasSubstr("found no 'def'"));
  EXPECT_THAT(edited([](M& m) { m.points.clear(); }), HasSubstr("expected 1 to 256, found 0"));
  EXPECT_THAT(edited([](M& m) { m.points.assign(257, m.points[0]); }), HasSubstr("found 257"));
  EXPECT_THAT(edited([](M& m) { m.points[1].positions.pop_back(); }),
              HasSubstr("point 2: expected 3 positions, found 2"));
  EXPECT_THAT(edited([](M& m) {
                m.points[0].velocities = {0, 0, 0};
              }),
              HasSubstr("given on 1 of 2 points"));
  EXPECT_THAT(edited([](M& m) { m.points[1].nanosec = 1'000'000'000u; }),
              HasSubstr("nanosec < 10^9"));
  EXPECT_THAT(edited([](M& m) { m.points[1].sec = -3; }), HasSubstr("sec >= 0"));
  EXPECT_THAT(edited([](M& m) {
                m.points[1] = trajectory_point({0.2, 0.2, 0.3}, 1.0);
              }),
              HasSubstr("each later than the one before"));
  EXPECT_THAT(edited([](M& m) { m.points[1].positions[1] = 2.5; }),
              HasSubstr("joint 2: position 2.5 outside the joint's limits"));
  EXPECT_THAT(edited([](M& m) { m.points[1].positions[0] = std::nan(""); }),
              HasSubstr("not a finite number"));
  EXPECT_THAT(edited([](M& m) {
                m.points[1] = trajectory_point({1.9, 0.2, 0.3}, 1.5);
              }),
              HasSubstr("points 1 to 2: 0.5 s apart, but the limits need"));
  EXPECT_THAT(edited([](M& m) {
                for (auto& p : m.points) p.velocities = {0, 0, 0};
                m.points[0].velocities[2] = 1.5;
              }),
              HasSubstr("point 1, joint 3: velocity 1.5 beyond the limit 1"));
}

}  // namespace
}  // namespace splitloop
