// The DDS bridge read the way a ROS 2 tool reads it: a subscriber of its own
// (support/dds_subscriber.hpp) in the bridge's domain sees each robot's
// joint state and the health, under ROS 2's topic and type names, with
// ROS 2's QoS, and in the bytes a ROS 2 node decodes (checked against an
// XCDR1 encoding written here from the CDR rules, not by Cyclone DDS).

#include <gtest/gtest.h>

#include <cmath>
#include <ctime>

#include "splitloop/dds/bridge.hpp"
#include "support/dds_subscriber.hpp"
#include "support/ros2_cdr.hpp"

namespace splitloop {
namespace {

class DdsBridge : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { test::keep_dds_on_loopback(); }
  DdsBridge() : sub(domain) {}
  dds::BridgeConfig config() const {
    dds::BridgeConfig c;
    c.domain = domain;
    c.ns = ns;
    c.state_hz = 200;
    c.health_hz = 20;
    return c;
  }
  const int domain = test::own_dds_domain();
  const std::string ns = "t" + std::to_string(getpid()) + "/fleet";
  test::DdsSubscriber sub;
};

double wall_now() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9;
}

runtime::StateSnapshot state(double t, int n, double base, bool has_u) {
  runtime::StateSnapshot s;
  s.t = t;
  s.n = n;
  for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k) {
    s.q[k] = base + 0.1 * static_cast<double>(k);
    s.v[k] = -base - static_cast<double>(k);
    s.u[k] = 10 * base + static_cast<double>(k);
  }
  s.has_u = has_u;
  return s;
}

TEST_F(DdsBridge, McJointStatesOnRos2TopicsWithTheModelsJointNames) {
  runtime::McLive mc(2);
  mc.robots[0].robot_id = 3;
  mc.robots[1].robot_id = 9;
  mc.robots[0].state.publish(state(1.0, 3, 0.5, false));  // split: the MC knows no torque
  mc.robots[1].state.publish(state(2.0, 2, -1.5, true));  // central: it does
  const auto r3 = sub.joint_states("rt/" + ns + "/mc/robot_3/joint_states");
  const auto r9 = sub.joint_states("rt/" + ns + "/mc/robot_9/joint_states");
  dds::Bridge bridge({&mc}, {{3, {"shoulder", "elbow", "wrist"}}}, "host 127.0.0.1:1", config());

  std::vector<test::JointStateMsg> got3, got9;
  ASSERT_TRUE(test::eventually(10, [&] {
    for (auto& m : sub.take_joint_states(r3)) got3.push_back(m);
    for (auto& m : sub.take_joint_states(r9)) got9.push_back(m);
    return !got3.empty() && !got9.empty();
  })) << "nothing arrived";
  const test::JointStateMsg& a = got3.front();
  EXPECT_EQ(a.name, (std::vector<std::string>{"shoulder", "elbow", "wrist"}));
  EXPECT_EQ(a.position, (std::vector<double>{0.5, 0.6, 0.7}));
  EXPECT_EQ(a.velocity, (std::vector<double>{-0.5, -1.5, -2.5}));
  EXPECT_TRUE(a.effort.empty());  // ROS: empty when unknown
  EXPECT_EQ(a.frame_id, "");
  EXPECT_NEAR(a.stamp, wall_now(), 10.0);
  const test::JointStateMsg& b = got9.front();
  EXPECT_EQ(b.name, (std::vector<std::string>{"joint_1", "joint_2"}));  // no names given
  EXPECT_EQ(b.position, (std::vector<double>{-1.5, -1.4}));
  EXPECT_EQ(b.effort, (std::vector<double>{-15.0, -14.0}));

  // only new states are published: the same state is not sent again...
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  for (auto& m : sub.take_joint_states(r3)) got3.push_back(m);
  EXPECT_EQ(got3.size(), 1u);
  // ...and a new one is, once
  mc.robots[0].state.publish(state(1.001, 3, 0.25, false));
  ASSERT_TRUE(test::eventually(10, [&] {
    for (auto& m : sub.take_joint_states(r3)) got3.push_back(m);
    return got3.size() >= 2;
  }));
  EXPECT_EQ(got3[1].position, (std::vector<double>{0.25, 0.35, 0.45}));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  for (auto& m : sub.take_joint_states(r3)) got3.push_back(m);
  EXPECT_EQ(got3.size(), 2u);
  EXPECT_GE(bridge.states_published(), 3u);
}

TEST_F(DdsBridge, DiscoveryAnnouncesRos2NamesTypesAndReliableQos) {
  runtime::RcLive rc(1);
  rc.robots[0].robot_id = 4;
  dds::Bridge bridge(rc, {}, "host rc", config());
  const std::string joint = "rt/" + ns + "/robot_4/joint_states";
  bool seen_joint = false, seen_diag = false;
  ASSERT_TRUE(test::eventually(10,
                               [&] {
                                 for (const test::Publication& p : sub.publications()) {
                                   if (p.topic == joint) {
                                     EXPECT_EQ(p.type, dds::kJointStateType);
                                     EXPECT_TRUE(p.reliable);
                                     seen_joint = true;
                                   }
                                   if (p.topic == "rt/diagnostics" &&
                                       p.type == dds::kDiagnosticArrayType)
                                     seen_diag = true;
                                 }
                                 return seen_joint && seen_diag;
                               }))
      << "joint state publication seen: " << seen_joint << ", diagnostics: " << seen_diag;
  EXPECT_EQ(dds::joint_state_topic(ns, false, 4), "/" + ns + "/robot_4/joint_states");
  EXPECT_EQ(dds::dds_topic_name("/" + ns + "/robot_4/joint_states"), joint);
}

using test::Xcdr1;

TEST_F(DdsBridge, JointStateBytesAreTheXcdr1ThatRos2Decodes) {
  runtime::RcLive rc(1);
  rc.robots[0].robot_id = 2;
  rc.robots[0].state.publish(state(0.5, 3, 0.75, true));
  const auto r = sub.joint_states("rt/" + ns + "/robot_2/joint_states");
  dds::Bridge bridge(rc, {{2, {"a", "bc", "def"}}}, "host rc", config());
  std::vector<std::vector<std::uint8_t>> got;
  ASSERT_TRUE(test::eventually(10, [&] {
    got = sub.take_serialized(r);
    return !got.empty();
  }));
  const std::vector<std::uint8_t>& b = got.front();
  ASSERT_GE(b.size(), 12u);
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  std::memcpy(&sec, &b[4], 4);  // the stamp is the bridge's clock: read it back
  std::memcpy(&nanosec, &b[8], 4);
  Xcdr1 want;
  want.i32(sec);  // header.stamp
  want.u32(nanosec);
  want.str("");  // header.frame_id
  want.u32(3);   // name
  for (const char* n : {"a", "bc", "def"}) want.str(n);
  want.f64s({0.75, 0.85, 0.95});     // position
  want.f64s({-0.75, -1.75, -2.75});  // velocity
  want.f64s({7.5, 8.5, 9.5});        // effort
  EXPECT_EQ(b, want.bytes);
  EXPECT_LT(nanosec, 1'000'000'000u);
  EXPECT_NEAR(sec, wall_now(), 10);
}

const test::StatusMsg* find(const std::vector<test::StatusMsg>& a, const std::string& name) {
  for (const test::StatusMsg& s : a)
    if (s.name == name) return &s;
  return nullptr;
}

TEST_F(DdsBridge, DiagnosticsCarryEveryShardAndRobotWithItsLevel) {
  runtime::McLive s0(1), s1(1);
  s0.robots[0].robot_id = 2;
  s1.robots[0].robot_id = 5;
  runtime::McRobotCounters counters;  // the runtime publishes whole structs
  counters.session_active = 1;
  s0.robots[0].robot.publish(counters);
  const auto r = sub.diagnostics();
  dds::Bridge bridge({&s0, &s1}, {}, "host 127.0.0.1:9", config());
  std::vector<std::vector<test::StatusMsg>> arrays;
  const auto take_one = [&] {
    return test::eventually(10, [&] {
      for (auto& a : sub.take_diagnostics(r))
        if (find(a, ns + "/mc/shard_0")) arrays.push_back(a);
      return !arrays.empty();
    });
  };
  // samples flowing on robot 2 (in session), none on robot 5 (no session)
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t k = 1; !done.load(); ++k) {
      counters.samples = k;
      s0.robots[0].robot.publish(counters);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  arrays.clear();
  (void)sub.take_diagnostics(r);
  ASSERT_TRUE(take_one());
  done.store(true);
  writer.join();
  const std::vector<test::StatusMsg>& a = arrays.back();
  ASSERT_EQ(a.size(), 4u);  // two shards, two robots
  const test::StatusMsg* shard0 = find(a, ns + "/mc/shard_0");
  const test::StatusMsg* robot2 = find(a, ns + "/mc/robot_2");
  const test::StatusMsg* robot5 = find(a, ns + "/mc/robot_5");
  ASSERT_TRUE(shard0 && robot2 && robot5 && find(a, ns + "/mc/shard_1"));
  EXPECT_EQ(shard0->level, 0);
  EXPECT_EQ(shard0->hardware_id, "host 127.0.0.1:9");
  EXPECT_EQ(shard0->values.at("robots_in_session"), "1");
  EXPECT_EQ(robot2->level, 0) << robot2->message;
  EXPECT_GT(std::stoull(robot2->values.at("samples")), 0u);
  EXPECT_EQ(robot5->level, 3) << robot5->message;  // STALE: no session
  EXPECT_EQ(robot5->message, "no session");
  EXPECT_GE(bridge.health_published(), 1u);

  // the samples stopped: robot 2 in session but quiet warns
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  arrays.clear();
  (void)sub.take_diagnostics(r);
  ASSERT_TRUE(take_one());
  EXPECT_EQ(find(arrays.back(), ns + "/mc/robot_2")->level, 1);
}

TEST(DdsBridgeConfig, RefusesWhatRosOrDdsWouldNotTake) {
  const auto refused = [](auto edit, const std::string& says) {
    dds::BridgeConfig c;
    edit(c);
    try {
      dds::validate(c);
      ADD_FAILURE() << "accepted; expected an error saying " << says;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  for (int d : {-1, 233, 100000}) refused([d](dds::BridgeConfig& c) { c.domain = d; }, "0 to 232");
  for (const char* ns : {"", "/splitloop", "splitloop/", "a//b", "1robot", "a-b", "a b", "é"})
    refused([ns](dds::BridgeConfig& c) { c.ns = ns; }, "ROS name tokens");
  for (double hz : {0.0, -1.0, 1e4, std::nan("")})
    refused([hz](dds::BridgeConfig& c) { c.state_hz = hz; }, "joint-state rate");
  refused([](dds::BridgeConfig& c) { c.health_hz = 0; }, "health rate");
  dds::BridgeConfig ok;
  ok.ns = "plant_2/cell_B";
  ok.domain = 232;
  EXPECT_NO_THROW(dds::validate(ok));
}

}  // namespace
}  // namespace splitloop
