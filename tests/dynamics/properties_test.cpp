// Structural properties every correct rigid-body engine has, on both shipped
// models: B symmetric positive definite; B' - 2C skew-symmetric (C from the
// Christoffel symbols); CRBA equal to the columns RNEA builds; gravity the
// gradient of the potential energy; forward then inverse dynamics round trip.

#include <Eigen/Cholesky>

#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "support/test_support.hpp"

namespace splitloop::dynamics {
namespace {

class DynamicsProperties : public ::testing::TestWithParam<const char*> {
 protected:
  Model model = load_urdf(test::robot_path(GetParam()));
  Data data{model};
  Rng rng{test::test_seed()};
  int n = model.nv();

  Vec random_q() { return test::random_vec(rng, n, -M_PI, M_PI); }
  Vec random_v() { return test::random_vec(rng, n, -2.0, 2.0); }

  /// dB/dq_k by central differences.
  Mat dB(const Vec& q, int k, double eps = 1e-6) {
    Vec qp = q, qm = q;
    qp[k] += eps;
    qm[k] -= eps;
    const Mat Bp = crba(model, data, qp);
    const Mat Bm = crba(model, data, qm);
    return (Bp - Bm) / (2 * eps);
  }
};

TEST_P(DynamicsProperties, InertiaIsSymmetricPositiveDefinite) {
  for (int trial = 0; trial < 100; ++trial) {
    const Mat B = crba(model, data, random_q());
    EXPECT_EQ((B - B.transpose()).cwiseAbs().maxCoeff(), 0.0);
    Eigen::LLT<Mat> llt(B);
    EXPECT_EQ(llt.info(), Eigen::Success);
  }
}

TEST_P(DynamicsProperties, CrbaEqualsRneaColumns) {
  for (int trial = 0; trial < 50; ++trial) {
    const Vec q = random_q();
    const Mat B = crba(model, data, q);
    const Vec g = gravity(model, data, q);
    for (int j = 0; j < n; ++j) {
      const Vec col = rnea(model, data, q, Vec::Zero(n), Vec::Unit(n, j)) - g;
      EXPECT_LE(test::rel_error(col, Vec(B.col(j))), 1e-10) << "column " << j;
    }
  }
}

TEST_P(DynamicsProperties, BdotMinusTwoCIsSkewAndCMatchesRnea) {
  for (int trial = 0; trial < 30; ++trial) {
    const Vec q = random_q();
    const Vec v = random_v();
    Mat derivs[kMaxJoints];
    for (int k = 0; k < n; ++k) derivs[k] = dB(q, k);
    Mat Bdot = Mat::Zero(n, n), C = Mat::Zero(n, n);
    for (int k = 0; k < n; ++k) Bdot += derivs[k] * v[k];
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k)
          C(i, j) += 0.5 * (derivs[k](i, j) + derivs[j](i, k) - derivs[i](j, k)) * v[k];
    const Mat N = Bdot - 2 * C;
    const double scale = Bdot.cwiseAbs().maxCoeff() + C.cwiseAbs().maxCoeff();
    EXPECT_LE((N + N.transpose()).cwiseAbs().maxCoeff() / scale, 1e-8);
    const Vec cv = bias(model, data, q, v) - gravity(model, data, q);
    EXPECT_LE(test::rel_error(Vec(C * v), cv), 1e-7);
  }
}

TEST_P(DynamicsProperties, GravityIsGradientOfPotential) {
  for (int trial = 0; trial < 50; ++trial) {
    const Vec q = random_q();
    const Vec g = gravity(model, data, q);
    Vec grad(n);
    const double eps = 1e-6;
    for (int k = 0; k < n; ++k) {
      Vec qp = q, qm = q;
      qp[k] += eps;
      qm[k] -= eps;
      grad[k] = (potential_energy(model, data, qp) - potential_energy(model, data, qm)) / (2 * eps);
    }
    EXPECT_LE(test::rel_error(grad, g), 1e-7) << "q = " << q.transpose();
  }
}

TEST_P(DynamicsProperties, ForwardThenInverseRoundTrip) {
  for (int trial = 0; trial < 100; ++trial) {
    const Vec q = random_q();
    const Vec v = random_v();
    Vec u(n);
    for (int i = 0; i < n; ++i) {
      const double lim = std::min(model.joint(i).limits.effort, 100.0);
      u[i] = rng.uniform(-lim, lim);
    }
    ASSERT_EQ(forward_dynamics(model, data, q, v, u), Status::kOk);
    const Vec qdd = data.qdd;
    const Vec back = rnea(model, data, q, v, qdd) + friction_torque(model, data, v);
    EXPECT_LE(test::rel_error(back, u), 1e-9);
  }
}

TEST_P(DynamicsProperties, KineticEnergyIsHalfVBV) {
  const Vec q = random_q();
  const Vec v = random_v();
  const Mat B = crba(model, data, q);
  EXPECT_NEAR(kinetic_energy(model, data, q, v), 0.5 * v.dot(B * v),
              1e-12 * v.squaredNorm() * B.norm());
  EXPECT_GT(kinetic_energy(model, data, q, v), 0.0);
}

INSTANTIATE_TEST_SUITE_P(ShippedRobots, DynamicsProperties,
                         ::testing::Values("smart3s2_planar.urdf", "panda.urdf", "ur5e.urdf"),
                         test::FileStemName{});

TEST(Friction, ViscousCoulombStribeckAndSmoothing) {
  JointFriction f;
  f.viscous = 2.0;
  f.coulomb = 3.0;
  EXPECT_DOUBLE_EQ(friction_torque(f, 0.5), 2.0 * 0.5 + 3.0);
  EXPECT_DOUBLE_EQ(friction_torque(f, -0.5), -2.0 * 0.5 - 3.0);
  EXPECT_DOUBLE_EQ(friction_torque(f, 0.0), 0.0);
  f.sign_smoothing = 0.1;
  EXPECT_NEAR(friction_torque(f, 0.1), 0.2 + 3.0 * std::tanh(1.0), 1e-15);
  f.sign_smoothing = 0.0;
  f.stribeck_static = 5.0;
  f.stribeck_velocity = 0.2;
  // just above zero the breakaway torque, far away the Coulomb level
  EXPECT_NEAR(friction_torque(f, 1e-9), 5.0, 1e-6);
  EXPECT_NEAR(friction_torque(f, 2.0), 4.0 + 3.0 + 2.0 * std::exp(-100.0), 1e-12);
}

// The smoothed sign is computed from one exp, not std::tanh: it must agree with
// tanh everywhere, including at the far tails (no inf/inf) and at 0.
TEST(Friction, SmoothedSignIsTanhEverywhere) {
  JointFriction f;
  f.coulomb = 1.0;
  f.sign_smoothing = 1.0;
  for (double x : {0.0, 1e-300, -1e-12, 1e-6, 0.3, -0.7, 1.0, 5.0, -19.99, 20.0, 20.01, -25.0,
                   400.0, -1e300}) {
    EXPECT_NEAR(friction_torque(f, x), std::tanh(x), 3e-16) << "x = " << x;
    EXPECT_EQ(std::signbit(friction_torque(f, x)), std::signbit(std::tanh(x))) << "x = " << x;
  }
  Rng rng{test::test_seed()};
  for (int i = 0; i < 100000; ++i) {
    const double x = rng.uniform(-30.0, 30.0);
    ASSERT_NEAR(friction_torque(f, x), std::tanh(x), 3e-16) << "x = " << x;
  }
}

}  // namespace
}  // namespace splitloop::dynamics

namespace splitloop::dynamics {
namespace {

// The planar kernels against the general ones on the same planar robot.
TEST(PlanarKernels, AgreeWithTheGeneralAlgorithms) {
  const ModelSpec spec = load_urdf_spec(test::robot_path("smart3s2_planar.urdf"));
  const Model planar(spec);
  ModelOptions general_only;
  general_only.planar_kernels = false;
  const Model general(spec, general_only);
  ASSERT_TRUE(planar.planar());
  ASSERT_FALSE(general.planar());
  EXPECT_FALSE(load_urdf(test::robot_path("panda.urdf")).planar());
  Data dp(planar), dg(general);
  Rng rng(test::test_seed());
  for (int trial = 0; trial < 200; ++trial) {
    const Vec q = test::random_vec(rng, 3, -M_PI, M_PI), v = test::random_vec(rng, 3, -3, 3),
              a = test::random_vec(rng, 3, -10, 10);
    EXPECT_LE(test::rel_error(rnea(planar, dp, q, v, a), rnea(general, dg, q, v, a)), 1e-12);
    EXPECT_LE(test::rel_error(bias(planar, dp, q, v), bias(general, dg, q, v)), 1e-12);
    EXPECT_LE(test::rel_error(gravity(planar, dp, q), gravity(general, dg, q)), 1e-12);
    EXPECT_LE(test::rel_error(crba(planar, dp, q), crba(general, dg, q)), 1e-12);
    EXPECT_LE(
        test::rel_error(inertia_product(planar, dp, q, a), inertia_product(general, dg, q, a)),
        1e-12);
    ASSERT_EQ(forward_dynamics(planar, dp, q, v, a), Status::kOk);
    ASSERT_EQ(forward_dynamics(general, dg, q, v, a), Status::kOk);
    EXPECT_LE(test::rel_error(dp.qdd, dg.qdd), 1e-10);
  }
}

TEST(PlanarKernels, TiltedBaseAndOffsetsAlongTheAxis) {
  // a planar arm on a tilted base, with offsets along its axes and products
  // of inertia out of the plane: still planar, still exact
  ModelSpec spec = load_urdf_spec(test::robot_path("smart3s2_planar.urdf"));
  spec.joints[0].origin_rotation =
      Eigen::AngleAxisd(0.3, Vec3(1, 2, 0.5).normalized()).toRotationMatrix();
  spec.joints[1].origin_translation += Vec3(0, 0.07, 0);  // along the y axes
  spec.joints[2].inertial.inertia(0, 1) = spec.joints[2].inertial.inertia(1, 0) = 0.01;
  spec.joints[2].inertial.com += Vec3(0.0, 0.02, 0.01);
  const Model planar(spec);
  ModelOptions general_only;
  general_only.planar_kernels = false;
  const Model general(spec, general_only);
  ASSERT_TRUE(planar.planar());
  Data dp(planar), dg(general);
  Rng rng(test::test_seed());
  for (int trial = 0; trial < 100; ++trial) {
    const Vec q = test::random_vec(rng, 3, -M_PI, M_PI), v = test::random_vec(rng, 3, -3, 3),
              a = test::random_vec(rng, 3, -10, 10);
    EXPECT_LE(test::rel_error(rnea(planar, dp, q, v, a), rnea(general, dg, q, v, a)), 1e-12);
    EXPECT_LE(test::rel_error(crba(planar, dp, q), crba(general, dg, q)), 1e-12);
  }
}

}  // namespace
}  // namespace splitloop::dynamics
