#pragma once
// Spatial-algebra helpers (Featherstone's notation, 3-vector pairs instead of
// 6-vectors). Motion vectors are (angular w, linear v at the frame origin);
// force vectors are (moment n about the origin, force f).

#include <cmath>

#include "splitloop/core/types.hpp"
#include "splitloop/dynamics/model.hpp"

namespace splitloop::dynamics::spatial {

inline Mat3 skew(const Vec3& v) noexcept {
  Mat3 s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

/// Spatial inertia about the frame origin of a body with mass m, centre of
/// mass c and rotational inertia Ic about c.
inline SpatialInertia body_inertia(double m, const Vec3& c, const Mat3& Ic) noexcept {
  SpatialInertia s;
  s.m = m;
  s.h = m * c;
  s.I = Ic + m * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());
  return s;
}

/// A rotation Q with Q e_z = a (a unit). Exact permutations for the
/// coordinate axes, so shipped models carry no rounding from it.
inline Mat3 frame_with_z_along(const Vec3& a) noexcept {
  const Vec3 x = Vec3::UnitX(), y = Vec3::UnitY(), z = Vec3::UnitZ();
  Mat3 q;
  if (a == z) {
    q.setIdentity();
  } else if (a == -z) {
    q << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  } else if (a == x || a == -x) {
    q.col(0) = y;
    q.col(1) = a == x ? z : Vec3(-z);
    q.col(2) = a;
  } else if (a == y || a == -y) {
    q.col(0) = z;
    q.col(1) = a == y ? x : Vec3(-x);
    q.col(2) = a;
  } else {
    q = Eigen::Quaterniond::FromTwoVectors(z, a).toRotationMatrix();
  }
  return q;
}

/// Expresses a child's spatial inertia in its parent frame, given the child
/// frame's rotation R (child -> parent) and origin p (in the parent frame).
/// With b = R h: I' = R I R^T - b p^T - p b^T - m p p^T + (2 p.b + m |p|^2) 1,
/// the expanded form of I - [p][b] - [b][p] - m [p]^2 (symmetric: 6 entries).
inline SpatialInertia to_parent(const SpatialInertia& in, const Mat3& R, const Vec3& p) noexcept {
  SpatialInertia out;
  out.m = in.m;
  const Vec3 b = R * in.h;
  const Mat3 RI = R * in.I;
  const double diag = 2.0 * p.dot(b) + in.m * p.squaredNorm();
  for (int r = 0; r < 3; ++r) {
    for (int c = r; c < 3; ++c) {
      double x = RI.row(r).dot(R.row(c)) - b[r] * p[c] - p[r] * b[c] - in.m * p[r] * p[c];
      if (r == c) x += diag;
      out.I(r, c) = x;
      out.I(c, r) = x;
    }
  }
  out.h = b + in.m * p;
  return out;
}

inline void add(SpatialInertia& acc, const SpatialInertia& x) noexcept {
  acc.m += x.m;
  acc.h += x.h;
  acc.I += x.I;
}

}  // namespace splitloop::dynamics::spatial
