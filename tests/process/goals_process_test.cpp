// Goals at run time between real processes (docs/motion.md): `splitloop mc`
// and `splitloop rc` over UDP, goals sent to the command port of the node
// that generates the reference (the RC for split, the MC for central) by
// `splitloop move` and by link::Commander, and raw datagrams for what no
// honest commander sends: a replay, a forgery, a stale goal, a NaN.

#include <cmath>
#include <thread>

#include "process/fault_support.hpp"
#include "process/peer.hpp"
#include "splitloop/link/commander.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/rt/periodic.hpp"
#include "splitloop/scenario/scenario.hpp"

namespace splitloop {
namespace {

constexpr const char* kSplit = "split_sin_30ms.yaml";
constexpr const char* kCentral = "central_step_12ms.yaml";

std::string command_block(const test::Scratch& s, int port) {
  return "command:\n  listen: 127.0.0.1:" + std::to_string(port) + "\n  key: " + s.path("cmd.key") +
         "\n";
}

link::Commander commander(const test::Scratch& s, int port, std::uint32_t robot = 1) {
  link::CommanderConfig c;
  c.node = net::resolve("127.0.0.1:" + std::to_string(port));
  c.key = net::load_key_file(s.path("cmd.key"));
  c.robot_id = robot;
  return link::Commander(c);
}

/// Queries until the robot runs (its session began); false after 8 s.
bool wait_running(link::Commander& c) {
  for (int i = 0; i < 80; ++i) {
    try {
      if (c.query().verdict == net::GoalVerdict::kAccepted) return true;
    } catch (const Error&) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

/// Queries until no goal's motion runs and the arm is within `tol` of `goal`.
net::GoalStatus wait_there(link::Commander& c, const Vec& goal, double tol, double seconds) {
  net::GoalStatus st;
  for (int i = 0; i < seconds * 20; ++i) {
    st = c.query();
    if (!(st.state & net::kGoalStateMoving) && (st.q - goal).cwiseAbs().maxCoeff() <= tol) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return st;
}

/// A GOAL for robot 1 under the goal key of `key`, as bytes.
std::vector<std::uint8_t> raw_goal(const net::MacKey& key, std::uint64_t commander_id,
                                   std::uint64_t seq, TimeNs sent, const Vec& q) {
  net::Header h;
  h.type = net::MsgType::kGoal;
  h.joints = static_cast<std::uint8_t>(q.size());
  h.robot_id = 1;
  h.session = commander_id;
  h.seq = seq;
  h.send_time = sent;
  std::array<std::uint8_t, net::kMaxDatagram> buf{};
  const std::size_t n =
      net::encode_goal(h, {net::GoalKind::kMove, 0.0, q}, net::goal_key(key, 1), buf);
  return {buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n)};
}

std::uint64_t refused(const nlohmann::json& commands, const char* reason) {
  return commands["received"]["refused"][reason].get<std::uint64_t>();
}

/// An MC and a split RC with a command port, running `seconds`; the
/// commander's key in the scratch folder.
struct SplitRobot {
  test::Scratch s;
  int port = test::free_port(), cmd = test::free_port();
  std::string overrides;
  std::unique_ptr<test::Child> mc, rc;
  SplitRobot(const std::string& name, int seconds)
      : s(name),
        overrides("duration_s=" + std::to_string(seconds) + ";settling_s=1;network.t_max_ms=0;" +
                  test::kWideWatchdog) {
    net::write_key_file(s.path("cmd.key"));
    s.write("mc.yaml", test::mc_yaml(s, port, test::scenario_file(kSplit), overrides));
    s.write("rc.yaml", test::rc_yaml(s, port, 0, test::scenario_file(kSplit), overrides, 1,
                                     command_block(s, cmd)));
    mc = test::start_mc(s, "mc.yaml", "mc.log");
    rc = test::start_rc(s, "rc.log");
  }
  /// Waits for the RC's run to end, stops the MC; the RC's exit code.
  int finish() {
    const int code = rc->wait();
    mc->signal(SIGTERM);
    mc->wait();
    return code;
  }
};

TEST(GoalsProcess, TheSplitRcTakesGoalsPreemptsStopsAndRefusesWhatItMust) {
  SplitRobot robot("goals_split", 10);
  const test::Scratch& s = robot.s;
  const int cmd = robot.cmd;
  link::Commander c = commander(s, cmd);
  ASSERT_TRUE(wait_running(c)) << test::read_text(s.path("rc.log"));
  EXPECT_EQ(c.joints(), 3);

  // 1. `splitloop move`, waiting until the arm is there
  const Vec g1 = Vec3(0.3, -0.4, 0.5);
  const test::ProcessResult moved =
      test::run(test::kBin + " move --at 127.0.0.1:" + std::to_string(cmd) + " --key " +
                s.path("cmd.key") + " --to 0.3,-0.4,0.5 --timeout 10");
  EXPECT_EQ(moved.exit_code, 0) << moved.out;
  EXPECT_NE(moved.out.find("there after"), std::string::npos) << moved.out;

  // 2. a new goal preempts the one under way
  net::GoalStatus st = c.move(Vec3(-0.5, 0.6, -0.6));
  ASSERT_EQ(st.verdict, net::GoalVerdict::kAccepted) << c.explain(st);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  ASSERT_TRUE(c.query().state & net::kGoalStateMoving);
  const Vec g3 = Vec3(0.1, 0.2, -0.1);
  st = c.move(g3);
  ASSERT_EQ(st.verdict, net::GoalVerdict::kAccepted) << c.explain(st);
  st = wait_there(c, g3, 0.01, 5);
  EXPECT_LE((st.q - g3).cwiseAbs().maxCoeff(), 0.01);

  // 3. outside the URDF's limits: refused, naming the joint; nothing moves
  st = c.move(Vec3(0.1, 50.0, -0.1));
  EXPECT_EQ(st.verdict, net::GoalVerdict::kOutsideLimits);
  EXPECT_EQ(st.detail, 2u);
  EXPECT_FALSE(st.state & net::kGoalStateMoving);
  EXPECT_NE(c.explain(st).find("joint 2"), std::string::npos);

  // 4. a stop mid-motion: the arm comes to rest short of the goal
  ASSERT_EQ(c.move(Vec3(0.9, -0.9, 0.9)).verdict, net::GoalVerdict::kAccepted);
  std::this_thread::sleep_for(std::chrono::milliseconds(120));
  st = c.stop();
  ASSERT_EQ(st.verdict, net::GoalVerdict::kAccepted) << c.explain(st);
  EXPECT_GT(st.duration_s, 0.0);
  std::this_thread::sleep_for(
      std::chrono::milliseconds(static_cast<int>(st.duration_s * 1000) + 300));
  const net::GoalStatus a = c.query();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const net::GoalStatus b = c.query();
  EXPECT_FALSE(b.state & net::kGoalStateMoving);
  EXPECT_LT((a.q_ref - b.q_ref).cwiseAbs().maxCoeff(), 1e-12);              // the reference at rest
  EXPECT_GT((b.q_ref - Vec3(0.9, -0.9, 0.9)).cwiseAbs().maxCoeff(), 0.05);  // short of the goal

  // 5. raw datagrams: a replay, a forgery, a stale goal, a NaN
  const net::MacKey key = net::load_key_file(s.path("cmd.key"));
  test::Peer peer(net::resolve("127.0.0.1:" + std::to_string(cmd)));
  const std::vector<std::uint8_t> once = raw_goal(key, 777, 1, rt::realtime_now(), b.q_ref);
  peer.send(once);
  auto answer = peer.receive(net::MsgType::kGoalStatus, 1000);
  ASSERT_TRUE(answer.has_value());
  peer.send(once);  // the same bytes again: refused silently
  EXPECT_FALSE(peer.receive(net::MsgType::kGoalStatus, 300).has_value());
  net::MacKey other;
  other.bytes.fill(0x5A);
  other.present = true;
  peer.send(raw_goal(other, 778, 1, rt::realtime_now(), Vec3(0.2, 0.2, 0.2)));
  EXPECT_FALSE(peer.receive(net::MsgType::kGoalStatus, 300).has_value());
  Vec nan = b.q_ref;
  nan[0] = std::nan("");
  peer.send(raw_goal(key, 779, 1, rt::realtime_now(), nan));
  EXPECT_FALSE(peer.receive(net::MsgType::kGoalStatus, 300).has_value());
  peer.send(raw_goal(key, 780, 1, rt::realtime_now() - 10 * kNsPerS, Vec3(0.2, 0.2, 0.2)));
  answer = peer.receive(net::MsgType::kGoalStatus, 1000);
  ASSERT_TRUE(answer.has_value());
  net::GoalStatus stale;
  ASSERT_EQ(net::verify(answer->span(), answer->header, net::goal_key(key, 1)),
            net::WireError::kNone);
  ASSERT_EQ(net::decode_goal_status(answer->span(), answer->header, stale), net::WireError::kNone);
  EXPECT_EQ(stale.verdict, net::GoalVerdict::kStale);
  EXPECT_GE(stale.detail, 9000u);
  // none of them moved the arm
  EXPECT_LT((c.query().q_ref - b.q_ref).cwiseAbs().maxCoeff(), 1e-12);

  // 6. a robot this RC does not drive
  link::Commander seven = commander(s, cmd, 7);
  EXPECT_EQ(seven.request(net::GoalKind::kMove, g3, 0.0).verdict, net::GoalVerdict::kUnknownRobot);

  ASSERT_EQ(robot.finish(), 0) << test::read_text(s.path("rc.log"));
  const nlohmann::json j = test::read_json(s.path("rc/summary.json"));
  ASSERT_TRUE(j.contains("commands")) << j.dump(2);
  const nlohmann::json& k = j["commands"];
  EXPECT_EQ(k["received"]["replayed"].get<int>(), 1) << k.dump(2);
  EXPECT_EQ(refused(k, "unauthenticated"), 1u) << k.dump(2);
  EXPECT_EQ(refused(k, "not-finite"), 1u) << k.dump(2);
  EXPECT_EQ(k["stale"].get<int>(), 1) << k.dump(2);
  const nlohmann::json mc_run = test::read_json(s.path("mc/mc.json"));
  test::machine_trips(j, results::read_csv(s.path("rc/log.csv")), &mc_run, test::kWideStaleMs);

  // the logged reference: through g1 and g3 (held there), never a jump in
  // position, velocity or acceleration beyond what the limits allow in 1 ms
  std::vector<scenario::Override> overrides;
  for (const char* kv : {"duration_s=10", "network.t_max_ms=0"})
    overrides.push_back(scenario::parse_override(kv));
  const scenario::Scenario sc = scenario::load_scenario(test::scenario_file(kSplit), overrides);
  const node::RunLog log = results::read_csv(s.path("rc/log.csv"));
  ASSERT_GT(log.rows(), 9000u);
  bool at_g1 = false, at_g3 = false;
  double worst_v = 0, worst_a = 0;
  for (std::size_t r = 2; r < log.rows(); ++r) {
    Vec q0(3), q1(3), q2(3);
    for (int i = 0; i < 3; ++i) {
      q0[i] = log.qd[(r - 2) * 3 + static_cast<std::size_t>(i)];
      q1[i] = log.qd[(r - 1) * 3 + static_cast<std::size_t>(i)];
      q2[i] = log.qd[r * 3 + static_cast<std::size_t>(i)];
    }
    at_g1 |= (q2 - g1).cwiseAbs().maxCoeff() < 1e-6;
    at_g3 |= (q2 - g3).cwiseAbs().maxCoeff() < 1e-6;
    // by the rows' own times (a scheduling stall may skip a period)
    const double dt1 = log.t[r - 1] - log.t[r - 2], dt2 = log.t[r] - log.t[r - 1];
    for (int i = 0; i < 3; ++i) {
      // the sinusoid before the first goal moves faster than the goals' limits
      const double V = std::max(sc.goal_limits.velocity[i], sc.model->joint(i).limits.velocity);
      const double A = std::max(sc.goal_limits.acceleration[i], 50.0);
      const double va = (q1[i] - q0[i]) / dt1, vb = (q2[i] - q1[i]) / dt2;
      worst_v = std::max(worst_v, std::abs(vb) / V);
      // (plus the change a jerk-limited acceleration may make within two rows)
      worst_a = std::max(worst_a, std::abs(vb - va) / (0.5 * (dt1 + dt2)) / (A * 1.05));
    }
  }
  EXPECT_TRUE(at_g1);
  EXPECT_TRUE(at_g3);
  EXPECT_LE(worst_v, 1.01);
  EXPECT_LE(worst_a, 1.01);
}

TEST(GoalsProcess, TheCentralMcTakesGoalsForItsRobots) {
  test::Scratch s("goals_central");
  net::write_key_file(s.path("cmd.key"));
  const int port = test::free_port(), cmd = test::free_port();
  const std::string o = "duration_s=6;settling_s=1;" + test::kWideWatchdog;
  s.write("mc.yaml",
          test::mc_yaml(s, port, test::scenario_file(kCentral), o, 1, command_block(s, cmd)));
  s.write("rc.yaml", test::rc_yaml(s, port, 0, test::scenario_file(kCentral), o));
  auto mc = test::start_mc(s, "mc.yaml", "mc.log");
  auto rc = test::start_rc(s, "rc.log");
  link::Commander c = commander(s, cmd);
  ASSERT_TRUE(wait_running(c)) << test::read_text(s.path("mc.log"));
  const Vec goal = Vec3(0.2, 0.3, -0.3);
  net::GoalStatus st = c.move(goal, 1.0);
  ASSERT_EQ(st.verdict, net::GoalVerdict::kAccepted) << c.explain(st);
  EXPECT_NEAR(st.duration_s, 1.0, 1e-9);
  st = wait_there(c, goal, 0.01, 5);
  EXPECT_LE((st.q - goal).cwiseAbs().maxCoeff(), 0.01);
  EXPECT_TRUE(st.state & net::kGoalStateCommanded);
  EXPECT_EQ(commander(s, cmd, 2).request(net::GoalKind::kQuery, goal, 0.0).verdict,
            net::GoalVerdict::kUnknownRobot);
  ASSERT_EQ(rc->wait(), 0) << test::read_text(s.path("rc.log"));
  mc->signal(SIGTERM);
  mc->wait();
  const nlohmann::json j = test::read_json(s.path("mc/mc.json"));
  ASSERT_TRUE(j.contains("commands")) << j.dump(2);
  EXPECT_GE(j["commands"]["goals"].get<int>(), 3);
  EXPECT_EQ(j["commands"]["received"]["refused_total"].get<int>(), 0);
}

// A stream for real: `splitloop stream` sends a sinusoid at 1 kHz through
// its own impairment (0-30 ms of delay, 10 % loss) to the split RC's port.
TEST(GoalsProcess, AStreamThroughJitterAndLossIsFollowedWithinTheLimitsAndThenRests) {
  SplitRobot robot("goals_stream", 7);
  const test::Scratch& s = robot.s;
  const int cmd = robot.cmd;
  link::Commander c = commander(s, cmd);
  ASSERT_TRUE(wait_running(c)) << test::read_text(s.path("rc.log"));
  const test::ProcessResult streamed =
      test::run(test::kBin + " stream --at 127.0.0.1:" + std::to_string(cmd) + " --key " +
                s.path("cmd.key") + " --sin 0.1 --hz 0.5 --seconds 3 --jitter-ms 30 --loss 0.1");
  EXPECT_EQ(streamed.exit_code, 0) << streamed.out;
  EXPECT_NE(streamed.out.find("3000 setpoints"), std::string::npos) << streamed.out;
  ASSERT_EQ(robot.finish(), 0) << test::read_text(s.path("rc.log"));
  const nlohmann::json j = test::read_json(s.path("rc/summary.json"));
  const nlohmann::json& k = j["commands"];
  std::cout << "[ measured ] streamed " << k["streamed"] << ", dropped " << k["stream_dropped"]
            << "; RMS after settling [deg] " << j["metrics"]["rms_settled_deg"] << "\n";
  EXPECT_GT(k["streamed"].get<int>(), 300) << k.dump(2);
  const nlohmann::json mc_run = test::read_json(s.path("mc/mc.json"));
  test::machine_trips(j, results::read_csv(s.path("rc/log.csv")), &mc_run, test::kWideStaleMs);
  // the logged reference: a 0.2 rad swing on every joint while streamed,
  // within the goal limits' velocity, and at rest once the stream ended
  std::vector<scenario::Override> overrides = {scenario::parse_override("network.t_max_ms=0")};
  const scenario::Scenario sc = scenario::load_scenario(test::scenario_file(kSplit), overrides);
  const node::RunLog log = results::read_csv(s.path("rc/log.csv"));
  ASSERT_GT(log.rows(), 6000u);
  // the stream began where the logged reference leaves the scenario's own
  const control::Reference builtin(sc.reference);
  control::ReferenceSample ref;
  double t_stream = -1.0;
  for (std::size_t r = 0; r < log.rows() && t_stream < 0; ++r) {
    builtin.sample(from_seconds(log.t[r]), ref);
    for (int i = 0; i < 3; ++i)
      if (std::abs(ref.q[i] - log.qd[r * 3 + static_cast<std::size_t>(i)]) > 1e-9)
        t_stream = log.t[r];
  }
  ASSERT_GT(t_stream, 0.0);
  ASSERT_LT(t_stream, 3.0);
  for (int i = 0; i < 3; ++i) {
    double lo = HUGE_VAL, hi = -HUGE_VAL, worst_v = 0.0;
    for (std::size_t r = 1; r < log.rows(); ++r) {
      const double q = log.qd[r * 3 + static_cast<std::size_t>(i)];
      const double dq = q - log.qd[(r - 1) * 3 + static_cast<std::size_t>(i)];
      if (log.t[r] > t_stream + 0.3 && log.t[r] < t_stream + 2.6) {  // inside it, a period
        lo = std::min(lo, q);
        hi = std::max(hi, q);
      }
      if (log.t[r] > t_stream)
        worst_v = std::max(worst_v, std::abs(dq) / (log.t[r] - log.t[r - 1]));
    }
    EXPECT_NEAR(hi - lo, 0.2, 0.03) << "joint " << i + 1;
    EXPECT_LE(worst_v, sc.goal_limits.velocity[i] * 1.001) << "joint " << i + 1;
    const std::size_t last = log.rows() - 1;
    EXPECT_DOUBLE_EQ(log.qd[last * 3 + static_cast<std::size_t>(i)],
                     log.qd[(last - 500) * 3 + static_cast<std::size_t>(i)])
        << "joint " << i + 1 << ": not at rest after the stream";
  }
}

TEST(GoalsProcess, ACommandPortWithoutAKeyOrWithShardsIsRefusedAtStart) {
  test::Scratch s("goals_config");
  const int port = test::free_port();
  s.write("mc.yaml", test::mc_yaml(s, port, test::scenario_file(kCentral), "", 1,
                                   "command: {listen: 127.0.0.1:0, key: none}\n"));
  test::ProcessResult r = test::run(test::kBin + " mc --config " + s.path("mc.yaml"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("command.key: expected a commander key file"), std::string::npos) << r.out;
  net::write_key_file(s.path("cmd.key"));
  s.write("mc.yaml", test::mc_yaml(s, port, test::scenario_file(kCentral), "", 2,
                                   "shards: 2\ncommand: {listen: 127.0.0.1:0, key: cmd.key}\n"));
  r = test::run(test::kBin + " mc --config " + s.path("mc.yaml"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("shards: expected 1 with a command port"), std::string::npos) << r.out;
  const test::ProcessResult m = test::run(test::kBin + " move --at 127.0.0.1:1 --key " +
                                          s.path("cmd.key") + " --to 0,0,0 --stop");
  EXPECT_EQ(m.exit_code, 2) << m.out;
  EXPECT_NE(m.out.find("either --to q_1 .. q_n or --stop"), std::string::npos) << m.out;
}

}  // namespace
}  // namespace splitloop
