// A fleet on DDS the way a ROS 2 machine would see it: `splitloop mc --dds`
// and `splitloop rc --dds` as real processes serving two robots, read by a
// subscriber of the test's own in their domain: each robot's joint state as
// the RC applies it and as the MC sees it, and both sides' health on
// /diagnostics, while the control loop runs on its own UDP link; and a
// JointTrajectory published as a ROS 2 planner publishes it, followed by a
// real split RC: through every waypoint at its time, a newer message
// replacing the one before, an invalid one refused and said.

#include <cmath>

#include "process/fault_support.hpp"
#include "splitloop/dds/bridge.hpp"
#include "splitloop/results/outputs.hpp"
#include "support/dds_subscriber.hpp"
#include "support/ros2_cdr.hpp"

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
    // at most 100 a second for ~3 s of the run (the bridge starts before the
    // session; how many arrive is the machine's speed)
    EXPECT_GT(got.size(), 0u) << topic;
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
  // (but for what a stall of the machine did)
  const nlohmann::json mc_run = test::read_json(s.path("mc/mc.json"));
  const std::vector<test::Trip> stalls =
      test::machine_trips(test::read_json(s.path("rc/robot_1/summary.json")),
                          test::log_of(s.path("rc/robot_1/log.csv")), &mc_run, test::kWideStaleMs);
  EXPECT_LE(std::stoul(rc1->values.at("safety_trips")), stalls.size());
  test::expect_sessions(nlohmann::json(std::stoul(rc1->values.at("sessions"))), 1, stalls,
                        "robot 1's health");
  EXPECT_THAT(find(*rc_report, ns + "/rc")->hardware_id, ::testing::HasSubstr("rc pid"));
  EXPECT_THAT(find(*mc_report, ns + "/mc")->hardware_id,
              ::testing::HasSubstr(cat("127.0.0.1:", port)));
}

/// A JointTrajectory message, as a ROS 2 node writes it.
test::JointTrajectoryC trajectory(const std::vector<std::string>& names,
                                  const std::vector<std::pair<double, Vec3>>& points) {
  dds::TrajectoryMessage m;
  m.joint_names = names;
  for (const auto& [t, q] : points)
    m.points.push_back(test::trajectory_point({q[0], q[1], q[2]}, t));
  return test::JointTrajectoryC(std::move(m));
}

/// What a run that was sent JointTrajectory messages left.
struct TrajectoryRun {
  std::string node_log;    // the output of the node that generates the reference
  nlohmann::json counts;   // its `trajectories` record
  nlohmann::json summary;  // the RC's summary.json
  nlohmann::json mc_run;   // the MC's mc.json
  node::RunLog log;        // the RC's log.csv
};

/// A split RC (or, `central`, an MC) that generates the reference, with DDS
/// on, sent three messages 1.5 s into its run: an invalid one, a trajectory
/// through (a, b), and 0.4 s later one through (c at 1.2 s, d at 2.0 s).
TrajectoryRun run_with_trajectories(bool central, const Vec3& a, const Vec3& b, const Vec3& c,
                                    const Vec3& d) {
  test::keep_dds_on_loopback();
  test::Scratch s(central ? "dds_trajectory_central" : "dds_trajectory_split");
  const int domain = test::own_dds_domain(), port = test::free_port();
  const std::string ns = "traj" + std::to_string(getpid());
  const std::string o = "duration_s=8;settling_s=1;network.t_max_ms=0;" + test::kWideWatchdog +
                        (central ? ";placement=central" : "");
  const std::string scenario = test::scenario_file("split_sin_30ms.yaml");
  s.write("mc.yaml", test::mc_yaml(s, port, scenario, o));
  s.write("rc.yaml", test::rc_yaml(s, port, 0, scenario, o));
  test::DdsSubscriber sub(domain);
  const dds_entity_t states = sub.joint_states("rt/" + ns + "/robot_1/joint_states");
  const dds_entity_t w = sub.trajectory_writer("rt/" + ns + "/robot_1/joint_trajectory");
  const std::vector<std::string> dds = {"--dds", std::to_string(domain), "--dds-namespace", ns};
  std::vector<std::string> mc_args = {test::kBin, "mc", "--config", s.path("mc.yaml")};
  std::vector<std::string> rc_args = {test::kBin, "rc", "--config", s.path("rc.yaml")};
  // both publish joint states; the node that generates the reference takes trajectories
  mc_args.insert(mc_args.end(), dds.begin(), dds.end());
  rc_args.insert(rc_args.end(), dds.begin(), dds.end());
  TrajectoryRun out;
  auto mc = std::make_unique<test::Child>(mc_args, s.path("mc.log"));
  EXPECT_TRUE(test::wait_for_file(s.path("mc.address"), 10)) << test::read_text(s.path("mc.log"));
  auto rc = std::make_unique<test::Child>(rc_args, s.path("rc.log"));
  EXPECT_TRUE(test::eventually(10, [&] { return test::DdsSubscriber::matched(w, 1); }));
  // the run under way (its joint states flowing), 1.5 s into it
  std::vector<test::JointStateMsg> seen;
  EXPECT_TRUE(test::eventually(10, [&] {
    for (auto& m : sub.take_joint_states(states)) seen.push_back(std::move(m));
    return !seen.empty();
  }));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  // an invalid one (a joint the arm lacks): refused, said, nothing changes
  const auto bad = trajectory({"joint1", "joint2", "elbow"}, {{1.0, Vec3(0, 0, 0)}});
  EXPECT_EQ(dds_write(w, &bad.msg), DDS_RETCODE_OK);
  // the first, in another joint order, then after 0.4 s a second replacing it
  const auto first = trajectory({"joint3", "joint1", "joint2"},
                                {{1.0, Vec3(a[2], a[0], a[1])}, {2.0, Vec3(b[2], b[0], b[1])}});
  EXPECT_EQ(dds_write(w, &first.msg), DDS_RETCODE_OK);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  const auto second = trajectory({"joint1", "joint2", "joint3"}, {{1.2, c}, {2.0, d}});
  EXPECT_EQ(dds_write(w, &second.msg), DDS_RETCODE_OK);
  EXPECT_EQ(rc->wait(), 0) << test::read_text(s.path("rc.log"));
  mc->signal(SIGTERM);
  EXPECT_EQ(mc->wait(), 0) << test::read_text(s.path("mc.log"));
  out.node_log = test::read_text(s.path(central ? "mc.log" : "rc.log"));
  EXPECT_THAT(out.node_log,
              ::testing::HasSubstr("taking trajectories on /" + ns + "/robot_1/joint_trajectory"));
  EXPECT_THAT(test::read_text(s.path(central ? "rc.log" : "mc.log")),
              ::testing::Not(::testing::HasSubstr("taking trajectories")));
  out.summary = test::read_json(s.path("rc/summary.json"));
  out.counts = central ? test::read_json(s.path("mc/mc.json"))["robots"][0]["trajectories"]
                       : out.summary["trajectories"];
  out.log = results::read_csv(s.path("rc/log.csv"));
  out.mc_run = test::read_json(s.path("mc/mc.json"));
  return out;
}

/// Whether a trip a stall of the machine made falls where the test judges
/// the trajectory (after 1.5 s): its claims about when the arm passed each
/// point cannot be judged then.
bool spoiled(const std::vector<test::Trip>& stalls) {
  for (const test::Trip& t : stalls)
    if (t.resumed + 1.2 > 1.5) return true;
  return false;
}

std::vector<test::Trip> expect_counted(const TrajectoryRun& r) {
  EXPECT_THAT(r.node_log, ::testing::HasSubstr(
                              "joint_trajectory for robot 1 refused: joint_names: 'elbow' is not a "
                              "joint of robot 1 (joint1, joint2, joint3)"));
  EXPECT_THAT(r.node_log,
              ::testing::HasSubstr("joint trajectories: received 3, followed 2, invalid 1"));
  EXPECT_EQ(r.counts["received"].get<int>(), 3) << r.counts.dump(2);
  EXPECT_EQ(r.counts["invalid"].get<int>(), 1) << r.counts.dump(2);
  EXPECT_EQ(r.counts["followed"].get<int>(), 2) << r.counts.dump(2);
  return test::machine_trips(r.summary, r.log, &r.mc_run, test::kWideStaleMs);
}

/// Where the log's positions (`qd` or `q`, 3 per row) first come within
/// `tol` of `target`: its time (-1: never).
double first_time_at(const node::RunLog& log, const std::vector<double>& cols, const Vec3& target,
                     double tol) {
  for (std::size_t r = 0; r < log.rows(); ++r) {
    double worst = 0;
    for (std::size_t i = 0; i < 3; ++i)
      worst = std::max(worst, std::abs(cols[r * 3 + i] - target[static_cast<int>(i)]));
    if (worst < tol) return log.t[r];
  }
  return -1;
}

const Vec3 kA(0.10, -0.20, 0.15), kB(0.25, -0.05, 0.0), kC(-0.05, 0.10, 0.20), kD(0.05, 0.20, 0.05);

TEST(DdsTrajectoryProcess, ASplitRcFollowsJointTrajectoriesThroughEveryWaypointOnTime) {
  const TrajectoryRun r = run_with_trajectories(false, kA, kB, kC, kD);
  if (spoiled(expect_counted(r)))
    GTEST_SKIP() << "a stall of the machine tripped the watchdog while the trajectory ran";
  // the logged reference: c at some row, d exactly 0.8 s later, held there;
  // the replaced message's last point never reached
  const node::RunLog& log = r.log;
  ASSERT_GT(log.rows(), 7000u);
  const double t_c = first_time_at(log, log.qd, kC, 1e-9),
               t_d = first_time_at(log, log.qd, kD, 1e-9);
  std::cout << "[ measured ] reference at c at t = " << t_c << " s, at d at t = " << t_d << " s\n";
  ASSERT_GT(t_c, 1.5);
  ASSERT_GT(t_d, t_c);
  EXPECT_NEAR(t_d - t_c, 0.8, 1.5e-3);  // on time, to a period
  EXPECT_LT(first_time_at(log, log.qd, kB, 1e-6), 0);
  double held = 0;
  for (std::size_t i = 0; i < 3; ++i)
    held = std::max(held, std::abs(log.qd[(log.rows() - 1) * 3 + i] - kD[static_cast<int>(i)]));
  EXPECT_LT(held, 1e-12);
  // the arm followed it: within a degree of the reference after the first second
  double worst = 0;
  for (std::size_t k = 0; k < log.rows() * 3; ++k)
    if (log.t[k / 3] > 1.0) worst = std::max(worst, std::abs(log.qd[k] - log.q[k]));
  std::cout << "[ measured ] largest tracking error after 1 s: " << worst * 180 / M_PI << " deg\n";
  EXPECT_LT(worst * 180 / M_PI, 1.0);
}

TEST(DdsTrajectoryProcess, ACentralMcFollowsThemForItsRobot) {
  const TrajectoryRun r = run_with_trajectories(true, kA, kB, kC, kD);
  if (spoiled(expect_counted(r)))
    GTEST_SKIP() << "a stall of the machine tripped the watchdog while the trajectory ran";
  // the RC's log keeps the scenario's reference (the MC's is the law's): the
  // arm itself passes c and then d, 0.8 s apart to its tracking lag
  const node::RunLog& log = r.log;
  ASSERT_GT(log.rows(), 7000u);
  const double tol = 0.5 * M_PI / 180;
  const double t_c = first_time_at(log, log.q, kC, tol), t_d = first_time_at(log, log.q, kD, tol);
  std::cout << "[ measured ] the arm within 0.5 deg of c at t = " << t_c
            << " s, of d at t = " << t_d << " s\n";
  ASSERT_GT(t_c, 1.5);
  ASSERT_GT(t_d, t_c);
  EXPECT_NEAR(t_d - t_c, 0.8, 0.1);
  EXPECT_LT(first_time_at(log, log.q, kB, tol), 0);
  double last = 0;
  for (std::size_t i = 0; i < 3; ++i)
    last = std::max(last, std::abs(log.q[(log.rows() - 1) * 3 + i] - kD[static_cast<int>(i)]));
  EXPECT_LT(last, tol);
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
