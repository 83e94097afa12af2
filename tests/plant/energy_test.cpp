// Energy of the frictionless, unactuated plant over 10 s, with each integrator.
//
// The error is max_t |E(t) - E(0)| divided by the largest kinetic energy of
// the swing (the natural scale of the motion). Bounds asserted and why:
// - RK4 (4th order): at the default substep h = 0.1 ms the error is at the
//   round-off level (measured ~2e-14 on the SMART3-S2, ~2e-10 on the Panda,
//   whose light wrist moves ~10x faster); we assert 1e-8. Its order is shown
//   at coarse steps (1.6 ms vs 0.8 ms), where truncation dominates round-off,
//   over 1 s (the 10 s swing is chaotic, so its maximum error jumps between
//   step sizes): halving h must shrink the error >= 8x (16x for 4th order).
// - Semi-implicit Euler (1st order): symplectic only when the inertia is
//   constant; in velocity form with a configuration-dependent B(q) its energy
//   error oscillates with amplitude ~ h * omega_max and also drifts slowly
//   (the Panda's doubles from the first 5 s to the last). omega_max is
//   ~10 rad/s on the heavy SMART3-S2 and ~1000 rad/s on the Panda's light
//   wrist, so we assert 1e-3 and 0.2 respectively over 10 s (measured 1.3e-4
//   and 0.08), and, over 1 s like RK4's order, that halving h shrinks the
//   error >= 1.5x (2x for 1st order). Use RK4 where energy matters; Euler is
//   there for speed.

#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/plant/simulated_robot.hpp"
#include "support/test_support.hpp"

namespace splitloop::plant {
namespace {

dynamics::Model frictionless(const std::string& robot) {
  dynamics::ModelSpec spec = dynamics::load_urdf_spec(test::robot_path(robot));
  for (auto& j : spec.joints) j.friction = {};
  return dynamics::Model(spec);
}

struct EnergyError {
  double first_half = 0.0;   // max |E - E0| / max kinetic over [0, 5] s
  double second_half = 0.0;  // same over (5, 10] s
  double overall() const { return std::max(first_half, second_half); }
};

EnergyError energy_error(const std::string& robot, Integrator integrator, TimeNs substep,
                         TimeNs duration = 10 * kNsPerS) {
  const dynamics::Model model = frictionless(robot);
  const int n = model.nv();
  Vec q0(n), v0(n);
  for (int i = 0; i < n; ++i) {
    q0[i] = 0.9 - 0.35 * i;
    v0[i] = 0.6 * ((i % 2) ? -1.0 : 1.0);
  }
  PlantConfig cfg;
  cfg.substep = substep;
  cfg.integrator = integrator;
  SimulatedRobot robot_sim(model, cfg, q0, v0);
  dynamics::Data data(model);
  const double e0 = robot_sim.energy();
  EnergyError out;
  double max_kinetic = 0.0;
  for (TimeNs t = 0; t <= duration; t += 3'200'000) {
    robot_sim.advance_to(t);
    const double err = std::abs(robot_sim.energy() - e0);
    double& half = t <= duration / 2 ? out.first_half : out.second_half;
    half = std::max(half, err);
    max_kinetic =
        std::max(max_kinetic, dynamics::kinetic_energy(model, data, robot_sim.q(), robot_sim.v()));
  }
  out.first_half /= max_kinetic;
  out.second_half /= max_kinetic;
  return out;
}

struct EnergyCase {
  std::string robot;
  double euler_bound;
};

// Readable test logs: gtest otherwise dumps the parameter's raw bytes.
void PrintTo(const EnergyCase& c, std::ostream* os) {
  *os << c.robot << " (Euler bound " << c.euler_bound << ")";
}

class Energy : public ::testing::TestWithParam<EnergyCase> {};

TEST_P(Energy, Rk4ConservesEnergyToFourthOrder) {
  const double fine = energy_error(GetParam().robot, Integrator::kRk4, 100'000).overall();
  const double e1 = energy_error(GetParam().robot, Integrator::kRk4, 1'600'000, kNsPerS).overall();
  const double e2 = energy_error(GetParam().robot, Integrator::kRk4, 800'000, kNsPerS).overall();
  std::cout << "[ measured ] RK4 relative energy error over 10 s at h=0.1ms: " << fine
            << "; over 1 s at h=1.6ms " << e1 << ", h=0.8ms " << e2 << ", ratio " << e1 / e2
            << "\n";
  EXPECT_LE(fine, 1e-8);
  EXPECT_GE(e1 / e2, 8.0);
}

TEST_P(Energy, SemiImplicitEulerErrorIsBoundedAndFirstOrder) {
  const EnergyError e = energy_error(GetParam().robot, Integrator::kSemiImplicitEuler, 100'000);
  const double e1 =
      energy_error(GetParam().robot, Integrator::kSemiImplicitEuler, 100'000, kNsPerS).overall();
  const double e2 =
      energy_error(GetParam().robot, Integrator::kSemiImplicitEuler, 50'000, kNsPerS).overall();
  std::cout << "[ measured ] semi-implicit Euler relative energy error over 10 s at h=0.1ms: "
            << e.overall() << " (first 5 s " << e.first_half << ", last 5 s " << e.second_half
            << "); over 1 s at h=0.1ms " << e1 << ", h=0.05ms " << e2 << ", ratio " << e1 / e2
            << "\n";
  EXPECT_LE(e.overall(), GetParam().euler_bound);
  EXPECT_GE(e1 / e2, 1.5);
}

INSTANTIATE_TEST_SUITE_P(ShippedRobots, Energy,
                         ::testing::Values(EnergyCase{"smart3s2_planar.urdf", 1e-3},
                                           EnergyCase{"panda.urdf", 0.2}),
                         [](const ::testing::TestParamInfo<EnergyCase>& param_info) {
                           return param_info.param.robot.substr(0,
                                                                param_info.param.robot.find('.'));
                         });

TEST(Dissipation, FrictionOnlyRemovesEnergy) {
  dynamics::ModelSpec spec = dynamics::load_urdf_spec(test::robot_path("smart3s2_planar.urdf"));
  for (auto& j : spec.joints) j.friction.sign_smoothing = 0.01;
  PlantConfig cfg;
  Vec q0(3), v0(3);
  q0 << 0.8, -0.5, 1.0;
  v0 << 0.5, 1.0, -2.0;
  SimulatedRobot robot(dynamics::Model(spec), cfg, q0, v0);
  double previous = robot.energy();
  for (TimeNs t = kNsPerMs; t <= 3 * kNsPerS; t += kNsPerMs) {
    robot.advance_to(t);
    const double e = robot.energy();
    ASSERT_LE(e, previous + 1e-9) << "energy rose at t = " << to_seconds(t) << " s";
    previous = e;
  }
}

}  // namespace
}  // namespace splitloop::plant
