#pragma once
// Mutable workspace for the dynamics algorithms. Sized once for a model; no
// algorithm allocates after construction. One Data per thread.

#include <array>

#include "splitloop/core/types.hpp"
#include "splitloop/dynamics/model.hpp"

namespace splitloop::dynamics {

struct Data {
  explicit Data(const Model& model);

  int nv = 0;  // the model's joint count

  // Per-joint kinematics (joint i relative to its parent), filled by every
  // algorithm: the joint rotation is R0 Rz(q), kept as (cos q, sin q).
  std::array<double, kMaxJoints> cos_q, sin_q;
  std::array<Vec3, kMaxJoints> trans;  // joint frame origin in the parent frame [m]

  // RNEA workspace: spatial velocity, acceleration and force per body (body frame).
  std::array<Vec3, kMaxJoints> w, v, dw, dv, fn, ff;
  // CRBA workspace: composite inertias.
  std::array<SpatialInertia, kMaxJoints> composite;
  // World poses from forward_kinematics, of the canonical joint frames (z
  // along each joint axis; see CanonicalJoint).
  std::array<Mat3, kMaxJoints> world_rot;
  std::array<Vec3, kMaxJoints> world_pos;

  // Results (each documented by the algorithm that writes it).
  Vec tau;       // rnea: inverse dynamics [N m]
  Vec By;        // inertia_product: B(q) y [N m]
  Vec g;         // gravity: g(q) [N m]
  Vec n;         // bias: C(q,v) v + g(q) [N m]
  Vec friction;  // friction_torque: [N m]
  Vec qdd;       // forward_dynamics: joint accelerations [rad/s^2]
  Mat B;         // crba: joint-space inertia matrix [kg m^2]
  Mat L;         // forward_dynamics: Cholesky factor of B (lower triangle)
};

}  // namespace splitloop::dynamics
