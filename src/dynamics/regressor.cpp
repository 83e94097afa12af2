#include "splitloop/dynamics/regressor.hpp"

#include "joint_transforms.hpp"
#include "spatial.hpp"

namespace splitloop::dynamics {
namespace {

using spatial::V3;

/// Indices of (XX, XY, XZ, YY, YZ, ZZ) in a symmetric 3x3 matrix.
constexpr int kRow[6] = {0, 0, 0, 1, 1, 2};
constexpr int kCol[6] = {0, 1, 2, 1, 2, 2};

V3 rotate(const Mat3& Q, const V3& x) noexcept { return spatial::mul(Q, x); }
V3 rotate_t(const Mat3& Q, const V3& x) noexcept { return spatial::mul_t(Q, x); }

}  // namespace

BodyParameters body_parameters(const Inertial& in) noexcept {
  const SpatialInertia s = spatial::body_inertia(in.mass, in.com, in.inertia);
  BodyParameters p{};
  for (int k = 0; k < 6; ++k) p[static_cast<std::size_t>(k)] = s.I(kRow[k], kCol[k]);
  p[6] = s.h.x();
  p[7] = s.h.y();
  p[8] = s.h.z();
  p[9] = s.m;
  return p;
}

namespace {
Mat3 origin_inertia(const BodyParameters& p) noexcept {
  Mat3 I;
  for (int k = 0; k < 6; ++k) {
    I(kRow[k], kCol[k]) = p[static_cast<std::size_t>(k)];
    I(kCol[k], kRow[k]) = p[static_cast<std::size_t>(k)];
  }
  return I;
}
}  // namespace

Inertial inertial_of(const BodyParameters& p) noexcept {
  Inertial in;
  in.mass = p[9];
  in.com = Vec3(p[6], p[7], p[8]) / p[9];
  const Vec3& c = in.com;
  in.inertia =
      origin_inertia(p) - in.mass * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());
  return in;
}

Eigen::Matrix4d pseudo_inertia(const BodyParameters& p) noexcept {
  const Mat3 I = origin_inertia(p);
  Eigen::Matrix4d J;
  J.topLeftCorner<3, 3>() = 0.5 * I.trace() * Mat3::Identity() - I;
  J.topRightCorner<3, 1>() = Vec3(p[6], p[7], p[8]);
  J.bottomLeftCorner<1, 3>() = Vec3(p[6], p[7], p[8]).transpose();
  J(3, 3) = p[9];
  return J;
}

Eigen::VectorXd model_parameters(const Model& model, const ParameterLayout& layout) {
  Eigen::VectorXd pi = Eigen::VectorXd::Zero(layout.size());
  for (int i = 0; i < model.nv(); ++i) {
    const BodyParameters b = body_parameters(model.joint(i).inertial);
    for (int k = 0; k < kInertialParams; ++k)
      pi[layout.inertial(i) + k] = b[static_cast<std::size_t>(k)];
    pi[layout.viscous(i)] = model.joint(i).friction.viscous;
    pi[layout.coulomb(i)] = model.joint(i).friction.coulomb;
  }
  return pi;
}

void regressor(const Model& model, Data& d, const ParameterLayout& layout, const Vec& q,
               const Vec& v, const Vec& a, Eigen::Ref<Eigen::MatrixXd> out,
               Eigen::Index row) noexcept {
  const int n = model.nv();
  out.block(row, 0, n, layout.size()).setZero();
  joint_transforms(model, d, q);

  // Forward pass (rnea's): each body's motion in its canonical frame.
  std::array<Motion, kMaxJoints> motion;
  Motion m{};
  m.dv = -V3(model.gravity());  // gravity as a fictitious base acceleration
  for (int i = 0; i < n; ++i) {
    motion_step<true, true>(model, d, i, v[i], a[i], m);
    motion[static_cast<std::size_t>(i)] = m;
  }

  // Per body and parameter: the force of that unit parameter, computed in
  // the spec's joint frame (where the parameters live), carried to every
  // joint at or below the body.
  for (int i = 0; i < n; ++i) {
    const Mat3& Q = model.canonical(i).axis_frame;  // canonical -> spec frame
    const Motion& c = motion[static_cast<std::size_t>(i)];
    const Motion spec{rotate(Q, c.w), rotate(Q, c.v), rotate(Q, c.dw), rotate(Q, c.dv)};
    for (int k = 0; k < kInertialParams; ++k) {
      double mass = 0.0;
      V3 h{};
      Mat3 I = Mat3::Zero();
      if (k < 6) {
        I(kRow[k], kCol[k]) = 1.0;
        I(kCol[k], kRow[k]) = 1.0;
      } else if (k == 6) {
        h.x = 1.0;
      } else if (k == 7) {
        h.y = 1.0;
      } else if (k == 8) {
        h.z = 1.0;
      } else {
        mass = 1.0;
      }
      V3 fn, ff;
      body_force<true>(mass, h, I, spec, fn, ff);
      fn = rotate_t(Q, fn);  // back to the canonical frame
      ff = rotate_t(Q, ff);
      const Eigen::Index col = layout.inertial(i) + k;
      for (int jnt = i; jnt >= 0; --jnt) {
        out(row + jnt, col) = joint_torque(model, jnt, fn, ff);
        if (jnt > 0) force_to_parent(model, d, jnt, fn, ff);
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    out(row + i, layout.viscous(i)) = v[i];
    out(row + i, layout.coulomb(i)) = (v[i] > 0.0) - (v[i] < 0.0);
    if (layout.offset) out(row + i, layout.offset_of(i)) = 1.0;
  }
}

}  // namespace splitloop::dynamics
