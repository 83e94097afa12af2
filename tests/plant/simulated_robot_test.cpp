// The simulated robot behind the Robot interface: equilibrium and gravity
// compensation (sign conventions), exact event times, torque saturation,
// refusal of bad commands, actuator lag, quantisation, noise, determinism,
// and the configuration errors.

#include "splitloop/plant/simulated_robot.hpp"

#include <cmath>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "support/test_support.hpp"

namespace splitloop::plant {
namespace {

using ::testing::HasSubstr;

dynamics::Model smart3(double smoothing = 0.01) {
  dynamics::ModelSpec spec = dynamics::load_urdf_spec(test::robot_path("smart3s2_planar.urdf"));
  for (auto& j : spec.joints) j.friction.sign_smoothing = smoothing;
  return dynamics::Model(spec);
}

std::string config_error(const PlantConfig& cfg, const dynamics::Model& m) {
  try {
    SimulatedRobot r(m, cfg, Vec::Zero(m.nv()), Vec::Zero(m.nv()));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SimulatedRobot, HangingArmStaysAtRest) {
  SimulatedRobot r(smart3(), {}, Vec::Zero(3), Vec::Zero(3));
  r.advance_to(2 * kNsPerS);
  EXPECT_LE(r.q().cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SimulatedRobot, GravityCompensationHoldsAnyPose) {
  const dynamics::Model m = smart3();
  Vec q0(3);
  q0 << 0.7, -1.1, 0.4;
  dynamics::Data d(m);
  const Vec g = dynamics::gravity(m, d, q0);
  SimulatedRobot r(m, {}, q0, Vec::Zero(3));
  ASSERT_EQ(r.write(0, g), Status::kOk);
  r.advance_to(kNsPerS);
  EXPECT_LE((r.q() - q0).cwiseAbs().maxCoeff(), 1e-9);
  // and without it the arm falls back towards hanging
  SimulatedRobot falling(m, {}, q0, Vec::Zero(3));
  falling.advance_to(100 * kNsPerMs);
  EXPECT_LT(falling.q()[0], q0[0]);
}

TEST(SimulatedRobot, EventTimesAreExact) {
  SimulatedRobot r(smart3(), {}, Vec::Zero(3), Vec::Zero(3));
  r.advance_to(250'000);  // 2.5 substeps
  EXPECT_EQ(r.time(), 250'000);
  EXPECT_EQ(r.counters().substeps, 3u);
  r.advance_to(100'000);  // the past: nothing happens
  EXPECT_EQ(r.time(), 250'000);
  JointMeasurement m;
  ASSERT_EQ(r.read(1'000'000, m), Status::kOk);
  EXPECT_EQ(m.t, 1'000'000);
}

TEST(SimulatedRobot, SaturatesToTheTorqueLimit) {
  PlantConfig cfg;
  cfg.torque_limit = Vec::Constant(3, 50.0);
  SimulatedRobot r(smart3(), cfg, Vec::Zero(3), Vec::Zero(3));
  Vec u(3);
  u << 80.0, -10.0, -1e6;
  EXPECT_EQ(r.write(0, u), Status::kSaturated);
  EXPECT_DOUBLE_EQ(r.commanded_torque()[0], 50.0);
  EXPECT_DOUBLE_EQ(r.commanded_torque()[1], -10.0);
  EXPECT_DOUBLE_EQ(r.commanded_torque()[2], -50.0);
  EXPECT_EQ(r.counters().saturated_writes, 1u);
}

TEST(SimulatedRobot, DefaultTorqueLimitIsTheModelEffort) {
  SimulatedRobot r(smart3(), {}, Vec::Zero(3), Vec::Zero(3));
  EXPECT_EQ(r.write(0, Vec::Constant(3, 1e5)), Status::kSaturated);
  EXPECT_DOUBLE_EQ(r.commanded_torque()[2], 250.0);
}

TEST(SimulatedRobot, RefusesNonFiniteAndWronglySizedCommands) {
  SimulatedRobot r(smart3(), {}, Vec::Zero(3), Vec::Zero(3));
  Vec u(3);
  u << 1.0, 2.0, 3.0;
  ASSERT_EQ(r.write(0, u), Status::kOk);
  Vec nan = u;
  nan[1] = std::nan("");
  EXPECT_EQ(r.write(1000, nan), Status::kNotFinite);
  Vec inf = u;
  inf[2] = INFINITY;
  EXPECT_EQ(r.write(2000, inf), Status::kNotFinite);
  EXPECT_EQ(r.write(3000, Vec::Zero(2)), Status::kBadSize);
  EXPECT_EQ(r.commanded_torque(), u);
  EXPECT_EQ(r.counters().rejected_writes, 3u);
  EXPECT_TRUE(all_finite(r.q()));
}

TEST(SimulatedRobot, ActuatorLagIsFirstOrder) {
  // A welded arm would be simplest; instead look at the actuator state alone.
  PlantConfig cfg;
  cfg.actuator_time_constant = Vec::Constant(3, 0.005);
  SimulatedRobot r(smart3(), cfg, Vec::Zero(3), Vec::Zero(3));
  Vec u = Vec::Constant(3, 10.0);
  ASSERT_EQ(r.write(0, u), Status::kOk);
  EXPECT_DOUBLE_EQ(r.applied_torque()[0], 0.0);
  r.advance_to(5 * kNsPerMs);  // one time constant
  EXPECT_NEAR(r.applied_torque()[0], 10.0 * (1.0 - std::exp(-1.0)), 1e-8);
  r.advance_to(50 * kNsPerMs);
  EXPECT_NEAR(r.applied_torque()[0], 10.0, 1e-3);
}

TEST(SimulatedRobot, QuantisesOnAnOffsetGrid) {
  PlantConfig cfg;
  const double step = 1e-3;
  cfg.quantisation = Vec::Constant(3, step);
  cfg.quantisation_offset = Vec::Constant(3, 0.25);
  Vec q0(3);
  q0 << 0.12345, -0.5, 0.3;
  const dynamics::Model m = smart3();
  dynamics::Data d(m);
  SimulatedRobot r(m, cfg, q0, Vec::Zero(3));
  ASSERT_EQ(r.write(0, dynamics::gravity(m, d, q0)), Status::kOk);
  JointMeasurement meas;
  ASSERT_EQ(r.read(0, meas), Status::kOk);
  for (int i = 0; i < 3; ++i) {
    const double counts = meas.q[i] / step - 0.25;
    EXPECT_NEAR(counts, std::round(counts), 1e-9) << "joint " << i << " is off the grid";
    EXPECT_LE(std::abs(meas.q[i] - q0[i]), step / 2 + 1e-15);
  }
}

TEST(SimulatedRobot, NoiseHasTheConfiguredSpreadAndIsSeeded) {
  PlantConfig cfg;
  cfg.noise_std = Vec::Constant(3, 1e-4);
  cfg.seed = 7;
  const dynamics::Model m = smart3();
  SimulatedRobot a(m, cfg, Vec::Zero(3), Vec::Zero(3));
  SimulatedRobot b(m, cfg, Vec::Zero(3), Vec::Zero(3));
  double sum2 = 0.0;
  const int samples = 20000;
  JointMeasurement ma, mb;
  for (int k = 0; k < samples; ++k) {
    ASSERT_EQ(a.read(0, ma), Status::kOk);
    ASSERT_EQ(b.read(0, mb), Status::kOk);
    ASSERT_EQ(ma.q, mb.q);
    sum2 += ma.q[0] * ma.q[0];
  }
  EXPECT_NEAR(std::sqrt(sum2 / samples), 1e-4, 0.03e-4);
}

TEST(SimulatedRobot, ConfigErrorsNameTheFieldAndTheExpectation) {
  const dynamics::Model m = smart3();
  PlantConfig wrong_size;
  wrong_size.quantisation = Vec::Constant(2, 1e-3);
  EXPECT_THAT(
      config_error(wrong_size, m),
      AllOf(HasSubstr("plant quantisation"), HasSubstr("expected 3 values"), HasSubstr("found 2")));
  PlantConfig bad_offset;
  bad_offset.quantisation_offset = Vec::Constant(3, 1.5);
  EXPECT_THAT(config_error(bad_offset, m), HasSubstr("quantisation_offset[0]"));
  PlantConfig bad_lag;
  bad_lag.actuator_time_constant = Vec::Constant(3, 1e-5);
  EXPECT_THAT(config_error(bad_lag, m), HasSubstr(">= the substep"));
  PlantConfig bad_step;
  bad_step.substep = 0;
  EXPECT_THAT(config_error(bad_step, m), HasSubstr("plant substep"));
  // friction too stiff for the substep, and an exact sign
  EXPECT_THAT(config_error({}, smart3(1e-5)),
              AllOf(HasSubstr("joint1"), HasSubstr("stable"), HasSubstr("raise sign_smoothing")));
  EXPECT_THAT(config_error({}, smart3(0.0)), HasSubstr("sign_smoothing > 0"));
}

}  // namespace
}  // namespace splitloop::plant

#include "splitloop/plant/handoff_robot.hpp"

namespace splitloop::plant {
namespace {

TEST(HandoffRobot, PassesTheDriversReadingAndTheRcsTorque) {
  HandoffRobot port(2);
  JointMeasurement m;
  EXPECT_EQ(port.read(5, m), Status::kNoData);  // nothing handed over yet
  port.measured(Eigen::Vector2d(0.1, 0.2));
  ASSERT_EQ(port.read(7, m), Status::kOk);
  EXPECT_EQ(m.t, 7);  // stamped with the period the RC steps
  EXPECT_EQ(m.q, Vec(Eigen::Vector2d(0.1, 0.2)));
  port.measured(Eigen::Vector2d(0.1, 0.2), Status::kStale);
  EXPECT_EQ(port.read(8, m), Status::kStale);
  EXPECT_EQ(port.write(8, Eigen::Vector2d(3, 4)), Status::kOk);
  EXPECT_EQ(port.torque(), Vec(Eigen::Vector2d(3, 4)));
  EXPECT_EQ(port.write(9, Vec::Zero(3)), Status::kBadSize);
  EXPECT_EQ(port.write(9, Eigen::Vector2d(NAN, 0)), Status::kNotFinite);
  EXPECT_TRUE(port.refused());
  EXPECT_EQ(port.torque(), Vec(Eigen::Vector2d(3, 4)));  // the last good one stays
}

}  // namespace
}  // namespace splitloop::plant
