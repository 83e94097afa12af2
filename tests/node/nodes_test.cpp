// RcNode and McNode driven directly, without YAML or a co-simulation: the
// step functions' contracts (sequence numbers per session, newest-wins, the
// placement's own command kind, what each counts), the watchdog's trip and
// resume, and the MC's refusal of a command that would not be finite.

#include "splitloop/node/nodes.hpp"

#include <limits>

#include "splitloop/control/reference.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "support/test_support.hpp"

namespace splitloop::node {
namespace {

class Nodes : public ::testing::Test {
 protected:
  dynamics::Model model = dynamics::load_urdf(test::robot_path("smart3s2_planar.urdf"));
  control::ControllerConfig control() const {
    control::ControllerConfig c;
    c.identified = &model;
    c.reference.type = control::ReferenceType::kSin;
    c.reference.base = Vec::Zero(3);
    c.reference.amplitude = Vec3(0.1, 0.1, 0.1);
    c.law.sosm.w_max = Vec3(230, 1330, 10220);
    return c;
  }
  RcNodeConfig rc(Placement p) const { return {p, control(), {}, {}}; }
  static robot::JointMeasurement at(TimeNs t) { return {t, Vec3(0.01, 0.02, 0.03)}; }
  using CommandKind = net::CommandKind;
  static net::Command command(CommandKind kind, std::uint64_t seq, TimeNs t_sample) {
    return {kind, seq, seq, t_sample, Vec3(1, 2, 3)};
  }
};

TEST_F(Nodes, SamplesAreNumberedFromOneInEachSession) {
  RcNode node(rc(Placement::kSplit));
  RcTick out;
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(node.tick(at(k * kNsPerMs), out), Status::kNoData);  // no n^ yet: its own g^
    EXPECT_TRUE(out.send);
    EXPECT_EQ(out.sample.seq, static_cast<std::uint64_t>(k + 1));
    EXPECT_EQ(out.sample.t_sample, k * kNsPerMs);
  }
  node.begin_session();
  (void)node.tick(at(3 * kNsPerMs), out);
  EXPECT_EQ(out.sample.seq, 1u);
  EXPECT_EQ(node.counters().ticks, 4u);
  EXPECT_EQ(node.counters().without_command, 4u);
}

TEST_F(Nodes, ARcTakesOnlyItsPlacementsCommandNewestFirst) {
  RcNode split(rc(Placement::kSplit));
  EXPECT_FALSE(split.receive(command(CommandKind::kTorque, 1, 0)));  // central's message
  EXPECT_TRUE(split.receive(command(CommandKind::kModelTerm, 5, 0)));
  EXPECT_FALSE(split.receive(command(CommandKind::kModelTerm, 4, 0)));  // older: stale
  EXPECT_EQ(split.inbox().get().seq, 5u);
  RcNode central(rc(Placement::kCentral));
  EXPECT_FALSE(central.receive(command(CommandKind::kModelTerm, 1, 0)));
  EXPECT_TRUE(central.receive(command(CommandKind::kTorque, 1, 0)));
  RcTick out;
  EXPECT_EQ(central.tick(at(kNsPerMs), out), Status::kOk);
  EXPECT_EQ(out.u, Vec(Vec3(1, 2, 3)));  // central forwards u as it came
  EXPECT_EQ(out.command_age, kNsPerMs);
  RcNode local(rc(Placement::kLocal));
  EXPECT_FALSE(local.receive(command(CommandKind::kTorque, 1, 0)));
  EXPECT_EQ(local.tick(at(0), out), Status::kOk);
  EXPECT_FALSE(out.send);  // nothing to talk about
}

TEST_F(Nodes, TheWatchdogTripsOnAStaleCommandAndResumesOnAFreshStream) {
  RcNode node(rc(Placement::kCentral));
  RcTick out;
  TimeNs t = 0;
  for (std::uint64_t seq = 1; seq <= 20; ++seq, t += kNsPerMs) {
    ASSERT_TRUE(node.receive(command(CommandKind::kTorque, seq, t)));
    ASSERT_EQ(node.tick(at(t), out), Status::kOk);
  }
  // the MC goes quiet: safe once the newest command is older than 50 ms
  for (; t <= 19 * kNsPerMs + 50 * kNsPerMs; t += kNsPerMs)
    ASSERT_FALSE(node.tick(at(t), out) == Status::kStale) << t;
  EXPECT_EQ(node.tick(at(t), out), Status::kStale);
  EXPECT_TRUE(out.safe);
  EXPECT_EQ(out.reason, SafeReason::kStale);
  t += kNsPerMs;
  // fresh again: ten fresh, newer commands in a row end the trip
  std::uint64_t seq = 100;
  for (int k = 0; k < 9; ++k, t += kNsPerMs) {
    ASSERT_TRUE(node.receive(command(CommandKind::kTorque, ++seq, t)));
    EXPECT_EQ(node.tick(at(t), out), Status::kStale);
  }
  ASSERT_TRUE(node.receive(command(CommandKind::kTorque, ++seq, t)));
  EXPECT_EQ(node.tick(at(t), out), Status::kOk);
  EXPECT_EQ(node.safety().trips, 1u);
  EXPECT_EQ(node.safety().resumes, 1u);
}

// The guard's latched trips, each by its own reason, counted, never resumed
// from however fresh the commands that follow.
TEST_F(Nodes, APositionBeyondItsLimitAndTheMarginTripsAndLatches) {
  SafetyConfig safety;
  safety.velocity_limit = Vec3(1e6, 1e6, 1e6);  // the position alone: its jump is fast
  RcNode node({Placement::kCentral, control(), {}, safety});
  const double upper = model.joint(0).limits.upper;
  RcTick out;
  std::uint64_t seq = 0;
  const auto period = [&](TimeNs t, double q0) {
    EXPECT_TRUE(node.receive(command(CommandKind::kTorque, ++seq, t)));
    return node.tick({t, Vec3(q0, 0.02, 0.03)}, out);
  };
  TimeNs t = 0;
  for (; t < 5 * kNsPerMs; t += kNsPerMs) ASSERT_EQ(period(t, 0.01), Status::kOk);
  // beyond the limit, inside the margin (0.05 rad): neither counted nor tripped
  EXPECT_EQ(period(t, upper + 0.04), Status::kOk);
  EXPECT_EQ(node.safety().position_violations, 0u);
  t += kNsPerMs;
  EXPECT_EQ(period(t, upper + 0.06), Status::kStale);
  EXPECT_EQ(out.reason, SafeReason::kPosition);
  EXPECT_EQ(node.safety().position_violations, 1u);
  // back inside, fresh commands: latched all the same, holding where it tripped
  for (int k = 0; k < 50; ++k) {
    t += kNsPerMs;
    EXPECT_EQ(period(t, 0.01), Status::kStale);
    EXPECT_EQ(out.reason, SafeReason::kPosition);
  }
  EXPECT_EQ(node.safety().trips, 1u);
  EXPECT_EQ(node.safety().resumes, 0u);
  EXPECT_EQ(node.safety().position_violations, 1u);
}

TEST_F(Nodes, ANonFiniteTorqueNeverReachesTheRobotAndLatches) {
  RcNode node(rc(Placement::kCentral));
  RcTick out;
  ASSERT_TRUE(node.receive(command(CommandKind::kTorque, 1, 0)));
  ASSERT_EQ(node.tick(at(0), out), Status::kOk);
  net::Command bad = command(CommandKind::kTorque, 2, kNsPerMs);
  bad.values[1] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(node.receive(bad));
  EXPECT_EQ(node.tick(at(kNsPerMs), out), Status::kStale);
  EXPECT_EQ(out.reason, SafeReason::kNotFinite);
  EXPECT_TRUE(all_finite(out.u));
  EXPECT_EQ(node.safety().nonfinite, 1u);
  for (std::uint64_t seq = 3; seq < 30; ++seq) {
    ASSERT_TRUE(node.receive(command(CommandKind::kTorque, seq, seq * kNsPerMs)));
    EXPECT_EQ(node.tick(at(seq * kNsPerMs), out), Status::kStale);
    EXPECT_EQ(out.reason, SafeReason::kNotFinite);
  }
  EXPECT_EQ(node.safety().trips, 1u);
  EXPECT_EQ(node.safety().resumes, 0u);
}

TEST_F(Nodes, TheMcAnswersTheNewestSampleAndEchoesIt) {
  McNode mc({Placement::kSplit, control()});
  McTick out;
  EXPECT_EQ(mc.tick(0, out), Status::kNoData);
  EXPECT_FALSE(out.send);
  const net::Sample s{7, 3 * kNsPerMs, Vec3(0.1, 0.2, 0.3), Vec3(0.0, 0.1, 0.0), false};
  EXPECT_TRUE(mc.receive(s));
  EXPECT_FALSE(mc.receive({6, 2 * kNsPerMs, s.q, s.v, false}));  // older
  EXPECT_EQ(mc.tick(0, out), Status::kOk);
  ASSERT_TRUE(out.send);
  EXPECT_EQ(out.command.kind, net::CommandKind::kModelTerm);
  EXPECT_EQ(out.command.sample_seq, 7u);
  EXPECT_EQ(out.command.t_sample, 3 * kNsPerMs);
  EXPECT_TRUE(all_finite(out.command.values));
  EXPECT_EQ(out.command.seq, 1u);
  mc.begin_session();
  EXPECT_EQ(mc.tick(0, out), Status::kNoData);  // a new session forgets the old sample
}

TEST_F(Nodes, TheMcSendsNothingThatIsNotFiniteAndCountsIt) {
  McNode mc({Placement::kSplit, control()});
  McTick out;
  ASSERT_TRUE(mc.receive({1, 0, Vec3(0.1, 0.2, 0.3), Vec3(1e200, 0, 0), false}));
  EXPECT_NE(mc.tick(0, out), Status::kOk);
  EXPECT_FALSE(out.send);
  EXPECT_EQ(mc.counters().law_faults, 1u);
  EXPECT_EQ(mc.counters().ticks, 1u);
}

}  // namespace
}  // namespace splitloop::node
