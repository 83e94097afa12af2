// The SMART3-S2 URDF against the identified closed forms of
// docs/robots/smart3s2.md (Calanca et al. 2011): B(q), g(q) and n(q, q') =
// C q' + g with C from B by the Christoffel symbols, at random states,
// relative error <= 1e-9.

#include <cmath>

#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "support/test_support.hpp"

namespace splitloop::dynamics {
namespace {

constexpr double g1 = 0.2973, g2 = 10.066, g3 = 87.9151, g4 = 57.0347, g5 = 9.2148, g6 = 0.3163;
constexpr double l1 = 0.65, l2 = 0.6576;

Mat3 closed_B(const Vec& q) {
  const double c2 = std::cos(q[1]), c3 = std::cos(q[2]), c23 = std::cos(q[1] + q[2]);
  Mat3 B;
  B(0, 0) = g3 + 2 * g5 * l1 * c2 + 2 * g6 * l2 * c3 + 2 * g6 * l1 * c23;
  B(0, 1) = g2 + g5 * l1 * c2 + 2 * g6 * l2 * c3 + g6 * l1 * c23;
  B(0, 2) = g1 + g6 * l2 * c3 + g6 * l1 * c23;
  B(1, 1) = g2 + 2 * g6 * l2 * c3;
  B(1, 2) = g1 + g6 * l2 * c3;
  B(2, 2) = g1;
  B(1, 0) = B(0, 1);
  B(2, 0) = B(0, 2);
  B(2, 1) = B(1, 2);
  return B;
}

/// dB/dq_k, differentiated by hand from closed_B.
Mat3 closed_dB(const Vec& q, int k) {
  const double s2 = std::sin(q[1]), s3 = std::sin(q[2]), s23 = std::sin(q[1] + q[2]);
  Mat3 d = Mat3::Zero();
  if (k == 1) {
    d(0, 0) = -2 * g5 * l1 * s2 - 2 * g6 * l1 * s23;
    d(0, 1) = -g5 * l1 * s2 - g6 * l1 * s23;
    d(0, 2) = -g6 * l1 * s23;
  } else if (k == 2) {
    d(0, 0) = -2 * g6 * l2 * s3 - 2 * g6 * l1 * s23;
    d(0, 1) = -2 * g6 * l2 * s3 - g6 * l1 * s23;
    d(0, 2) = -g6 * l2 * s3 - g6 * l1 * s23;
    d(1, 1) = -2 * g6 * l2 * s3;
    d(1, 2) = -g6 * l2 * s3;
  }
  d(1, 0) = d(0, 1);
  d(2, 0) = d(0, 2);
  d(2, 1) = d(1, 2);
  return d;
}

Vec3 closed_g(const Vec& q) {
  const double s1 = std::sin(q[0]), s12 = std::sin(q[0] + q[1]),
               s123 = std::sin(q[0] + q[1] + q[2]);
  return Vec3(g4 * s1 + 9.81 * g5 * s12 + 9.81 * g6 * s123, 9.81 * g5 * s12 + 9.81 * g6 * s123,
              9.81 * g6 * s123);
}

/// C(q, v) v with c_ijk = 1/2 (dB_ij/dq_k + dB_ik/dq_j - dB_jk/dq_i).
Vec3 closed_Cv(const Vec& q, const Vec& v) {
  Mat3 dB[3] = {closed_dB(q, 0), closed_dB(q, 1), closed_dB(q, 2)};
  Vec3 out = Vec3::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        out[i] += 0.5 * (dB[k](i, j) + dB[j](i, k) - dB[i](j, k)) * v[j] * v[k];
  return out;
}

class Smart3s2ClosedForm : public ::testing::Test {
 protected:
  Model model = load_urdf(test::robot_path("smart3s2_planar.urdf"));
  Data data{model};
  Rng rng{test::test_seed()};
};

TEST_F(Smart3s2ClosedForm, HasThreeRevoluteJointsWithIdentifiedFriction) {
  ASSERT_EQ(model.nv(), 3);
  const double Fv[3] = {190.479, 20.9745, 4.6565};
  const double Fd[3] = {66.343, 14.705, 8.2911};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(model.joint(i).type, JointType::kRevolute);
    EXPECT_DOUBLE_EQ(model.joint(i).friction.viscous, Fv[i]);
    EXPECT_DOUBLE_EQ(model.joint(i).friction.coulomb, Fd[i]);
  }
}

TEST_F(Smart3s2ClosedForm, InertiaMatrixMatches) {
  for (int trial = 0; trial < 200; ++trial) {
    const Vec q = test::random_vec(rng, 3, -M_PI, M_PI);
    const Mat B = crba(model, data, q);
    const Mat3 expected = closed_B(q);
    EXPECT_LE(test::rel_error(Mat3(B), expected), 1e-9) << "q = " << q.transpose();
  }
}

TEST_F(Smart3s2ClosedForm, GravityMatches) {
  for (int trial = 0; trial < 200; ++trial) {
    const Vec q = test::random_vec(rng, 3, -M_PI, M_PI);
    const Vec3 g = gravity(model, data, q);
    EXPECT_LE(test::rel_error(g, closed_g(q)), 1e-9) << "q = " << q.transpose();
  }
}

TEST_F(Smart3s2ClosedForm, HangingIsTheRestPosition) {
  // q = 0: no gravity torque; a small positive angle is pushed back.
  EXPECT_LE(gravity(model, data, Vec::Zero(3)).cwiseAbs().maxCoeff(), 1e-12);
  Vec q = Vec::Constant(3, 1e-3);
  EXPECT_GT(gravity(model, data, q)[0], 0.0);
}

TEST_F(Smart3s2ClosedForm, BiasMatchesChristoffelForm) {
  for (int trial = 0; trial < 200; ++trial) {
    const Vec q = test::random_vec(rng, 3, -M_PI, M_PI);
    const Vec v = test::random_vec(rng, 3, -3.0, 3.0);
    const Vec3 n = bias(model, data, q, v);
    const Vec3 expected = closed_Cv(q, v) + closed_g(q);
    EXPECT_LE(test::rel_error(n, expected), 1e-9)
        << "q = " << q.transpose() << ", v = " << v.transpose();
    // and the velocity part alone (gravity off), which g could otherwise mask
    const Vec3 cv = n - gravity(model, data, q);
    EXPECT_LE(test::rel_error(cv, closed_Cv(q, v), 1e-9), 1e-9);
  }
}

TEST_F(Smart3s2ClosedForm, InverseDynamicsMatches) {
  for (int trial = 0; trial < 200; ++trial) {
    const Vec q = test::random_vec(rng, 3, -M_PI, M_PI);
    const Vec v = test::random_vec(rng, 3, -3.0, 3.0);
    const Vec a = test::random_vec(rng, 3, -10.0, 10.0);
    const Vec3 tau = rnea(model, data, q, v, a);
    const Vec3 expected = closed_B(q) * Vec3(a) + closed_Cv(q, v) + closed_g(q);
    EXPECT_LE(test::rel_error(tau, expected), 1e-9);
  }
}

}  // namespace
}  // namespace splitloop::dynamics
