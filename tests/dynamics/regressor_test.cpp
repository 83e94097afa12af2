// The regressor: Y(q, v, a) pi equals rnea plus friction to rounding, on the
// shipped models and on random arms (prismatic joints, arbitrary axes); the
// parameter conversions invert each other; the pseudo-inertia tells
// physical parameters from others.

#include "splitloop/dynamics/regressor.hpp"

#include <Eigen/Eigenvalues>

#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "support/random_arm.hpp"
#include "support/test_support.hpp"

namespace splitloop::dynamics {
namespace {

/// max |Y pi - (rnea + friction + offset)| / max |rnea| over random states.
double worst_error(const Model& model, Rng& rng, bool offset) {
  Data data(model);
  const int n = model.nv();
  const ParameterLayout layout{n, offset};
  Eigen::VectorXd pi = model_parameters(model, layout);
  Vec off = test::random_vec(rng, n, -1.0, 1.0);
  if (offset)
    for (int i = 0; i < n; ++i) pi[layout.offset_of(i)] = off[i];
  Eigen::MatrixXd Y(n, layout.size());
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec q = test::random_vec(rng, n, -M_PI, M_PI);
    const Vec v = test::random_vec(rng, n, -2.0, 2.0);
    const Vec a = test::random_vec(rng, n, -5.0, 5.0);
    regressor(model, data, layout, q, v, a, Y);
    Vec expected = rnea(model, data, q, v, a);
    for (int i = 0; i < n; ++i) {
      JointFriction exact = model.joint(i).friction;
      exact.sign_smoothing = 0.0;
      exact.stribeck_velocity = 0.0;
      expected[i] += friction_torque(exact, v[i]) + (offset ? off[i] : 0.0);
    }
    const Eigen::VectorXd got = Y * pi;
    worst = std::max(worst, test::rel_error(Vec(got), expected, 1.0));
  }
  return worst;
}

TEST(Regressor, TimesParametersIsInverseDynamicsOnShippedModels) {
  Rng rng(test::test_seed());
  for (const char* robot : {"smart3s2_planar.urdf", "panda.urdf"}) {
    const Model model = load_urdf(test::robot_path(robot));
    EXPECT_LE(worst_error(model, rng, false), 1e-12) << robot;
    EXPECT_LE(worst_error(model, rng, true), 1e-12) << robot << " with offsets";
  }
}

TEST(Regressor, TimesParametersIsInverseDynamicsOnRandomArms) {
  Rng rng(test::test_seed());
  for (int n : {1, 2, 4, 7, kMaxJoints}) {
    for (int k = 0; k < 5; ++k) {
      const Model model(test::random_arm(rng, n));
      EXPECT_LE(worst_error(model, rng, k % 2 == 1), 1e-11) << n << " joints, arm " << k;
    }
  }
}

TEST(Regressor, ParameterConversionsInvertEachOther) {
  Rng rng(test::test_seed());
  const ModelSpec spec = test::random_arm(rng, 6);
  for (const JointSpec& j : spec.joints) {
    const Inertial back = inertial_of(body_parameters(j.inertial));
    EXPECT_NEAR(back.mass, j.inertial.mass, 1e-14);
    EXPECT_LE((back.com - j.inertial.com).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LE((back.inertia - j.inertial.inertia).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(Regressor, PseudoInertiaIsPositiveDefiniteExactlyForPhysicalBodies) {
  Rng rng(test::test_seed());
  const ModelSpec spec = test::random_arm(rng, 6);
  const auto min_eig = [](const BodyParameters& p) {
    return Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(pseudo_inertia(p)).eigenvalues()[0];
  };
  for (const JointSpec& j : spec.joints) {
    EXPECT_GT(min_eig(body_parameters(j.inertial)), 0.0) << j.name;
    Inertial neg = j.inertial;
    neg.mass = -neg.mass;
    EXPECT_LT(min_eig(body_parameters(neg)), 0.0) << j.name << ": negative mass";
    // principal moments (a, b, a + b + 0.01) violate the triangle inequality
    Inertial tri = j.inertial;
    tri.inertia = Vec3(0.02, 0.03, 0.06).asDiagonal();
    EXPECT_LT(min_eig(body_parameters(tri)), 0.0) << j.name << ": triangle inequality";
  }
}

}  // namespace
}  // namespace splitloop::dynamics
