// The MuJoCo plant engine: on the same arm, with no friction, MuJoCo's RK4
// follows splitloop's RK4 (independent physics agreeing is the check of
// both); its damping and frictionloss are the URDF's viscous and Coulomb
// friction (a held torque below the Coulomb level does not move the joint,
// one above accelerates it at (u - Fc) / I); the robot's sensors and
// actuators are SimulatedRobot's either way; a model MuJoCo refuses is
// refused with MuJoCo's words; a scenario switches engine with one key.

#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/mujoco/mujoco_physics.hpp"
#include "splitloop/scenario/system.hpp"
#include "splitloop/study/runner.hpp"
#include "support/random_arm.hpp"
#include "support/test_support.hpp"

namespace splitloop {
namespace {

using ::testing::HasSubstr;

plant::SimulatedRobot robot(const dynamics::ModelSpec& spec, bool mujoco, const Vec& q0,
                            const Vec& v0) {
  plant::PlantConfig pc;
  pc.integrator = plant::Integrator::kRk4;
  return plant::SimulatedRobot(dynamics::Model(spec), pc, q0, v0,
                               mujoco ? mujoco::make_physics(spec, pc.integrator) : nullptr);
}

dynamics::ModelSpec frictionless(dynamics::ModelSpec spec) {
  for (auto& j : spec.joints) j.friction = {};
  return spec;
}

TEST(MujocoPlant, FollowsSplitloopsIntegrationWithoutFriction) {
  Rng rng(test::test_seed());
  for (const char* name : {"smart3s2_planar.urdf", "panda.urdf"}) {
    SCOPED_TRACE(name);
    const dynamics::ModelSpec spec = frictionless(dynamics::load_urdf_spec(test::robot_path(name)));
    const int n = static_cast<int>(spec.joints.size());
    // from the middle of the joint ranges, falling under gravity with a
    // small torque, for a time short enough to stay within the limits
    // (MuJoCo's limit constraints are physics splitloop's plant does not have)
    Vec q0 = test::random_vec(rng, n, -0.2, 0.2), v0 = test::random_vec(rng, n, -0.2, 0.2);
    for (int i = 0; i < n; ++i)
      q0[i] += 0.5 * (spec.joints[i].limits.lower + spec.joints[i].limits.upper);
    plant::SimulatedRobot ours = robot(spec, false, q0, v0), theirs = robot(spec, true, q0, v0);
    EXPECT_EQ(theirs.physics_name(), "mujoco");
    EXPECT_EQ(ours.physics_name(), "splitloop");
    const Vec u = test::random_vec(rng, n, -0.2, 0.2);
    ASSERT_EQ(ours.write(0, u), Status::kOk);
    ASSERT_EQ(theirs.write(0, u), Status::kOk);
    ours.advance_to(kNsPerS / 2);
    theirs.advance_to(kNsPerS / 2);
    for (int i = 0; i < n; ++i)
      ASSERT_TRUE(ours.q()[i] > spec.joints[i].limits.lower &&
                  ours.q()[i] < spec.joints[i].limits.upper)
          << "joint " << i + 1 << " left its range";
    const double moved = (ours.q() - q0).cwiseAbs().maxCoeff();
    const double apart = (ours.q() - theirs.q()).cwiseAbs().maxCoeff();
    std::cout << "[ measured ] " << name << ": moved " << moved << " rad in 0.5 s, engines "
              << apart << " rad apart\n";
    EXPECT_GT(moved, 0.05);
    EXPECT_LT(apart, 1e-6 * std::max(1.0, moved));
    EXPECT_EQ(theirs.counters().dynamics_failures, 0u);
  }
}

/// One horizontal revolute joint (axis along gravity): no gravity torque.
dynamics::ModelSpec turntable(double viscous, double coulomb) {
  dynamics::ModelSpec spec;
  spec.name = "turntable";
  spec.base_link = "base";
  dynamics::JointSpec j;
  j.name = "spin";
  j.link = "table";
  j.inertial.mass = 2.0;
  j.inertial.inertia = Vec3(0.3, 0.3, 0.5).asDiagonal();
  j.limits.effort = 100;
  j.limits.velocity = 10;
  j.friction.viscous = viscous;
  j.friction.coulomb = coulomb;
  spec.joints.push_back(j);
  return spec;
}

TEST(MujocoPlant, CoulombFrictionHoldsBelowItsLevelAndViscousDamps) {
  const Vec zero = Vec::Zero(1);
  Vec u(1);
  {
    plant::SimulatedRobot r = robot(turntable(0.0, 2.0), true, zero, zero);
    u << 1.5;  // below the 2 N m of dry friction
    ASSERT_EQ(r.write(0, u), Status::kOk);
    r.advance_to(kNsPerS);
    EXPECT_LT(std::abs(r.v()[0]), 0.01) << "stuck";
  }
  {
    plant::SimulatedRobot r = robot(turntable(0.0, 2.0), true, zero, zero);
    u << 3.0;
    ASSERT_EQ(r.write(0, u), Status::kOk);
    r.advance_to(kNsPerS);
    EXPECT_NEAR(r.v()[0], (3.0 - 2.0) / 0.5 * 1.0, 0.02) << "slides at (u - Fc) / I";
  }
  {
    plant::SimulatedRobot r = robot(turntable(0.5, 0.0), true, zero, zero);
    u << 1.0;
    ASSERT_EQ(r.write(0, u), Status::kOk);
    r.advance_to(5 * kNsPerS);
    const double terminal = 1.0 / 0.5, tau = 0.5 / 0.5;  // u / Fv, I / Fv
    EXPECT_NEAR(r.v()[0], terminal * (1.0 - std::exp(-5.0 / tau)), 0.01);
  }
}

TEST(MujocoPlant, SensorsAndActuatorsAreTheRobotsOwn) {
  const dynamics::ModelSpec spec = turntable(0.0, 0.0);
  plant::PlantConfig pc;
  pc.quantisation = Vec::Constant(1, 0.01);
  pc.torque_limit = Vec::Constant(1, 4.0);
  plant::SimulatedRobot r(dynamics::Model(spec), pc, Vec::Constant(1, 0.123), Vec::Zero(1),
                          mujoco::make_physics(spec, pc.integrator));
  robot::JointMeasurement m;
  ASSERT_EQ(r.read(0, m), Status::kOk);
  EXPECT_NEAR(m.q[0], 0.12, 1e-12);
  Vec u(1);
  u << 10.0;
  EXPECT_EQ(r.write(0, u), Status::kSaturated);
  EXPECT_EQ(r.applied_torque()[0], 4.0);
  u << std::nan("");
  EXPECT_EQ(r.write(0, u), Status::kNotFinite);
}

TEST(MujocoPlant, AModelMujocoRefusesIsRefusedWithItsWords) {
  dynamics::ModelSpec spec = turntable(0.0, 0.0);
  spec.joints[0].inertial.mass = 0.0;
  spec.joints[0].inertial.inertia = Mat3::Zero();
  spec.joints[0].inertial.inertia(2, 2) = 0.0;
  const std::string msg =
      test::error_of([&] { (void)mujoco::make_physics(spec, plant::Integrator::kRk4); });
  EXPECT_THAT(msg, HasSubstr("MuJoCo refused the true plant 'turntable'")) << msg;
}

TEST(MujocoPlant, AScenarioSwitchesEngineWithOneKey) {
  std::vector<scenario::Override> o = {{"duration_s", "1"}, {"settling_s", "0.2"}};
  const auto ours = study::run_scenario(
      scenario::load_scenario(test::source_path("config/experiments/table2.yaml"), o));
  o.push_back({"plant.engine", "mujoco"});
  const scenario::Scenario sc =
      scenario::load_scenario(test::source_path("config/experiments/table2.yaml"), o);
  EXPECT_EQ(scenario::make_plant(sc)->physics_name(), "mujoco");
  const auto theirs = study::run_scenario(sc);
  ASSERT_TRUE(theirs.error.empty()) << theirs.error;
  for (int i = 0; i < 3; ++i) {
    // the same controller tracks either plant to the same order
    EXPECT_LT(theirs.metrics.rms_deg[i], 3.0 * ours.metrics.rms_deg[i]) << i;
    EXPECT_GT(theirs.metrics.rms_deg[i], ours.metrics.rms_deg[i] / 3.0) << i;
    EXPECT_NE(theirs.metrics.rms_deg[i], ours.metrics.rms_deg[i]) << i;
  }
}

}  // namespace
}  // namespace splitloop
