#pragma once
// The dynamics written linearly in the robot's parameters (for identification):
//
//   tau = Y(q, v, a) pi,   pi = (pi_1, ..., pi_n, friction_1, ..., friction_n[, offsets])
//
// Per moving body i, 10 inertial parameters about its joint frame's origin,
// in its joint frame (the URDF link frame), in the order of the
// identification literature (Khalil & Dombre; Gautier):
//
//   pi_i = (XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M)
//
// where (XX ... ZZ) is the rotational inertia about the frame origin (not the
// centre of mass), (MX, MY, MZ) = M c the first moment. Per joint, then,
// viscous Fv and Coulomb Fc friction with the columns q' and sgn(q') (exact
// sign, 0 at rest), and optionally a constant torque offset. Y is built from
// the same recursions as rnea (tests: Y pi = rnea to rounding).

#include <Eigen/Core>
#include <array>

#include "splitloop/dynamics/data.hpp"
#include "splitloop/dynamics/model.hpp"

namespace splitloop::dynamics {

inline constexpr int kInertialParams = 10;  // per body
inline constexpr int kFrictionParams = 2;   // per joint: Fv, Fc

/// The columns of Y, and how the parameter vector is laid out.
struct ParameterLayout {
  int joints = 0;
  bool offset = false;  // a constant torque per joint (sensor or drive offset)
  int size() const noexcept {
    return joints * (kInertialParams + kFrictionParams + (offset ? 1 : 0));
  }
  int inertial(int body) const noexcept { return kInertialParams * body; }
  int viscous(int joint) const noexcept {
    return kInertialParams * joints + kFrictionParams * joint;
  }
  int coulomb(int joint) const noexcept { return viscous(joint) + 1; }
  int offset_of(int joint) const noexcept {
    return (kInertialParams + kFrictionParams) * joints + joint;
  }
};

using BodyParameters = std::array<double, kInertialParams>;

/// pi_i of an Inertial (mass, centre of mass, inertia about the centre of mass).
BodyParameters body_parameters(const Inertial& in) noexcept;
/// The inverse: mass, c = (MX, MY, MZ) / M, inertia about c. Requires M != 0.
Inertial inertial_of(const BodyParameters& p) noexcept;
/// The pseudo-inertia matrix J = [0.5 tr(I) 1 - I, h; h^T, M] (Wensing et al. 2017):
/// the parameters are those of a physical body iff J is positive definite
/// (positive mass, inertia about the centre of mass positive definite and
/// satisfying the triangle inequalities).
Eigen::Matrix4d pseudo_inertia(const BodyParameters& p) noexcept;

/// The model's own parameter vector (friction: its viscous and Coulomb
/// values; offsets 0). Sized layout.size().
Eigen::VectorXd model_parameters(const Model& model, const ParameterLayout& layout);

/// Writes Y(q, v, a), n rows x layout.size() columns, into the block of
/// `out` at (row, 0). `out` must have the room. Allocation-free; data is workspace.
void regressor(const Model& model, Data& data, const ParameterLayout& layout, const Vec& q,
               const Vec& v, const Vec& a, Eigen::Ref<Eigen::MatrixXd> out,
               Eigen::Index row = 0) noexcept;

}  // namespace splitloop::dynamics
