#pragma once
// Fixed-capacity linear algebra types shared by every module.
//
// Joint-space vectors and matrices have a run-time size n (the robot's joint
// count) but a compile-time capacity kMaxJoints, so they live inline and never
// touch the heap: resizing within capacity is free, exceeding it is a bug that
// Eigen asserts on in debug builds and that Model construction rules out.

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <cstdint>

namespace splitloop {

/// Most joints any model may have. Model construction rejects more.
inline constexpr int kMaxJoints = 12;

/// Joint-space vector, size n <= kMaxJoints, stored inline (no allocation).
using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxJoints, 1>;
/// Joint-space matrix, n x n with n <= kMaxJoints, stored inline.
using Mat =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxJoints, kMaxJoints>;

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// A vector of n zeros.
inline Vec zeros(int n) { return Vec::Zero(n); }

/// True when every entry is finite (no NaN, no Inf).
template <typename Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& x) noexcept {
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double v = x.derived().coeff(i);
    if (!(v - v == 0.0)) return false;  // NaN or Inf
  }
  return true;
}

}  // namespace splitloop
