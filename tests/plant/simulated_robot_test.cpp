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
  robot::JointMeasurement m;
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
  robot::JointMeasurement meas;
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
  robot::JointMeasurement ma, mb;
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
  // an exact sign is infinitely stiff: refused, naming the key that fixes it
  EXPECT_THAT(config_error({}, smart3(0.0)),
              AllOf(HasSubstr("sign_smoothing > 0"), HasSubstr("uncertainty.sign_smoothing")));
}

TEST(SimulatedRobot, FrictionTooStiffForTheExplicitStepIsIntegratedImplicitlyAndSaysSo) {
  for (const Integrator configured : {Integrator::kRk4, Integrator::kSemiImplicitEuler}) {
    PlantConfig cfg;
    cfg.integrator = configured;
    const SimulatedRobot stiff(smart3(1e-5), cfg, Vec::Zero(3), Vec::Zero(3));
    EXPECT_EQ(stiff.integrator(), Integrator::kImplicitFriction);
    EXPECT_THAT(stiff.integrator_note(),
                AllOf(HasSubstr("joint"), HasSubstr("too stiff for"), HasSubstr("implicitly")));
    const SimulatedRobot fine(smart3(0.01), cfg, Vec::Zero(3), Vec::Zero(3));
    EXPECT_EQ(fine.integrator(), configured);  // what the user chose, when it is stable
    EXPECT_EQ(fine.integrator_note(), "");
  }
}

}  // namespace
}  // namespace splitloop::plant

#include "support/random_arm.hpp"

namespace splitloop::plant {
namespace {

/// A random arm whose links get lighter towards the tip, the lightest
/// `ratio` times lighter than the heaviest (mass and inertia), with Coulomb
/// friction on every joint: the arms a new user brings (a light wrist).
dynamics::Model light_tipped_arm(Rng& rng, int n, double ratio) {
  dynamics::ModelSpec spec = test::random_arm(rng, n, false);
  for (int i = 0; i < n; ++i) {
    dynamics::JointSpec& j = spec.joints[static_cast<std::size_t>(i)];
    const double scale = std::pow(ratio, -static_cast<double>(i) / (n - 1));  // 1 .. 1/ratio
    j.inertial.mass = 8.0 * scale;
    j.inertial.inertia *= scale;
    j.friction.viscous = 0.05;
    j.friction.coulomb = 0.5;
    j.friction.sign_smoothing = 0.01;
  }
  return dynamics::Model(spec);
}

// A physically valid arm is never refused by the simulator's numerics: on
// arms whose lightest link is 100x lighter than the heaviest, the friction
// (too stiff for RK4 at 0.1 ms on that link) is integrated implicitly.
// Driven by a PD law towards a random pose (a closed loop, as in a run: an
// open-loop swing of six links is chaotic and would compare nothing), it
// follows an RK4 run at a substep short enough for RK4 (the reference) to
// the accuracy a first-order step has; released, it loses energy to
// friction, as it must, and stays finite.
TEST(SimulatedRobot, ArmsWithA100xLighterLinkRunStablyAndAccurately) {
  Rng rng(test::test_seed());
  for (int trial = 0; trial < 4; ++trial) {
    const dynamics::Model model = light_tipped_arm(rng, 3 + trial, 100.0);
    const int n = model.nv();
    SCOPED_TRACE(::testing::Message() << n << " joints");
    SimulatedRobot coarse(model, {}, Vec::Zero(n), Vec::Zero(n));
    ASSERT_EQ(coarse.integrator(), Integrator::kImplicitFriction) << "the case must be stiff";
    PlantConfig fine_cfg;  // RK4 at the longest substep it is stable at (halving from 10 us)
    fine_cfg.substep = 10 * kNsPerUs;
    while (SimulatedRobot(model, fine_cfg, Vec::Zero(n), Vec::Zero(n)).integrator() !=
           Integrator::kRk4)
      fine_cfg.substep /= 2;
    SimulatedRobot fine(model, fine_cfg, Vec::Zero(n), Vec::Zero(n));
    const Vec target = test::random_vec(rng, n, -0.5, 0.5);
    dynamics::Data data(model);
    const Mat B0 = dynamics::crba(model, data, Vec::Zero(n));
    const auto pd = [&](const SimulatedRobot& r) {  // g(q) + B_ii (100 (q* - q) - 20 q')
      Vec u = dynamics::gravity(model, data, r.q());
      for (int i = 0; i < n; ++i)
        u[i] += B0(i, i) * (100.0 * (target[i] - r.q()[i]) - 20.0 * r.v()[i]);
      return u;
    };
    for (int k = 0; k < 300; ++k) {  // 0.3 s at 1 kHz
      const TimeNs t = k * kNsPerMs;
      ASSERT_EQ(coarse.write(t, pd(coarse)), Status::kOk);
      ASSERT_EQ(fine.write(t, pd(fine)), Status::kOk);
      coarse.advance_to(t + kNsPerMs);
      fine.advance_to(t + kNsPerMs);
      ASSERT_TRUE(all_finite(coarse.q()) && all_finite(coarse.v())) << "t = " << t;
    }
    const double dq = (coarse.q() - fine.q()).cwiseAbs().maxCoeff();
    const double dv = (coarse.v() - fine.v()).cwiseAbs().maxCoeff();
    std::cout << "[ measured ] " << n << " joints: |q - q_ref| " << dq << " rad, |v - v_ref| " << dv
              << " rad/s after 0.3 s\n";
    EXPECT_LT(dq, 1e-3);
    EXPECT_LT(dv, 1e-2);
    // released: gravity and friction only
    ASSERT_EQ(coarse.write(300 * kNsPerMs, Vec::Zero(n)), Status::kOk);
    double energy = coarse.energy();
    for (int k = 301; k <= 800; ++k) {
      coarse.advance_to(k * kNsPerMs);
      ASSERT_TRUE(all_finite(coarse.q()) && all_finite(coarse.v())) << "t = " << k << " ms";
      EXPECT_LE(coarse.energy(), energy + 1e-9) << "t = " << k << " ms";
      energy = coarse.energy();
    }
    EXPECT_EQ(coarse.counters().dynamics_failures, 0u);
  }
}

}  // namespace
}  // namespace splitloop::plant

#include "splitloop/robot/handoff_robot.hpp"

namespace splitloop::plant {
namespace {

TEST(HandoffRobot, PassesTheDriversReadingAndTheRcsTorque) {
  robot::HandoffRobot port(2);
  robot::JointMeasurement m;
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
