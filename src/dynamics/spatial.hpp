#pragma once
// Spatial-algebra helpers (Featherstone's notation, 3-vector pairs instead of
// 6-vectors). Motion vectors are (angular w, linear v at the frame origin);
// force vectors are (moment n about the origin, force f).

#include <cmath>

#include "splitloop/core/types.hpp"
#include "splitloop/dynamics/model.hpp"

namespace splitloop::dynamics::spatial {

/// A plain 3-vector for the innermost loops (see rnea_pass).
struct V3 {
  double x = 0.0, y = 0.0, z = 0.0;
  V3() = default;
  V3(double a, double b, double c) : x(a), y(b), z(c) {}
  explicit V3(const Vec3& e) : x(e.x()), y(e.y()), z(e.z()) {}
  void store(Vec3& e) const noexcept {
    e.x() = x;
    e.y() = y;
    e.z() = z;
  }
};
inline V3 operator+(const V3& a, const V3& b) noexcept { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(const V3& a, const V3& b) noexcept { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator-(const V3& a) noexcept { return {-a.x, -a.y, -a.z}; }
inline V3 operator*(double s, const V3& a) noexcept { return {s * a.x, s * a.y, s * a.z}; }
inline V3 cross(const V3& a, const V3& b) noexcept {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
/// R a, with R stored column-major (Eigen's layout).
inline V3 mul(const Mat3& R, const V3& a) noexcept {
  const double* r = R.data();
  return {r[0] * a.x + r[3] * a.y + r[6] * a.z, r[1] * a.x + r[4] * a.y + r[7] * a.z,
          r[2] * a.x + r[5] * a.y + r[8] * a.z};
}
/// R^T a.
inline V3 mul_t(const Mat3& R, const V3& a) noexcept {
  const double* r = R.data();
  return {r[0] * a.x + r[1] * a.y + r[2] * a.z, r[3] * a.x + r[4] * a.y + r[5] * a.z,
          r[6] * a.x + r[7] * a.y + r[8] * a.z};
}

/// R0 x for a fixed rotation (free when it is a signed permutation).
inline V3 apply(const FixedRotation& r, const V3& x) noexcept {
  if (r.is_identity) return x;
  if (r.is_permutation) {
    const double v[3] = {x.x, x.y, x.z};
    return {r.sign[0] * v[r.index[0]], r.sign[1] * v[r.index[1]], r.sign[2] * v[r.index[2]]};
  }
  return mul(r.matrix, x);
}
/// R0^T x.
inline V3 apply_t(const FixedRotation& r, const V3& x) noexcept {
  if (r.is_identity) return x;
  if (r.is_permutation) {
    double v[3];
    v[r.index[0]] = r.sign[0] * x.x;
    v[r.index[1]] = r.sign[1] * x.y;
    v[r.index[2]] = r.sign[2] * x.z;
    return {v[0], v[1], v[2]};
  }
  return mul_t(r.matrix, x);
}

/// A joint's rotation at q: R = R0 Rz(q), with (c, s) = (cos q, sin q).
struct JointRotation {
  const FixedRotation& r0;
  double c, s;
  /// R x = R0 (Rz x)
  V3 operator*(const V3& x) const noexcept {
    return apply(r0, V3(c * x.x - s * x.y, s * x.x + c * x.y, x.z));
  }
  /// R^T x = Rz^T (R0^T x)
  V3 transpose_times(const V3& x) const noexcept {
    const V3 y = apply_t(r0, x);
    return {c * y.x + s * y.y, -s * y.x + c * y.y, y.z};
  }
  /// The full matrix (forward kinematics).
  Mat3 matrix() const noexcept {
    Mat3 rz;
    rz << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
    return r0.matrix * rz;
  }
};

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
/// frame's rotation R = R0 Rz(q) (child -> parent) and origin p (in the
/// parent frame). With b = R h: I' = R I R^T - b p^T - p b^T - m p p^T +
/// (2 p.b + m |p|^2) 1, the expanded form of I - [p][b] - [b][p] - m [p]^2.
inline SpatialInertia to_parent(const SpatialInertia& in, const JointRotation& R,
                                const Vec3& p_) noexcept {
  // M = Rz I Rz^T (I symmetric)
  const double c = R.c, s = R.s;
  const Mat3& I = in.I;
  const double a = I(0, 0), b = I(0, 1), d = I(0, 2), e = I(1, 1), f = I(1, 2), g = I(2, 2);
  const double cc = c * c, ss = s * s, cs = c * s;
  double M[3][3];
  M[0][0] = cc * a - 2.0 * cs * b + ss * e;
  M[1][1] = ss * a + 2.0 * cs * b + cc * e;
  M[0][1] = M[1][0] = cs * (a - e) + (cc - ss) * b;
  M[0][2] = M[2][0] = c * d - s * f;
  M[1][2] = M[2][1] = s * d + c * f;
  M[2][2] = g;
  // R0 M R0^T
  double RIR[3][3];
  if (R.r0.is_identity) {
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) RIR[r][k] = M[r][k];
  } else if (R.r0.is_permutation) {
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k)
        RIR[r][k] = R.r0.sign[r] * R.r0.sign[k] * M[R.r0.index[r]][R.r0.index[k]];
  } else {
    const Mat3& Q = R.r0.matrix;
    double QM[3][3];
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k)
        QM[r][k] = Q(r, 0) * M[0][k] + Q(r, 1) * M[1][k] + Q(r, 2) * M[2][k];
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k)
        RIR[r][k] = QM[r][0] * Q(k, 0) + QM[r][1] * Q(k, 1) + QM[r][2] * Q(k, 2);
  }
  const V3 bv = R * V3(in.h);
  const double bb[3] = {bv.x, bv.y, bv.z};
  const double p[3] = {p_.x(), p_.y(), p_.z()};
  const double diag = 2.0 * (p[0] * bb[0] + p[1] * bb[1] + p[2] * bb[2]) +
                      in.m * (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
  SpatialInertia out;
  out.m = in.m;
  for (int r = 0; r < 3; ++r) {
    for (int k = r; k < 3; ++k) {
      double x = RIR[r][k] - bb[r] * p[k] - p[r] * bb[k] - in.m * p[r] * p[k];
      if (r == k) x += diag;
      out.I(r, k) = x;
      out.I(k, r) = x;
    }
  }
  out.h = Vec3(bb[0] + in.m * p[0], bb[1] + in.m * p[1], bb[2] + in.m * p[2]);
  return out;
}

inline void add(SpatialInertia& acc, const SpatialInertia& x) noexcept {
  acc.m += x.m;
  acc.h += x.h;
  acc.I += x.I;
}

}  // namespace splitloop::dynamics::spatial
