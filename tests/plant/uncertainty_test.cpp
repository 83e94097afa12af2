// The true plant differs from the identified model as the profile says.

#include "splitloop/plant/uncertainty.hpp"

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/regressor.hpp"
#include "splitloop/dynamics/urdf.hpp"

#include <Eigen/Eigenvalues>
#include "support/test_support.hpp"

namespace splitloop::plant {
namespace {

using ::testing::HasSubstr;

const dynamics::ModelSpec& identified() {
  static const dynamics::ModelSpec s =
      dynamics::load_urdf_spec(test::robot_path("smart3s2_planar.urdf"));
  return s;
}

TEST(Uncertainty, EmptyProfileOnlySmoothsTheSign) {
  const dynamics::ModelSpec t = perturb(identified(), {});
  for (std::size_t i = 0; i < t.joints.size(); ++i) {
    EXPECT_EQ(t.joints[i].inertial.mass, identified().joints[i].inertial.mass);
    EXPECT_EQ(t.joints[i].friction.coulomb, identified().joints[i].friction.coulomb);
    EXPECT_EQ(t.joints[i].friction.sign_smoothing, 0.01);
  }
}

TEST(Uncertainty, ScalesPerJointOrForAll) {
  UncertaintyProfile p;
  p.mass_pct = {10.0};
  p.coulomb_pct = {-50.0, 0.0, 20.0};
  p.inertia_pct = {5.0};
  p.com_pct = {-10.0};
  const dynamics::ModelSpec t = perturb(identified(), p);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& a = identified().joints[i];
    const auto& b = t.joints[i];
    EXPECT_DOUBLE_EQ(b.inertial.mass, a.inertial.mass * 1.1);
    EXPECT_DOUBLE_EQ(b.inertial.inertia(1, 1), a.inertial.inertia(1, 1) * 1.05);
    EXPECT_DOUBLE_EQ(b.inertial.com.z(), a.inertial.com.z() * 0.9);
  }
  EXPECT_DOUBLE_EQ(t.joints[0].friction.coulomb, identified().joints[0].friction.coulomb * 0.5);
  EXPECT_DOUBLE_EQ(t.joints[2].friction.coulomb, identified().joints[2].friction.coulomb * 1.2);
}

TEST(Uncertainty, RandomErrorsAreSeededAndBounded) {
  UncertaintyProfile p;
  p.random_pct = 10.0;
  p.seed = 3;
  const dynamics::ModelSpec a = perturb(identified(), p);
  const dynamics::ModelSpec b = perturb(identified(), p);
  p.seed = 4;
  const dynamics::ModelSpec c = perturb(identified(), p);
  bool differs = false;
  for (std::size_t i = 0; i < 3; ++i) {
    const double m0 = identified().joints[i].inertial.mass;
    EXPECT_EQ(a.joints[i].inertial.mass, b.joints[i].inertial.mass);
    EXPECT_LE(std::abs(a.joints[i].inertial.mass / m0 - 1.0), 0.1);
    differs |= a.joints[i].inertial.mass != c.joints[i].inertial.mass;
  }
  EXPECT_TRUE(differs);
}

TEST(Uncertainty, FrictionTheModelLacksIsAdded) {
  UncertaintyProfile p;
  p.viscous_pct = {10.0};
  p.viscous_add = {1.0, 2.0, 3.0};
  p.coulomb_add = {0.5};
  const dynamics::ModelSpec t = perturb(identified(), p);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& f0 = identified().joints[i].friction;
    EXPECT_DOUBLE_EQ(t.joints[i].friction.viscous, f0.viscous * 1.1 + static_cast<double>(i + 1));
    EXPECT_DOUBLE_EQ(t.joints[i].friction.coulomb, f0.coulomb + 0.5);
  }
}

TEST(Uncertainty, EveryInertialParameterDrawnWithinItsBoundAndPhysical) {
  const dynamics::ModelSpec panda = dynamics::load_urdf_spec(test::robot_path("panda.urdf"));
  UncertaintyProfile p;
  p.random_parameter_pct = 30.0;
  p.coulomb_add = {1.0};
  p.seed = 11;
  const dynamics::ModelSpec a = perturb(panda, p), b = perturb(panda, p);
  p.seed = 12;
  const dynamics::ModelSpec c = perturb(panda, p);
  std::size_t changed = 0, nonzero = 0;
  for (std::size_t i = 0; i < panda.joints.size(); ++i) {
    const auto p0 = dynamics::body_parameters(panda.joints[i].inertial);
    const auto pa = dynamics::body_parameters(a.joints[i].inertial);
    const auto pb = dynamics::body_parameters(b.joints[i].inertial);
    const auto pc = dynamics::body_parameters(c.joints[i].inertial);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(dynamics::pseudo_inertia(pa))
                  .eigenvalues()[0],
              0.0)
        << "body " << i << " is physical";
    for (std::size_t k = 0; k < p0.size(); ++k) {
      EXPECT_EQ(pa[k], pb[k]) << "seeded";
      // each parameter within +-30 % of its own value (to rounding of the conversions)
      EXPECT_LE(std::abs(pa[k] - p0[k]), 0.3 * std::abs(p0[k]) + 1e-12) << i << " " << k;
      if (p0[k] != 0.0) {
        ++nonzero;
        changed += pa[k] != p0[k];
      }
      EXPECT_NE(pa[k] == pc[k] && p0[k] != 0.0, true) << "another seed draws other values";
    }
    const double coulomb = panda.joints[i].friction.coulomb + 1.0;  // added, then drawn
    EXPECT_NEAR(a.joints[i].friction.coulomb, coulomb, 0.3 * coulomb + 1e-12);
  }
  EXPECT_EQ(changed, nonzero);
}

// A slender body (its pseudo-inertia nearly singular) is almost never
// physical when its ten parameters are drawn independently: each draw is
// moved toward the model's body until it is, so that every true arm of the
// box is physical and inside it (rejection found none in 1000 draws).
TEST(Uncertainty, ASlenderBodyIsDrawnPhysicalInsideTheBox) {
  dynamics::ModelSpec slender = identified();
  for (auto& j : slender.joints) {
    j.inertial.inertia = Mat3::Zero();
    j.inertial.inertia(0, 0) = j.inertial.inertia(1, 1) = 1e-6 * j.inertial.mass;
    j.inertial.inertia(2, 2) = 1e-9 * j.inertial.mass;
  }
  UncertaintyProfile p;
  p.random_parameter_pct = 6.0;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    p.seed = seed;
    const dynamics::ModelSpec t = perturb(slender, p);
    for (std::size_t i = 0; i < t.joints.size(); ++i) {
      const dynamics::BodyParameters a = dynamics::body_parameters(slender.joints[i].inertial);
      const dynamics::BodyParameters b = dynamics::body_parameters(t.joints[i].inertial);
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(dynamics::pseudo_inertia(b))
                    .eigenvalues()[0],
                0.0)
          << "seed " << seed << ", joint " << i + 1;
      for (std::size_t k = 0; k < a.size(); ++k)
        EXPECT_LE(std::abs(b[k] - a[k]), 0.06 * std::abs(a[k]) + 1e-15) << "parameter " << k;
    }
  }
}

TEST(Uncertainty, StribeckBreakaway) {
  UncertaintyProfile p;
  p.stribeck_ratio = 1.4;
  p.stribeck_velocity = {0.05};
  const dynamics::ModelSpec t = perturb(identified(), p);
  EXPECT_DOUBLE_EQ(t.joints[1].friction.stribeck_static, 1.4 * 14.705);
  EXPECT_DOUBLE_EQ(t.joints[1].friction.stribeck_velocity, 0.05);
}

TEST(Uncertainty, BadProfilesAreRefused) {
  UncertaintyProfile p;
  p.mass_pct = {1.0, 2.0};
  EXPECT_THROW(
      {
        try {
          perturb(identified(), p);
        } catch (const Error& e) {
          EXPECT_THAT(e.what(), HasSubstr("expected 1 or 3 values, found 2"));
          throw;
        }
      },
      Error);
  UncertaintyProfile q;
  q.mass_pct = {-150.0};
  EXPECT_THROW(perturb(identified(), q), Error);
  UncertaintyProfile r;
  r.stribeck_ratio = 0.5;
  EXPECT_THROW(perturb(identified(), r), Error);
}

}  // namespace
}  // namespace splitloop::plant
