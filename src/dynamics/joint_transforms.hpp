#pragma once
// The steps the recursive algorithms share (algorithms.cpp, regressor.cpp):
// per-joint transforms, carrying motion out along the chain, a body's
// force, carrying forces back. Internal to the dynamics module.

#include <cmath>

#include "spatial.hpp"
#include "splitloop/dynamics/data.hpp"
#include "splitloop/dynamics/model.hpp"

namespace splitloop::dynamics {

/// Fills data.cos_q, sin_q and trans: the pose of each joint frame in its parent, at q.
inline void joint_transforms(const Model& model, Data& data, const Vec& q) noexcept {
  const int n = model.nv();
  for (int i = 0; i < n; ++i) {
    const CanonicalJoint& j = model.canonical(i);
    if (!j.prismatic) {
      ::sincos(q[i], &data.sin_q[i], &data.cos_q[i]);
      data.trans[i] = j.translation;
    } else {
      data.cos_q[i] = 1.0;
      data.sin_q[i] = 0.0;
      data.trans[i].noalias() = j.translation + j.rotation.matrix.col(2) * q[i];
    }
  }
}

/// The rotation of joint i (child -> parent) at the q of the last joint_transforms.
inline spatial::JointRotation rotation(const Model& model, const Data& d, int i) noexcept {
  return {model.canonical(i).rotation, d.cos_q[i], d.sin_q[i]};
}

/// A body's spatial velocity (w, v) and acceleration (dw, dv) in its canonical frame.
struct Motion {
  spatial::V3 w, v, dw, dv;
};

/// Carries the parent's motion into joint i's frame and adds the joint's own
/// (S = e_z) with its velocity-product terms. kVel / kAcc drop the velocity /
/// acceleration terms at compile time.
template <bool kVel, bool kAcc>
inline void motion_step(const Model& model, const Data& d, int i, double qd, double qdd,
                        Motion& m) noexcept {
  using spatial::V3;
  const CanonicalJoint& j = model.canonical(i);
  const spatial::JointRotation R = rotation(model, d, i);
  if (i == 0) {
    m.dv = R.transpose_times(m.dv);
  } else {
    const V3 p(d.trans[i]);
    if constexpr (kVel) {
      m.v = R.transpose_times(m.v + cross(m.w, p));
      m.w = R.transpose_times(m.w);
    }
    m.dv = R.transpose_times(m.dv + cross(m.dw, p));
    m.dw = R.transpose_times(m.dw);
  }
  if constexpr (kVel) {
    if (!j.prismatic) {
      m.w.z += qd;
      m.dw.x += qd * m.w.y;
      m.dw.y -= qd * m.w.x;
      m.dv.x += qd * m.v.y;
      m.dv.y -= qd * m.v.x;
    } else {
      m.v.z += qd;
      m.dv.x += qd * m.w.y;
      m.dv.y -= qd * m.w.x;
    }
  }
  if constexpr (kAcc) {
    if (j.prismatic)
      m.dv.z += qdd;
    else
      m.dw.z += qdd;
  }
}

/// The force (moment fn about the origin, force ff) of a body with mass m,
/// first moment h and rotational inertia I about the origin moving as `mo`:
/// f = I a + v x* (I v).
template <bool kVel>
inline void body_force(double m, const spatial::V3& h, const Mat3& I, const Motion& mo,
                       spatial::V3& fn, spatial::V3& ff) noexcept {
  using spatial::V3;
  fn = spatial::mul(I, mo.dw) + cross(h, mo.dv);
  ff = m * mo.dv - cross(h, mo.dw);
  if constexpr (kVel) {
    const V3 nv = spatial::mul(I, mo.w) + cross(h, mo.v);
    const V3 fv = m * mo.v - cross(h, mo.w);
    fn = fn + cross(mo.w, nv) + cross(mo.v, fv);
    ff = ff + cross(mo.w, fv);
  }
}

/// Joint i's torque from the force on its frame: S' f.
inline double joint_torque(const Model& model, int i, const spatial::V3& fn,
                           const spatial::V3& ff) noexcept {
  return model.canonical(i).prismatic ? ff.z : fn.z;
}

/// Carries a force in frame i (i > 0) into its parent's frame.
inline void force_to_parent(const Model& model, const Data& d, int i, spatial::V3& fn,
                            spatial::V3& ff) noexcept {
  const spatial::JointRotation R = rotation(model, d, i);
  const spatial::V3 f = R * ff;
  fn = R * fn + cross(spatial::V3(d.trans[i]), f);
  ff = f;
}

}  // namespace splitloop::dynamics
