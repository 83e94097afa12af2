// Goals at run time (docs/motion.md): the Tracker's reference becomes the
// time-optimal motion from its own state to the goal, within the motion
// limits. Checked at the controller's 1 kHz: no jump in q_d, q_d', q_d'' when
// a goal arrives (from the scenario's sinusoid, and preempting a goal
// mid-motion), every limit kept, the goal reached at the planned duration and
// held; a stop comes to rest; a refused goal changes nothing.

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "splitloop/control/controller.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/node/goals.hpp"
#include "splitloop/study/runner.hpp"
#include "support/test_support.hpp"

namespace splitloop::control {
namespace {

constexpr double kDt = 1e-3;

struct Fixture {
  Tracker tracker;
  motion::Limits limits{Vec3(1.0, 2.0, 3.0), Vec3(4.0, 6.0, 9.0), Vec3(40.0, 60.0, 90.0)};
  Vec q = Vec::Zero(3), v = Vec::Zero(3), y = Vec::Zero(3);
  ReferenceSample last;
  bool have_last = false;
  double worst_excess = 0.0;  // relative, over every limit
  double worst_jump = 0.0;    // largest step of q_d, q_d', q_d'' per period, over its bound

  Fixture() {
    LawSpec law;
    law.sosm.w_max = Vec3(230, 1330, 10220);
    tracker.configure(control::paper_reference(ReferenceType::kSin, 3), law, 3, kDt, limits);
  }
  /// One controller period at step k; the arm on the reference (the reference is under test).
  void step(int k, bool within_limits = true) {
    const TimeNs t = k * kNsPerMs;
    ASSERT_EQ(tracker.update(t, q, v, y), Status::kOk);
    const ReferenceSample& r = tracker.reference();
    if (have_last) {
      // one period moves q_d by at most V dt, q_d' by A dt, q_d'' by J dt (the
      // sinusoid's own derivatives are far inside these)
      for (int i = 0; i < 3; ++i) {
        const double dq = std::abs(r.q[i] - last.q[i]) / (4.0 * kDt);
        const double dv = std::abs(r.v[i] - last.v[i]) / (limits.acceleration[i] * kDt * 1.001);
        const double da = std::abs(r.a[i] - last.a[i]) / (limits.jerk[i] * kDt * 1.001);
        worst_jump = std::max({worst_jump, dq, dv, da});
      }
    }
    if (within_limits)
      for (int i = 0; i < 3; ++i)
        worst_excess = std::max({worst_excess, std::abs(r.v[i]) / limits.velocity[i] - 1.0,
                                 std::abs(r.a[i]) / limits.acceleration[i] - 1.0,
                                 std::abs(r.j[i]) / limits.jerk[i] - 1.0});
    last = r;
    have_last = true;
    q = r.q;  // an ideal arm
    v = r.v;
  }
};

TEST(Goals, AGoalTakesOverFromTheSinusoidWithoutAJumpAndIsHeld) {
  Fixture f;
  for (int k = 0; k < 700; ++k) f.step(k, false);  // the scenario's sinusoid
  EXPECT_FALSE(f.tracker.commanded());
  const Vec goal(Vec3(0.3, -0.4, 0.2));
  ASSERT_EQ(f.tracker.move_to(700 * kNsPerMs, goal, 0.0), motion::Status::kOk);
  EXPECT_TRUE(f.tracker.commanded());
  const double T = f.tracker.goal_duration();
  ASSERT_GT(T, 0.1);
  const int end = 700 + static_cast<int>(std::ceil(T / kDt));
  for (int k = 700; k < end + 500; ++k) f.step(k);
  EXPECT_LT(f.worst_jump, 1.0);
  EXPECT_LT(f.worst_excess, 1e-9);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(f.last.q[i], goal[i], 1e-9);
    EXPECT_NEAR(f.last.v[i], 0.0, 1e-12);
  }
  EXPECT_DOUBLE_EQ(f.tracker.goal_remaining(end * kNsPerMs), 0.0);
}

TEST(Goals, ANewGoalPreemptsMidMotionFromTheReferencesState) {
  Fixture f;
  for (int k = 0; k < 10; ++k) f.step(k, false);
  ASSERT_EQ(f.tracker.move_to(10 * kNsPerMs, Vec3(1.5, 1.5, 1.5), 0.0), motion::Status::kOk);
  for (int k = 10; k < 400; ++k) f.step(k);
  // mid-motion: moving and accelerating on every joint
  for (int i = 0; i < 3; ++i) ASSERT_GT(std::abs(f.last.v[i]), 0.1) << "joint " << i + 1;
  const Vec back(Vec3(-1.0, -1.0, -1.0));
  ASSERT_EQ(f.tracker.move_to(400 * kNsPerMs, back, 0.0), motion::Status::kOk);
  const double T = f.tracker.goal_duration();
  for (int k = 400; k < 400 + static_cast<int>(T / kDt) + 200; ++k) f.step(k);
  EXPECT_LT(f.worst_jump, 1.0);
  EXPECT_LT(f.worst_excess, 1e-9);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f.last.q[i], back[i], 1e-9);
}

TEST(Goals, AMinimumDurationStretchesTheMotion) {
  Fixture f;
  f.step(0, false);
  ASSERT_EQ(f.tracker.move_to(kNsPerMs, Vec3(0.1, 0.1, 0.1), 0.0), motion::Status::kOk);
  const double fastest = f.tracker.goal_duration();
  ASSERT_EQ(f.tracker.move_to(kNsPerMs, Vec3(0.1, 0.1, 0.1), 5.0), motion::Status::kOk);
  EXPECT_LT(fastest, 2.0);
  EXPECT_NEAR(f.tracker.goal_duration(), 5.0, 1e-9);
  EXPECT_NEAR(f.tracker.goal_remaining(kNsPerMs + 2 * kNsPerS), 3.0, 1e-9);
}

TEST(Goals, AStopComesToRestWithinTheLimits) {
  Fixture f;
  for (int k = 0; k < 5; ++k) f.step(k, false);
  ASSERT_EQ(f.tracker.move_to(5 * kNsPerMs, Vec3(2.0, -2.0, 2.0), 0.0), motion::Status::kOk);
  for (int k = 5; k < 600; ++k) f.step(k);
  ASSERT_EQ(f.tracker.stop(600 * kNsPerMs), motion::Status::kOk);
  const double T = f.tracker.goal_duration();
  EXPECT_GT(T, 0.0);
  EXPECT_LT(T, 1.0);  // at most V / A + A / J per joint here
  for (int k = 600; k < 600 + static_cast<int>(T / kDt) + 100; ++k) f.step(k);
  EXPECT_LT(f.worst_jump, 1.0);
  EXPECT_LT(f.worst_excess, 1e-9);
  const Vec rest = f.last.q;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(f.last.v[i], 0.0, 1e-12);
    EXPECT_NEAR(f.last.a[i], 0.0, 1e-12);
    EXPECT_LT(std::abs(rest[i]), 2.0);  // stopped short of the goal
  }
}

TEST(Goals, ARefusedGoalLeavesTheMotionAsItWas) {
  Fixture f;
  f.step(0, false);
  ASSERT_EQ(f.tracker.move_to(kNsPerMs, Vec3(0.5, 0.5, 0.5), 0.0), motion::Status::kOk);
  const double T = f.tracker.goal_duration();
  EXPECT_EQ(f.tracker.move_to(kNsPerMs, Vec::Zero(2), 0.0), motion::Status::kBadSize);
  Vec nan = Vec3(0.1, 0.1, 0.1);
  nan[1] = std::nan("");
  EXPECT_EQ(f.tracker.move_to(kNsPerMs, nan, 0.0), motion::Status::kNotFinite);
  EXPECT_EQ(f.tracker.move_to(kNsPerMs, Vec3(0.1, 0.1, 0.1), -1.0), motion::Status::kNotFinite);
  EXPECT_DOUBLE_EQ(f.tracker.goal_duration(), T);
  for (int k = 1; k < 1 + static_cast<int>(T / kDt) + 10; ++k) f.step(k);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f.last.q[i], 0.5, 1e-9);
}

TEST(Goals, AfterAResumeTheArmGoesToTheGoalFromWhereItIs) {
  Fixture f;
  f.step(0, false);
  ASSERT_EQ(f.tracker.move_to(kNsPerMs, Vec3(0.5, 0.5, 0.5), 0.0), motion::Status::kOk);
  for (int k = 1; k < 100; ++k) f.step(k);
  // the arm held elsewhere during a safe state, at rest
  f.q = Vec3(0.05, -0.1, 0.0);
  f.v.setZero();
  f.tracker.rejoin(100 * kNsPerMs, f.q, f.v);
  f.have_last = false;
  ASSERT_EQ(f.tracker.update(100 * kNsPerMs, f.q, f.v, f.y), Status::kOk);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f.tracker.reference().q[i], f.q[i], 1e-12);
  const double T = f.tracker.goal_duration();
  for (int k = 100; k < 100 + static_cast<int>(T / kDt) + 10; ++k) f.step(k);
  EXPECT_LT(f.worst_excess, 1e-9);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f.last.q[i], 0.5, 1e-9);
}

}  // namespace
}  // namespace splitloop::control

namespace splitloop::node {
namespace {

// node::apply_goal on a real model (the SMART3-S2): what is refused before
// the tracker is touched, and a move that would pass a position limit on its
// way: the scenario's sinusoid rushes towards joint 1's upper limit (it
// turns 1 cm before it), and the goal limits brake far more gently than it.
TEST(ApplyGoal, RefusalsLeaveTheReferenceAsItWas) {
  const dynamics::Model model(dynamics::load_urdf_spec(test::robot_path("smart3s2_planar.urdf")));
  const double upper = model.joint(0).limits.upper;
  ASSERT_TRUE(std::isfinite(upper));
  control::ReferenceSpec sin = control::paper_reference(control::ReferenceType::kSin, 3);
  sin.base[0] = upper - 0.21;
  sin.amplitude[0] = 0.2;
  sin.frequency_hz = 0.5;
  control::Tracker tracker;
  control::LawSpec law;
  law.sosm.w_max = Vec3(230, 1330, 10220);
  const motion::Limits lim{Vec3(1.0, 1.0, 1.0), Vec3(0.5, 0.5, 0.5), Vec3(5.0, 5.0, 5.0)};
  tracker.configure(sin, law, 3, 1e-3, lim, lim);
  Vec q = Vec::Zero(3), v = Vec::Zero(3), y = Vec::Zero(3);
  ASSERT_EQ(tracker.update(0, q, v, y), Status::kOk);
  net::GoalStatus st;
  st.q = st.q_ref = Vec::Zero(3);
  const auto apply = [&](net::GoalKind kind, const Vec& goal, bool safe = false, double dur = 0.0) {
    apply_goal(&tracker, model, safe, 0, {kind, dur, goal}, st);
    return st.verdict;
  };
  // at t = 0 the sinusoid passes its base at 0.63 rad/s: braking at 0.5 rad/s^2 takes > 0.4 rad
  const Vec r0 = tracker.reference().q;
  const Vec ahead = Vec3(r0[0] + 0.001, r0[1], r0[2]);
  EXPECT_EQ(apply(net::GoalKind::kMove, ahead), net::GoalVerdict::kPassesLimits);
  EXPECT_EQ(st.detail, 1u);
  EXPECT_FALSE(tracker.commanded());  // the reference is still the sinusoid
  const Vec outside = Vec3(ahead[0], 100.0, ahead[2]);
  EXPECT_EQ(apply(net::GoalKind::kMove, outside), net::GoalVerdict::kOutsideLimits);
  EXPECT_EQ(st.detail, 2u);
  EXPECT_EQ(apply(net::GoalKind::kMove, Vec::Zero(2)), net::GoalVerdict::kJoints);
  EXPECT_EQ(st.detail, 3u);
  EXPECT_EQ(apply(net::GoalKind::kMove, ahead, true), net::GoalVerdict::kSafe);
  EXPECT_EQ(apply(net::GoalKind::kQuery, ahead, true), net::GoalVerdict::kAccepted);
  EXPECT_TRUE(st.state & net::kGoalStateSafe);
  EXPECT_EQ(apply(net::GoalKind::kMove, ahead, false, -1.0), net::GoalVerdict::kBadDuration);
  apply_goal(nullptr, model, false, 0, {net::GoalKind::kMove, 0.0, ahead}, st);
  EXPECT_EQ(st.verdict, net::GoalVerdict::kUnknownRobot);
  EXPECT_FALSE(tracker.commanded());
  // even a goal behind: braking alone passes the limit. A stop is never
  // refused (the shortest way to rest there is; the RC's guard trips beyond
  // the limit's margin)
  const Vec behind = Vec3(r0[0] - 0.5, r0[1], r0[2]);
  EXPECT_EQ(apply(net::GoalKind::kMove, behind), net::GoalVerdict::kPassesLimits);
  EXPECT_FALSE(tracker.commanded());
  EXPECT_EQ(apply(net::GoalKind::kStop, Vec::Zero(3)), net::GoalVerdict::kAccepted);
  EXPECT_TRUE(tracker.commanded());
  EXPECT_GT(st.duration_s, 0.0);
}

}  // namespace
}  // namespace splitloop::node

namespace splitloop::control {
namespace {

// Streaming: a sinusoid of setpoints sent at 1 kHz (the commander's clock;
// well inside the limits: its acceleration a quarter of theirs), arriving
// through a link that delays them by 0-30 ms (so reorders them), loses 10 %
// and duplicates 5 %; then a jump, and silence.
TEST(Streaming, LateLostDuplicatedOrJumpingSetpointsNeverPassALimitAndSilenceStops) {
  Fixture f;
  const Vec lower = Vec::Constant(3, -1.0), upper = Vec::Constant(3, 1.0);
  Rng rng(test::test_seed());
  const auto u = [&](Rng& r) { return r.uniform(); };
  struct Arrival {
    TimeNs at, sent;
    Vec q;
  };
  std::vector<Arrival> in;
  const auto setpoint = [](TimeNs sent) {
    const double s = to_seconds(sent);
    return Vec(Vec3(0.25 * std::sin(2 * M_PI * 0.5 * s), 0.3 * std::sin(2 * M_PI * 0.35 * s), 0.0));
  };
  for (TimeNs sent = 0; sent < 4 * kNsPerS; sent += kNsPerMs) {
    if (u(rng) < 0.1) continue;  // lost
    const TimeNs at = sent + static_cast<TimeNs>(u(rng) * 30e6);
    in.push_back({at, sent, setpoint(sent)});
    if (u(rng) < 0.05) in.push_back({at + 3 * kNsPerMs, sent, setpoint(sent)});  // duplicated
  }
  in.push_back(
      {4200 * kNsPerMs, 4100 * kNsPerMs, Vec3(0.95, -0.95, 0.9)});  // a jump near the limits
  std::sort(in.begin(), in.end(), [](const Arrival& a, const Arrival& b) { return a.at < b.at; });
  std::size_t next = 0;
  int followed = 0, old = 0;
  double deviation = 0.0;  // the reference vs the sinusoid, after 1 s (the lag of the link)
  TimeNs last_arrival = 0;
  for (int k = 0; k < 6000; ++k) {
    const TimeNs t = k * kNsPerMs;
    for (; next < in.size() && in[next].at <= t; ++next) {
      const Tracker::StreamResult r =
          f.tracker.stream(t, in[next].q, in[next].sent, t - in[next].sent, lower, upper);
      (r == Tracker::StreamResult::kFollowed ? followed : old)++;
      last_arrival = t;
    }
    f.step(k, k > 0);
    for (int i = 0; i < 3; ++i) {
      ASSERT_GE(f.last.q[i], lower[i] - 1e-9) << "t " << to_seconds(t);
      ASSERT_LE(f.last.q[i], upper[i] + 1e-9) << "t " << to_seconds(t);
    }
    if (k > 1000 && k < 4000)
      deviation = std::max(deviation, (f.last.q - setpoint(t)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(f.worst_excess, 1e-7);  // no limit on velocity, acceleration, jerk exceeded
  EXPECT_LT(f.worst_jump, 1.0);     // and no jump in q_d, q_d', q_d'' from one period to the next
  // newest wins: a setpoint overtaken by a later one is dropped
  EXPECT_GT(followed, 500);
  EXPECT_GT(old, 1000);
  EXPECT_LT(deviation, 0.05);
  // the stream went quiet at 4.2 s: at rest within the timeout and the stop
  EXPECT_FALSE(f.tracker.streaming());
  EXPECT_LT(to_seconds(last_arrival), 4.3);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f.last.v[i], 0.0, 1e-12);
  // a setpoint older than the last followed, arriving after the stream went quiet, is no newer
  EXPECT_EQ(
      f.tracker.stream(6000 * kNsPerMs, Vec3(0.1, 0.1, 0.1), 4000 * kNsPerMs, 0, lower, upper),
      Tracker::StreamResult::kOld);
  EXPECT_FALSE(f.tracker.streaming());
}

}  // namespace
}  // namespace splitloop::control

namespace splitloop::study {
namespace {

// The measurement of docs/motion.md, "Streaming", in virtual time: the
// split sinusoid with the reference built in, against the same sinusoid
// streamed at 1 kHz by the co-simulation's commander over a link of 0-30 ms
// jitter and 10 % loss; and in every placement, the stream followed.
TEST(StreamingCosim, ASinusoidStreamedThroughJitterAndLossTracksNearTheBuiltInOne) {
  const auto run = [](const std::vector<scenario::Override>& extra) {
    std::vector<scenario::Override> o = {{"network.t_max_ms", "0"}, {"duration_s", "8"}};
    o.insert(o.end(), extra.begin(), extra.end());
    return run_scenario(
        scenario::load_scenario(test::source_path("config/experiments/split_sin_30ms.yaml"), o),
        false);
  };
  const results::RunOutcome built_in = run({});
  const results::RunOutcome streamed =
      run({{"stream.link.t_max_ms", "30"}, {"stream.link.loss", "0.1"}});
  ASSERT_TRUE(streamed.metrics.finite);
  std::cout << "[ measured ] RMS after settling [deg], built in "
            << built_in.metrics.rms_settled_deg.transpose()
            << ", streamed (30 ms jitter, 10 % loss) "
            << streamed.metrics.rms_settled_deg.transpose() << "; setpoints followed "
            << streamed.result.command.delivered << ", overtaken " << streamed.result.command.stale
            << ", lost " << streamed.result.command.lost << " of " << streamed.result.command.sent
            << "\n";
  EXPECT_EQ(streamed.metrics.safety.trips, 0u);
  EXPECT_GT(streamed.result.command.delivered, 1000u);
  EXPECT_GT(streamed.result.command.lost, 500u);
  for (int i = 0; i < 3; ++i) {
    // the stream costs accuracy (it is extrapolated over its age), within bounds
    EXPECT_LT(streamed.metrics.rms_settled_deg[i], 0.3) << "joint " << i + 1;
    EXPECT_GE(streamed.metrics.rms_settled_deg[i], 0.5 * built_in.metrics.rms_settled_deg[i]);
  }
  for (const char* placement : {"local", "central"}) {
    const results::RunOutcome p = run({{"placement", placement}, {"stream.link.t_max_ms", "5"}});
    EXPECT_GT(p.result.command.delivered, 1000u) << placement;
    EXPECT_EQ(p.metrics.safety.trips, 0u) << placement;
    for (int i = 0; i < 3; ++i) EXPECT_LT(p.metrics.rms_settled_deg[i], 0.5) << placement;
  }
}

}  // namespace
}  // namespace splitloop::study
