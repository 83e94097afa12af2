#include "splitloop/dynamics/algorithms.hpp"

#include <cassert>
#include <cmath>

#include "spatial.hpp"

namespace splitloop::dynamics {
namespace {

// All loops below work on the canonical joints (axis +z, see CanonicalJoint):
// the motion subspace S is e_z (angular for revolute, linear for prismatic).

/// Fills data.rot / data.trans, the pose of each joint frame in its parent, at q.
void joint_transforms(const Model& model, Data& data, const Vec& q) noexcept {
  const int n = model.nv();
  for (int i = 0; i < n; ++i) {
    const CanonicalJoint& j = model.canonical(i);
    if (!j.prismatic) {
      double s, c;
      ::sincos(q[i], &s, &c);
      // R0 * Rz(q): only the first two columns mix
      data.rot[i].col(0).noalias() = c * j.rotation.col(0) + s * j.rotation.col(1);
      data.rot[i].col(1).noalias() = c * j.rotation.col(1) - s * j.rotation.col(0);
      data.rot[i].col(2) = j.rotation.col(2);
      data.trans[i] = j.translation;
    } else {
      data.rot[i] = j.rotation;
      data.trans[i].noalias() = j.translation + j.rotation.col(2) * q[i];
    }
  }
}

/// x + e_z * s
inline void add_z(Vec3& x, double s) noexcept { x.z() += s; }
/// x += w x (e_z s) = s (w_y, -w_x, 0)
inline void add_cross_z(Vec3& x, const Vec3& w, double s) noexcept {
  x.x() += s * w.y();
  x.y() -= s * w.x();
}

/// Recursive Newton-Euler over precomputed transforms. kVel / kAcc drop the
/// velocity / acceleration terms at compile time (bias and gravity use them).
template <bool kVel, bool kAcc>
void rnea_pass(const Model& model, Data& d, const Vec& qd, const Vec& qdd, Vec& out) noexcept {
  const int n = model.nv();
  const Vec3 base_acc = -model.gravity();  // gravity as a fictitious base acceleration
  for (int i = 0; i < n; ++i) {
    const CanonicalJoint& j = model.canonical(i);
    const Mat3& R = d.rot[i];
    const Vec3& p = d.trans[i];
    Vec3& w = d.w[i];
    Vec3& v = d.v[i];
    Vec3& dw = d.dw[i];
    Vec3& dv = d.dv[i];
    if (i == 0) {
      w.setZero();
      v.setZero();
      dw.setZero();
      dv.noalias() = R.transpose() * base_acc;
    } else {
      if constexpr (kVel) {
        w.noalias() = R.transpose() * d.w[i - 1];
        v.noalias() = R.transpose() * (d.v[i - 1] + d.w[i - 1].cross(p));
      }
      dw.noalias() = R.transpose() * d.dw[i - 1];
      dv.noalias() = R.transpose() * (d.dv[i - 1] + d.dw[i - 1].cross(p));
    }
    if constexpr (kVel) {
      if (!j.prismatic) {
        add_z(w, qd[i]);
        add_cross_z(dw, w, qd[i]);
        add_cross_z(dv, v, qd[i]);
      } else {
        add_z(v, qd[i]);
        add_cross_z(dv, w, qd[i]);
      }
    }
    if constexpr (kAcc) add_z(j.prismatic ? dv : dw, qdd[i]);
    // f = I a + v x* (I v)
    const SpatialInertia& I = j.body;
    d.fn[i].noalias() = I.I * dw + I.h.cross(dv);
    d.ff[i].noalias() = I.m * dv - I.h.cross(dw);
    if constexpr (kVel) {
      const Vec3 nv = I.I * w + I.h.cross(v);
      const Vec3 fv = I.m * v - I.h.cross(w);
      d.fn[i] += w.cross(nv) + v.cross(fv);
      d.ff[i] += w.cross(fv);
    }
  }
  for (int i = n - 1; i >= 0; --i) {
    out[i] = model.canonical(i).prismatic ? d.ff[i].z() : d.fn[i].z();
    if (i > 0) {
      const Vec3 f = d.rot[i] * d.ff[i];
      d.fn[i - 1].noalias() += d.rot[i] * d.fn[i] + d.trans[i].cross(f);
      d.ff[i - 1] += f;
    }
  }
}

/// Composite-rigid-body algorithm over precomputed transforms.
void crba_pass(const Model& model, Data& d) noexcept {
  const int n = model.nv();
  for (int i = 0; i < n; ++i) d.composite[i] = model.canonical(i).body;
  for (int i = n - 1; i > 0; --i)
    spatial::add(d.composite[i - 1], spatial::to_parent(d.composite[i], d.rot[i], d.trans[i]));
  for (int i = 0; i < n; ++i) {
    const SpatialInertia& Ic = d.composite[i];
    // F = Ic S_i, a force in frame i.
    Vec3 fn, ff;
    if (!model.canonical(i).prismatic) {
      fn = Ic.I.col(2);
      ff = Vec3(-Ic.h.y(), Ic.h.x(), 0.0);  // -h x e_z
    } else {
      fn = Vec3(Ic.h.y(), -Ic.h.x(), 0.0);  // h x e_z
      ff = Vec3(0.0, 0.0, Ic.m);
    }
    d.B(i, i) = model.canonical(i).prismatic ? ff.z() : fn.z();
    for (int k = i; k > 0; --k) {
      // carry F from frame k to frame k-1
      const Vec3 f = d.rot[k] * ff;
      fn = d.rot[k] * fn + d.trans[k].cross(f);
      ff = f;
      const double b = model.canonical(k - 1).prismatic ? ff.z() : fn.z();
      d.B(i, k - 1) = b;
      d.B(k - 1, i) = b;
    }
  }
}

/// In-place Cholesky B = L L^T; false if B is not positive definite.
bool cholesky(const Mat& B, Mat& L, int n) noexcept {
  for (int j = 0; j < n; ++j) {
    double diag = B(j, j);
    for (int k = 0; k < j; ++k) diag -= L(j, k) * L(j, k);
    if (!(diag > 0.0)) return false;
    const double ljj = std::sqrt(diag);
    L(j, j) = ljj;
    const double inv = 1.0 / ljj;
    for (int i = j + 1; i < n; ++i) {
      double x = B(i, j);
      for (int k = 0; k < j; ++k) x -= L(i, k) * L(j, k);
      L(i, j) = x * inv;
      L(j, i) = 0.0;
    }
  }
  return true;
}

/// Solves L L^T x = b in place (b becomes x).
void cholesky_solve(const Mat& L, Vec& b, int n) noexcept {
  for (int i = 0; i < n; ++i) {
    double x = b[i];
    for (int k = 0; k < i; ++k) x -= L(i, k) * b[k];
    b[i] = x / L(i, i);
  }
  for (int i = n - 1; i >= 0; --i) {
    double x = b[i];
    for (int k = i + 1; k < n; ++k) x -= L(k, i) * b[k];
    b[i] = x / L(i, i);
  }
}

}  // namespace

const Vec& rnea(const Model& model, Data& data, const Vec& q, const Vec& v,
                const Vec& a) noexcept {
  assert(q.size() == model.nv() && v.size() == model.nv() && a.size() == model.nv());
  joint_transforms(model, data, q);
  rnea_pass<true, true>(model, data, v, a, data.tau);
  return data.tau;
}

const Vec& bias(const Model& model, Data& data, const Vec& q, const Vec& v) noexcept {
  assert(q.size() == model.nv() && v.size() == model.nv());
  joint_transforms(model, data, q);
  rnea_pass<true, false>(model, data, v, v, data.n);
  return data.n;
}

const Vec& gravity(const Model& model, Data& data, const Vec& q) noexcept {
  assert(q.size() == model.nv());
  joint_transforms(model, data, q);
  rnea_pass<false, false>(model, data, q, q, data.g);
  return data.g;
}

const Mat& crba(const Model& model, Data& data, const Vec& q) noexcept {
  assert(q.size() == model.nv());
  joint_transforms(model, data, q);
  crba_pass(model, data);
  return data.B;
}

double friction_torque(const JointFriction& f, double v) noexcept {
  const double sgn =
      f.sign_smoothing > 0.0 ? std::tanh(v / f.sign_smoothing) : (v > 0.0) - (v < 0.0);
  double coulomb = f.coulomb;
  if (f.stribeck_velocity > 0.0) {
    const double r = v / f.stribeck_velocity;
    coulomb += (f.stribeck_static - f.coulomb) * std::exp(-r * r);
  }
  return f.viscous * v + coulomb * sgn;
}

const Vec& friction_torque(const Model& model, Data& data, const Vec& v) noexcept {
  for (int i = 0; i < model.nv(); ++i) data.friction[i] = friction_torque(model.joint(i).friction, v[i]);
  return data.friction;
}

Status forward_dynamics(const Model& model, Data& data, const Vec& q, const Vec& v,
                        const Vec& u) noexcept {
  const int n = model.nv();
  assert(q.size() == n && v.size() == n && u.size() == n);
  joint_transforms(model, data, q);
  crba_pass(model, data);
  rnea_pass<true, false>(model, data, v, v, data.n);
  friction_torque(model, data, v);
  data.rhs = u - data.n - data.friction;
  if (!cholesky(data.B, data.L, n)) return Status::kNotPositive;
  cholesky_solve(data.L, data.rhs, n);
  data.qdd = data.rhs;
  return all_finite(data.qdd) ? Status::kOk : Status::kNotFinite;
}

void forward_kinematics(const Model& model, Data& data, const Vec& q) noexcept {
  joint_transforms(model, data, q);
  for (int i = 0; i < model.nv(); ++i) {
    if (i == 0) {
      data.world_rot[0] = data.rot[0];
      data.world_pos[0] = data.trans[0];
    } else {
      data.world_pos[i].noalias() = data.world_pos[i - 1] + data.world_rot[i - 1] * data.trans[i];
      data.world_rot[i].noalias() = data.world_rot[i - 1] * data.rot[i];
    }
  }
}

double kinetic_energy(const Model& model, Data& data, const Vec& q, const Vec& v) noexcept {
  crba(model, data, q);
  return 0.5 * v.dot(data.B * v);
}

double potential_energy(const Model& model, Data& data, const Vec& q) noexcept {
  forward_kinematics(model, data, q);
  double u = 0.0;
  for (int i = 0; i < model.nv(); ++i) {
    const SpatialInertia& b = model.canonical(i).body;  // h = m c, canonical axes
    u -= model.gravity().dot(b.m * data.world_pos[i] + data.world_rot[i] * b.h);
  }
  return u;
}

}  // namespace splitloop::dynamics
