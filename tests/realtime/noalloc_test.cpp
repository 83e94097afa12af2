// Every real-time entry point allocates nothing after construction. A
// replaced global operator new counts allocations made while a counter is
// alive; the first test proves the counter itself sees allocations.

#include <memory>
#include <vector>

#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/plant/simulated_robot.hpp"
#include "support/alloc_counter.hpp"
#include "support/test_support.hpp"

namespace splitloop {
namespace {

using test::AllocCounter;

TEST(AllocCounter, SeesAllocations) {
  AllocCounter c;
  auto p = std::make_unique<std::vector<int>>(100);
  EXPECT_GE(c.count(), 2u);
}

class NoAlloc : public ::testing::TestWithParam<const char*> {
 protected:
  dynamics::Model model = [] {
    dynamics::ModelSpec s = dynamics::load_urdf_spec(test::robot_path(GetParam()));
    for (auto& j : s.joints) j.friction.sign_smoothing = 0.05;
    return dynamics::Model(s);
  }();
  dynamics::Data data{model};
  int n = model.nv();
  Rng rng{test::test_seed()};
};

TEST_P(NoAlloc, DynamicsAlgorithms) {
  const Vec q = test::random_vec(rng, n, -1, 1), v = test::random_vec(rng, n, -1, 1),
            a = test::random_vec(rng, n, -1, 1);
  AllocCounter c;
  double sink = 0.0;
  for (int k = 0; k < 10; ++k) {
    sink += dynamics::rnea(model, data, q, v, a)[0];
    sink += dynamics::bias(model, data, q, v)[0];
    sink += dynamics::gravity(model, data, q)[0];
    sink += dynamics::crba(model, data, q)(0, 0);
    sink += dynamics::friction_torque(model, data, v)[0];
    sink += static_cast<double>(dynamics::forward_dynamics(model, data, q, v, a));
    dynamics::forward_kinematics(model, data, q);
    sink += dynamics::kinetic_energy(model, data, q, v);
    sink += dynamics::potential_energy(model, data, q);
  }
  EXPECT_EQ(c.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST_P(NoAlloc, SimulatedRobotReadWriteAdvance) {
  for (const plant::Integrator integ :
       {plant::Integrator::kRk4, plant::Integrator::kSemiImplicitEuler}) {
    plant::PlantConfig cfg;
    cfg.integrator = integ;
    cfg.quantisation = Vec::Constant(n, 1e-5);
    cfg.noise_std = Vec::Constant(n, 1e-6);
    cfg.actuator_time_constant = Vec::Constant(n, 1e-3);
    plant::SimulatedRobot robot(model, cfg, Vec::Zero(n), Vec::Zero(n));
    plant::JointMeasurement m;
    m.q = Vec::Zero(n);
    const Vec u = test::random_vec(rng, n, -1, 1);
    AllocCounter c;
    for (TimeNs t = 0; t < 20 * kNsPerMs; t += kNsPerMs) {
      robot.read(t, m);
      robot.write(t + 50'000, u);
    }
    EXPECT_EQ(c.count(), 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedRobots, NoAlloc,
                         ::testing::Values("smart3s2_planar.urdf", "panda.urdf"),
                         test::FileStemName{});

}  // namespace
}  // namespace splitloop
