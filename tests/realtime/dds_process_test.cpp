// A fleet on DDS the way a ROS 2 machine would see it: `splitloop mc --dds`
// and `splitloop rc --dds` as real processes serving two robots, read by a
// subscriber of the test's own in their domain: each robot's joint state as
// the RC applies it and as the MC sees it, and both sides' health on
// /diagnostics, while the control loop runs on its own UDP link.

#include <cmath>

#include "realtime/fault_support.hpp"
#include "splitloop/dds/bridge.hpp"
#include "support/dds_subscriber.hpp"

namespace splitloop {
namespace {

const test::StatusMsg* find(const std::vector<test::StatusMsg>& a, const std::string& name) {
  for (const test::StatusMsg& s : a)
    if (s.name == name) return &s;
  return nullptr;
}

TEST(DdsFleet, JointStatesAndHealthOfBothSidesWhileTheyRun) {
  test::keep_dds_on_loopback();  // the children inherit it
  test::Scratch s("dds_fleet");
  const int domain = test::own_dds_domain(), port = test::free_port();
  const std::string ns = "fleet" + std::to_string(getpid());
  const std::string o = "duration_s=3;settling_s=1;network.t_max_ms=0;" + test::kWideWatchdog;
  const std::string scenario = test::scenario_file("split_sin_30ms.yaml");
  s.write("mc.yaml", test::mc_yaml(s, port, scenario, o, 2));
  s.write("rc.yaml", test::rc_yaml(s, port, 0, scenario, o, 2));
  test::DdsSubscriber sub(domain);
  std::map<std::string, dds_entity_t> readers;
  for (const char* side : {"/mc", ""})
    for (int id : {1, 2}) {
      const std::string topic = cat("rt/", ns, side, "/robot_", id, "/joint_states");
      readers[topic] = sub.joint_states(topic);
    }
  const dds_entity_t diagnostics = sub.diagnostics();
  const std::vector<std::string> dds = {
      "--dds", std::to_string(domain), "--dds-namespace", ns, "--dds-hz", "100"};
  std::vector<std::string> mc_args = {test::kBin, "mc", "--config", s.path("mc.yaml")};
  mc_args.insert(mc_args.end(), dds.begin(), dds.end());
  auto mc = std::make_unique<test::Child>(mc_args, s.path("mc.log"));
  ASSERT_TRUE(test::wait_for_file(s.path("mc.address"), 10)) << test::read_text(s.path("mc.log"));
  std::vector<std::string> rc_args = {test::kBin, "rc", "--config", s.path("rc.yaml")};
  rc_args.insert(rc_args.end(), dds.begin(), dds.end());
  auto rc = std::make_unique<test::Child>(rc_args, s.path("rc.log"));

  std::map<std::string, std::vector<test::JointStateMsg>> states;
  std::vector<std::vector<test::StatusMsg>> health;
  const auto take = [&] {
    for (auto& [topic, r] : readers)
      for (auto& m : sub.take_joint_states(r)) states[topic].push_back(std::move(m));
    for (auto& a : sub.take_diagnostics(diagnostics)) health.push_back(std::move(a));
  };
  // the middle of the run: both sides in session and tracking
  std::vector<std::vector<test::StatusMsg>> mid;
  for (auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(2500);
       std::chrono::steady_clock::now() < until;) {
    take();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  mid = health;
  ASSERT_EQ(rc->wait(), 0) << test::read_text(s.path("rc.log"));
  take();
  mc->signal(SIGTERM);
  EXPECT_EQ(mc->wait(), 0) << test::read_text(s.path("mc.log"));
  EXPECT_THAT(test::read_text(s.path("mc.log")),
              ::testing::HasSubstr(cat("publishing on DDS domain ", domain)));

  const std::vector<std::string> names = {"joint1", "joint2", "joint3"};
  for (auto& [topic, got] : states) {
    const bool at_mc = topic.find("/mc/") != std::string::npos;
    std::cout << "[ measured ] " << topic << ": " << got.size() << " joint states\n";
    // ~100 a second for ~2.5 s of the run (the bridge starts before the session)
    EXPECT_GT(got.size(), 100u) << topic;
    EXPECT_LT(got.size(), 400u) << topic;
    double lo = 1e9, hi = -1e9, last_stamp = 0;
    for (const test::JointStateMsg& m : got) {
      ASSERT_EQ(m.name, names) << topic;
      ASSERT_EQ(m.position.size(), 3u);
      ASSERT_EQ(m.velocity.size(), 3u);
      // the MC computes no torque in split: effort stays empty there
      ASSERT_EQ(m.effort.size(), at_mc ? 0u : 3u) << topic;
      for (double x : m.position) ASSERT_TRUE(std::isfinite(x));
      for (double x : m.effort) ASSERT_TRUE(std::isfinite(x));
      EXPECT_GE(m.stamp, last_stamp);
      last_stamp = m.stamp;
      lo = std::min(lo, m.position[0]);
      hi = std::max(hi, m.position[0]);
    }
    EXPECT_GT(hi - lo, 0.01) << topic << ": the arm moves";  // the sinusoid, in rad
  }
  ASSERT_EQ(states.size(), 4u);

  // each side's health, from a report of the middle of the run
  const std::vector<test::StatusMsg>* mc_report = nullptr;
  const std::vector<test::StatusMsg>* rc_report = nullptr;
  for (const auto& a : mid) {
    const test::StatusMsg* m = find(a, ns + "/mc");
    if (m && m->values.at("robots_in_session") == "2") mc_report = &a;
    const test::StatusMsg* r = find(a, ns + "/rc/robot_2");
    if (r && r->level == 0) rc_report = &a;
  }
  ASSERT_TRUE(mc_report) << "no MC report with both robots in session among " << mid.size();
  ASSERT_TRUE(rc_report) << "no RC report with robot 2 tracking among " << mid.size();
  for (int id : {1, 2}) {
    const test::StatusMsg* m = find(*mc_report, cat(ns, "/mc/robot_", id));
    ASSERT_TRUE(m);
    EXPECT_EQ(m->level, 0) << m->message;
    EXPECT_GT(std::stoull(m->values.at("samples")), 0u);
    EXPECT_EQ(m->values.at("datagrams_refused"), "0");
  }
  const test::StatusMsg* rc1 = find(*rc_report, ns + "/rc/robot_1");
  ASSERT_TRUE(rc1);
  EXPECT_EQ(rc1->values.at("safe_state_entries"), "0");
  EXPECT_EQ(rc1->values.at("sessions"), "1");
  EXPECT_THAT(find(*rc_report, ns + "/rc")->hardware_id, ::testing::HasSubstr("rc pid"));
  EXPECT_THAT(find(*mc_report, ns + "/mc")->hardware_id,
              ::testing::HasSubstr(cat("127.0.0.1:", port)));
}

TEST(DdsFleet, BadDdsFlagsAreRefusedBeforeAnythingRuns) {
  test::Scratch s("dds_flags");
  const int port = test::free_port();
  s.write("mc.yaml", test::mc_yaml(s, port, test::scenario_file("split_sin_30ms.yaml"), ""));
  const auto run = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {test::kBin, "mc", "--config", s.path("mc.yaml")};
    args.insert(args.end(), extra.begin(), extra.end());
    test::Child c(args, s.path("mc.log"));
    const int code = c.wait();
    return std::pair{code, test::read_text(s.path("mc.log"))};
  };
  for (const auto& [flags, says] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--dds", "233"}, "--dds"},
           {{"--dds", "one"}, "--dds"},
           {{"--dds", "0", "--dds-namespace", "fleet/"}, "ROS name tokens"},
           {{"--dds", "0", "--dds-namespace", "9lives"}, "ROS name tokens"},
           {{"--dds", "0", "--dds-hz", "0"}, "--dds-hz"}}) {
    const auto [code, log] = run(flags);
    EXPECT_NE(code, 0) << flags.back();
    EXPECT_THAT(log, ::testing::HasSubstr(says)) << flags.back();
    EXPECT_THAT(log, ::testing::Not(::testing::HasSubstr("MC listening"))) << flags.back();
  }
}

}  // namespace
}  // namespace splitloop
