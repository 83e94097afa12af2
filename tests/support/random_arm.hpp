#pragma once
// A random serial arm for tests that must hold on any robot, not only the
// shipped ones: random joint origins (arbitrary rotations), axes (coordinate
// axes and arbitrary directions), revolute and prismatic joints, and random
// physically consistent inertias (principal moments that satisfy the
// triangle inequality, turned by a random rotation).

#include <Eigen/Geometry>
#include <string>

#include "splitloop/core/random.hpp"
#include "splitloop/dynamics/model.hpp"

namespace splitloop::test {

inline Mat3 random_rotation(Rng& rng) {
  Eigen::Quaterniond q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
  q.normalize();
  return q.toRotationMatrix();
}

inline Vec3 random_unit(Rng& rng) {
  Vec3 a(rng.normal(), rng.normal(), rng.normal());
  return a.normalized();
}

/// An n-joint arm; every third joint prismatic when `prismatic` is set.
inline dynamics::ModelSpec random_arm(Rng& rng, int n, bool prismatic = true) {
  dynamics::ModelSpec spec;
  spec.name = "random_arm";
  spec.base_link = "base";
  for (int i = 0; i < n; ++i) {
    dynamics::JointSpec j;
    j.name = "joint" + std::to_string(i + 1);
    j.link = "link" + std::to_string(i + 1);
    j.type =
        prismatic && i % 3 == 2 ? dynamics::JointType::kPrismatic : dynamics::JointType::kRevolute;
    j.origin_rotation = i % 2 == 0 ? random_rotation(rng) : Mat3::Identity();
    j.origin_translation =
        Vec3(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(0, 0.4));
    j.axis = i % 2 == 1 ? random_unit(rng) : Vec3::UnitZ();
    dynamics::Inertial& in = j.inertial;
    in.mass = rng.uniform(0.5, 5.0);
    in.com = Vec3(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.2));
    const double a = rng.uniform(0.01, 0.1), b = rng.uniform(0.01, 0.1);
    const double c = rng.uniform(std::abs(a - b) + 0.002, a + b - 0.002);
    const Mat3 R = random_rotation(rng);
    in.inertia = R * Vec3(a, b, c).asDiagonal() * R.transpose();
    j.limits.lower = -2.5;
    j.limits.upper = 2.5;
    j.limits.velocity = 3.0;
    j.limits.effort = 200.0;
    j.friction.viscous = rng.uniform(0.0, 2.0);
    j.friction.coulomb = rng.uniform(0.0, 3.0);
    spec.joints.push_back(j);
  }
  return spec;
}

}  // namespace splitloop::test
