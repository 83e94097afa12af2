// The model guard driven directly: the load a held term's distance makes,
// computed by hand; the sample it answers found in the ring, or not; and the
// RC with `watchdog: model` holding a term while the arm stays near its
// sample, tripping (model-term, on the joint that passed its budget, with
// that value) once the arm moves away, and at the hard age limit however
// still the arm is.

#include "splitloop/node/model_guard.hpp"

#include "splitloop/control/reference.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/node/nodes.hpp"
#include "support/test_support.hpp"

namespace splitloop::node {
namespace {

/// Two joints: joint 1's load is 10 (beta) x 2 |dq1| + |dq2|, plus its rate
/// 1, and joint 2 feels half of joint 1's through the load matrix.
control::HeldTermBound two_joints() {
  control::HeldTermBound b;
  b.k_q = (Mat(2, 2) << 2, 1, 0, 1).finished();
  b.k_v = (Mat(2, 2) << 0, 0, 0, 0.5).finished();
  b.rate = Vec::Constant(2, 1.0);
  b.load = (Mat(2, 2) << 1, 0, 0.5, 1).finished();
  b.budget = (Vec(2) << 21.0, 100.0).finished();
  b.beta = 10.0;
  return b;
}

TEST(HeldTermBound, LoadIsBetaTimesTheDistancePlusTheRateThroughTheLoadMatrix) {
  const control::HeldTermBound b = two_joints();
  Vec scratch(2), load(2);
  b.load_of((Vec(2) << 0.5, 1.0).finished(), (Vec(2) << 3.0, 2.0).finished(), scratch, load);
  // h = beta (Kq dq + Kv dv) + rate = 10 (2, 2) + 1 = (21, 21); load = (21, 10.5 + 21)
  EXPECT_DOUBLE_EQ(load[0], 21.0);
  EXPECT_DOUBLE_EQ(load[1], 31.5);
}

TEST(ModelGuard, FindsTheSampleATermAnswersAndJudgesTheDistanceFromIt) {
  ModelGuard g(two_joints(), 10 * kNsPerMs, kNsPerMs);
  for (int k = 0; k < 30; ++k)  // the ring holds the last 12: 10 ms at 1 ms, and two more
    g.record(k * kNsPerMs, Vec::Constant(2, 0.01 * k), Vec::Zero(2));
  const Vec v = Vec::Zero(2);
  // at its own sample's state: only the rate's load, within
  EXPECT_TRUE(g.check(25 * kNsPerMs, Vec::Constant(2, 0.25), v).within);
  // joint 1: 10 (2 dq + dq) + 1 = 30 dq + 1 passes 21 beyond dq = 2/3
  const ModelGuard::Verdict near = g.check(25 * kNsPerMs, Vec::Constant(2, 0.25 + 0.6), v);
  EXPECT_TRUE(near.within);
  const ModelGuard::Verdict far = g.check(25 * kNsPerMs, Vec::Constant(2, 0.25 + 0.7), v);
  EXPECT_FALSE(far.within);
  EXPECT_EQ(far.joint, 0);
  EXPECT_DOUBLE_EQ(far.value, (30 * 0.7 + 1) / 21.0);
  // a sample the ring no longer holds (or never did): not within, no joint
  for (const TimeNs gone : {10 * kNsPerMs, 25 * kNsPerMs + 1, 40 * kNsPerMs}) {
    const ModelGuard::Verdict v_gone = g.check(gone, Vec::Constant(2, 0.25), v);
    EXPECT_FALSE(v_gone.within) << gone;
    EXPECT_EQ(v_gone.joint, -1) << gone;
  }
  EXPECT_TRUE(g.check(18 * kNsPerMs, Vec::Constant(2, 0.18), v).within);  // the oldest kept
}

TEST(ModelGuard, RefusesABoundOfTheWrongShapeOrNoBudget) {
  control::HeldTermBound b = two_joints();
  b.k_v = Mat::Zero(3, 3);
  EXPECT_THROW(ModelGuard(b, kNsPerMs * 10, kNsPerMs), Error);
  b = two_joints();
  b.budget[1] = 0;
  EXPECT_THROW(ModelGuard(b, kNsPerMs * 10, kNsPerMs), Error);
}

class RcModelGuard : public ::testing::Test {
 protected:
  dynamics::Model model = dynamics::load_urdf(test::robot_path("smart3s2_planar.urdf"));
  RcNodeConfig config() const {
    RcNodeConfig c;
    c.placement = Placement::kSplit;
    c.control.identified = &model;
    c.control.reference.type = control::ReferenceType::kSin;
    c.control.reference.base = Vec::Zero(3);
    c.control.reference.amplitude = Vec3(0.1, 0.1, 0.1);
    c.control.law.sosm.w_max = Vec3(230, 1330, 10220);
    c.safety.watchdog = Watchdog::kModel;
    c.safety.stale_max = 500 * kNsPerMs;
    c.safety.velocity_limit = Vec::Constant(3, 1e4);  // the steps below are not too fast
    // joint 2's load: 10 x 100 |dq2|, within 50 up to 0.05 rad from the sample
    control::HeldTermBound& b = c.safety.held_term;
    b.k_q = Mat::Zero(3, 3);
    b.k_q(1, 1) = 100.0;
    b.k_v = Mat::Zero(3, 3);
    b.rate = Vec::Zero(3);
    b.load = Mat::Identity(3, 3);
    b.budget = Vec::Constant(3, 50.0);
    return c;
  }
};

TEST_F(RcModelGuard, HoldsATermWhileTheArmStaysNearItsSampleAndTripsWhenItMoves) {
  RcNode rc(config());
  RcTick out;
  const Vec q0(Vec3(0.01, 0.02, 0.03));
  const auto at = [&](int k, const Vec& q) { return robot::JointMeasurement{k * kNsPerMs, q}; };
  (void)rc.tick(at(0, q0), out);
  // one command, answering sample 1 (t = 0), never followed by another
  ASSERT_TRUE(rc.receive({net::CommandKind::kModelTerm, 1, 1, 0, Vec3(1, 2, 3)}));
  // 300 ms still: far past the age watchdog's 50 ms, within the model's bound
  for (int k = 1; k <= 300; ++k) (void)rc.tick(at(k, q0), out);
  EXPECT_FALSE(out.safe);
  EXPECT_EQ(rc.safety().trips, 0u);
  // joint 2 moves 0.04 rad from the sample: still within (load 40 of 50)
  (void)rc.tick(at(301, q0 + Vec3(0, 0.04, 0)), out);
  EXPECT_FALSE(out.safe);
  // 0.06 rad: load 60, 1.2 of the budget, on joint 2 (0-based 1)
  (void)rc.tick(at(302, q0 + Vec3(0, 0.06, 0)), out);
  ASSERT_TRUE(out.safe);
  EXPECT_EQ(out.reason, SafeReason::kModel);
  EXPECT_EQ(out.trip_joint, 1);
  EXPECT_NEAR(out.trip_value, 1.2, 1e-9);
  EXPECT_EQ(rc.safety().trips, 1u);
}

TEST_F(RcModelGuard, AHeldTermPastTheHardAgeLimitTripsHoweverStillTheArm) {
  RcNode rc(config());
  RcTick out;
  const Vec q0(Vec3(0.01, 0.02, 0.03));
  (void)rc.tick({0, q0}, out);
  ASSERT_TRUE(rc.receive({net::CommandKind::kModelTerm, 1, 1, 0, Vec3(1, 2, 3)}));
  int tripped_at = -1;
  for (int k = 1; k <= 600 && tripped_at < 0; ++k) {
    (void)rc.tick({k * kNsPerMs, q0}, out);
    if (out.safe) tripped_at = k;
  }
  // the first period whose term is older than 500 ms
  EXPECT_EQ(tripped_at, 501);
  EXPECT_EQ(out.reason, SafeReason::kStale);
  EXPECT_NEAR(out.trip_value, 501.0, 1e-9);  // its age [ms]
}

TEST_F(RcModelGuard, AFreshStreamEndsAModelTrip) {
  RcNode rc(config());
  RcTick out;
  const Vec q0(Vec3(0.01, 0.02, 0.03)), moved = q0 + Vec3(0, 0.1, 0);
  (void)rc.tick({0, q0}, out);
  ASSERT_TRUE(rc.receive({net::CommandKind::kModelTerm, 1, 1, 0, Vec3(1, 2, 3)}));
  (void)rc.tick({kNsPerMs, moved}, out);
  ASSERT_TRUE(out.safe);
  // commands answering the arm's own samples again: 10 in a row resume
  for (int k = 2; k < 40 && out.safe; ++k) {
    ASSERT_TRUE(rc.receive({net::CommandKind::kModelTerm, static_cast<std::uint64_t>(k),
                            static_cast<std::uint64_t>(k), (k - 1) * kNsPerMs, Vec3(1, 2, 3)}));
    (void)rc.tick({k * kNsPerMs, moved}, out);
  }
  EXPECT_FALSE(out.safe);
  EXPECT_EQ(rc.safety().resumes, 1u);
}

TEST_F(RcModelGuard, ATrackingErrorBeyondMaxErrorLatchesNamingItsJoint) {
  RcNodeConfig c = config();
  c.placement = Placement::kLocal;  // the law runs here, its error known each period
  c.safety.max_error = Vec3(0.5, 0.01, 0.5);
  RcNode rc(c);
  RcTick out;
  (void)rc.tick({0, Vec3(0, 0, 0)}, out);
  EXPECT_FALSE(out.safe);
  (void)rc.tick({kNsPerMs, Vec3(0, 0.05, 0)}, out);  // 0.05 rad off a reference at 0
  ASSERT_TRUE(out.safe);
  EXPECT_EQ(out.reason, SafeReason::kTracking);
  EXPECT_EQ(out.trip_joint, 1);
  EXPECT_NEAR(std::abs(out.trip_value), 0.05, 1e-3);
  for (int k = 2; k < 100; ++k) (void)rc.tick({k * kNsPerMs, Vec3(0, 0, 0)}, out);
  EXPECT_TRUE(out.safe) << "latched";
}

}  // namespace
}  // namespace splitloop::node
