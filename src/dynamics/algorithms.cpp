#include "splitloop/dynamics/algorithms.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "joint_transforms.hpp"
#include "spatial.hpp"

namespace splitloop::dynamics {
namespace {

// All loops below work on the canonical joints (axis +z, see CanonicalJoint):
// the motion subspace S is e_z (angular for revolute, linear for prismatic).

/// Recursive Newton-Euler over precomputed transforms. kVel / kAcc drop the
/// velocity / acceleration terms at compile time (bias and gravity use them);
/// kGravity = false drops gravity (inertia_product). The arithmetic is on
/// plain 3-vectors (spatial::V3): for 3-element vectors Eigen's SSE2 packets
/// cost more in shuffles and spills than they save.
template <bool kVel, bool kAcc, bool kGravity = true>
void rnea_pass(const Model& model, Data& d, const Vec& qd, const Vec& qdd, Vec& out) noexcept {
  using spatial::V3;
  const int n = model.nv();
  Motion m{};
  if constexpr (kGravity) m.dv = -V3(model.gravity());  // gravity as a fictitious base acceleration
  for (int i = 0; i < n; ++i) {
    motion_step<kVel, kAcc>(model, d, i, kVel ? qd[i] : 0.0, kAcc ? qdd[i] : 0.0, m);
    const SpatialInertia& I = model.canonical(i).body;
    V3 fn, ff;
    body_force<kVel>(I.m, V3(I.h), I.I, m, fn, ff);
    fn.store(d.fn[i]);
    ff.store(d.ff[i]);
  }
  // accumulate the forces towards the base; tau_i = S' f_i
  V3 fn{}, ff{};
  for (int i = n - 1; i >= 0; --i) {
    fn = fn + V3(d.fn[i]);
    ff = ff + V3(d.ff[i]);
    out[i] = joint_torque(model, i, fn, ff);
    if (i > 0) force_to_parent(model, d, i, fn, ff);
  }
}

// ---------------------------------------------------------------- planar kernels
//
// For a planar chain (Model::planar(): every joint revolute about the common
// canonical z, every fixed rotation after joint 0's the identity) a spatial motion reduces to
// (w; vx, vy) and a force to (n; fx, fy): the other components never reach a
// joint torque (forces along z have no moment about z lines; moments about x
// and y are taken by the bearings). Joint rotation: Rz(q), the same in every
// frame. Spatial inertia: (m; hx, hy; Izz about the origin).

struct Rot2 {
  double c, s;
  // R x and R^T x for the 2-D part
  void apply(double x, double y, double& ox, double& oy) const noexcept {
    ox = c * x - s * y;
    oy = s * x + c * y;
  }
  void apply_t(double x, double y, double& ox, double& oy) const noexcept {
    ox = c * x + s * y;
    oy = -s * x + c * y;
  }
};

template <bool kVel, bool kAcc, bool kGravity>
void rnea_planar(const Model& model, Data& d, const Vec& qd, const Vec& qdd, Vec& out) noexcept {
  const int n = model.nv();
  double w = 0.0, vx = 0.0, vy = 0.0, dw = 0.0;
  // gravity as a base acceleration, in joint 0's canonical frame before its Rz
  double dvx = kGravity ? model.base_acceleration_canonical().x() : 0.0;
  double dvy = kGravity ? model.base_acceleration_canonical().y() : 0.0;
  for (int i = 0; i < n; ++i) {
    const Rot2 R{d.cos_q[i], d.sin_q[i]};
    const double px = d.trans[i].x(), py = d.trans[i].y();
    if constexpr (kVel) {
      // v' = R^T (v + w x p), w x p = w (-py, px)
      R.apply_t(vx - w * py, vy + w * px, vx, vy);
    }
    R.apply_t(dvx - dw * py, dvy + dw * px, dvx, dvy);
    if constexpr (kVel) {
      const double s = qd[i];
      w += s;
      // v x (e_z s) = s (vy, -vx); the angular part w x e_z is 0 in the plane
      dvx += s * vy;
      dvy -= s * vx;
    }
    if constexpr (kAcc) dw += qdd[i];
    const SpatialInertia& I = model.canonical(i).body;
    const double hx = I.h.x(), hy = I.h.y(), izz = I.I(2, 2), m = I.m;
    // f = I a: n = Izz dw + (h x dv)_z; f = m dv - h x (dw e_z) = m dv - dw (hy, -hx)
    double fn = izz * dw + hx * dvy - hy * dvx;
    double fx = m * dvx - dw * hy;
    double fy = m * dvy + dw * hx;
    if constexpr (kVel) {
      // I v, then v x* (I v): n += (v x f)_z, f += w x f
      const double nv = izz * w + hx * vy - hy * vx;
      const double fvx = m * vx - w * hy, fvy = m * vy + w * hx;
      (void)nv;  // w x n = 0 for two z moments
      fn += vx * fvy - vy * fvx;
      fx += -w * fvy;
      fy += w * fvx;
    }
    d.fn[i].z() = fn;
    d.ff[i].x() = fx;
    d.ff[i].y() = fy;
  }
  double fn = 0.0, fx = 0.0, fy = 0.0;
  for (int i = n - 1; i >= 0; --i) {
    fn += d.fn[i].z();
    fx += d.ff[i].x();
    fy += d.ff[i].y();
    out[i] = fn;
    if (i > 0) {
      // to the parent: f' = R f, n' = n + (p x f')_z
      double gx, gy;
      Rot2{d.cos_q[i], d.sin_q[i]}.apply(fx, fy, gx, gy);
      fn += d.trans[i].x() * gy - d.trans[i].y() * gx;
      fx = gx;
      fy = gy;
    }
  }
}

void crba_planar(const Model& model, Data& d) noexcept {
  const int n = model.nv();
  // composite (m, hx, hy, Izz), carried to each parent
  double m[kMaxJoints], hx[kMaxJoints], hy[kMaxJoints], izz[kMaxJoints];
  for (int i = 0; i < n; ++i) {
    const SpatialInertia& I = model.canonical(i).body;
    m[i] = I.m;
    hx[i] = I.h.x();
    hy[i] = I.h.y();
    izz[i] = I.I(2, 2);
  }
  for (int i = n - 1; i > 0; --i) {
    double bx, by;
    Rot2{d.cos_q[i], d.sin_q[i]}.apply(hx[i], hy[i], bx, by);
    const double px = d.trans[i].x(), py = d.trans[i].y();
    m[i - 1] += m[i];
    hx[i - 1] += bx + m[i] * px;
    hy[i - 1] += by + m[i] * py;
    izz[i - 1] += izz[i] + 2.0 * (px * bx + py * by) + m[i] * (px * px + py * py);
  }
  for (int i = 0; i < n; ++i) {
    // F = Ic S_i = (Izz; -hy, hx)
    double fn = izz[i], fx = -hy[i], fy = hx[i];
    d.B(i, i) = fn;
    for (int k = i; k > 0; --k) {
      double gx, gy;
      Rot2{d.cos_q[k], d.sin_q[k]}.apply(fx, fy, gx, gy);
      fn += d.trans[k].x() * gy - d.trans[k].y() * gx;
      fx = gx;
      fy = gy;
      d.B(i, k - 1) = fn;
      d.B(k - 1, i) = fn;
    }
  }
}

/// The RNEA variant for this model: planar kernels where they apply.
template <bool kVel, bool kAcc, bool kGravity = true>
void rnea_any(const Model& model, Data& d, const Vec& qd, const Vec& qdd, Vec& out) noexcept {
  if (model.planar())
    rnea_planar<kVel, kAcc, kGravity>(model, d, qd, qdd, out);
  else
    rnea_pass<kVel, kAcc, kGravity>(model, d, qd, qdd, out);
}

/// Composite-rigid-body algorithm over precomputed transforms.
void crba_pass(const Model& model, Data& d) noexcept {
  if (model.planar()) {
    crba_planar(model, d);
    return;
  }
  const int n = model.nv();
  for (int i = 0; i < n; ++i) d.composite[i] = model.canonical(i).body;
  for (int i = n - 1; i > 0; --i)
    spatial::add(d.composite[i - 1],
                 spatial::to_parent(d.composite[i], rotation(model, d, i), d.trans[i]));
  using spatial::V3;
  for (int i = 0; i < n; ++i) {
    const SpatialInertia& Ic = d.composite[i];
    const bool prismatic = model.canonical(i).prismatic;
    // F = Ic S_i, a force in frame i.
    V3 fn, ff;
    if (!prismatic) {
      fn = V3(Ic.I(0, 2), Ic.I(1, 2), Ic.I(2, 2));
      ff = V3(-Ic.h.y(), Ic.h.x(), 0.0);  // -h x e_z
    } else {
      fn = V3(Ic.h.y(), -Ic.h.x(), 0.0);  // h x e_z
      ff = V3(0.0, 0.0, Ic.m);
    }
    d.B(i, i) = prismatic ? ff.z : fn.z;
    for (int k = i; k > 0; --k) {
      // carry F from frame k to frame k-1
      const spatial::JointRotation R = rotation(model, d, k);
      const V3 f = R * ff;
      fn = R * fn + cross(V3(d.trans[k]), f);
      ff = f;
      const double b = model.canonical(k - 1).prismatic ? ff.z : fn.z;
      d.B(i, k - 1) = b;
      d.B(k - 1, i) = b;
    }
  }
}

/// Solves B x = b by an in-place Cholesky factorisation B = L L^T (L in the
/// lower triangle of `L`); false if B is not positive definite.
bool cholesky_solve(const Mat& B, Mat& L, const double* b, double* x, int n) noexcept {
  for (int j = 0; j < n; ++j) {
    double diag = B(j, j);
    for (int k = 0; k < j; ++k) diag -= L(j, k) * L(j, k);
    if (!(diag > 0.0)) return false;
    const double ljj = std::sqrt(diag);
    L(j, j) = ljj;
    const double inv = 1.0 / ljj;
    for (int i = j + 1; i < n; ++i) {
      double s = B(i, j);
      for (int k = 0; k < j; ++k) s -= L(i, k) * L(j, k);
      L(i, j) = s * inv;
    }
  }
  for (int i = 0; i < n; ++i) {  // L y = b
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= L(i, k) * x[k];
    x[i] = s / L(i, i);
  }
  for (int i = n - 1; i >= 0; --i) {  // L^T x = y
    double s = x[i];
    for (int k = i + 1; k < n; ++k) s -= L(k, i) * x[k];
    x[i] = s / L(i, i);
  }
  return true;
}

}  // namespace

const Vec& rnea(const Model& model, Data& data, const Vec& q, const Vec& v, const Vec& a) noexcept {
  assert(q.size() == model.nv() && v.size() == model.nv() && a.size() == model.nv());
  joint_transforms(model, data, q);
  rnea_any<true, true>(model, data, v, a, data.tau);
  return data.tau;
}

const Vec& inertia_product(const Model& model, Data& data, const Vec& q, const Vec& y) noexcept {
  assert(q.size() == model.nv() && y.size() == model.nv());
  joint_transforms(model, data, q);
  rnea_any<false, true, false>(model, data, y, y, data.By);
  return data.By;
}

const Vec& bias(const Model& model, Data& data, const Vec& q, const Vec& v) noexcept {
  assert(q.size() == model.nv() && v.size() == model.nv());
  joint_transforms(model, data, q);
  rnea_any<true, false>(model, data, v, v, data.n);
  return data.n;
}

const Vec& gravity(const Model& model, Data& data, const Vec& q) noexcept {
  assert(q.size() == model.nv());
  joint_transforms(model, data, q);
  rnea_any<false, false>(model, data, q, q, data.g);
  return data.g;
}

const Mat& crba(const Model& model, Data& data, const Vec& q) noexcept {
  assert(q.size() == model.nv());
  joint_transforms(model, data, q);
  crba_pass(model, data);
  return data.B;
}

/// tanh from one exp: cheaper than glibc's tanh (which goes through expm1)
/// in the plant's inner loop, where it made table2's simulations 6 % faster. Within 3e-16 of
/// std::tanh everywhere, measured over 1e7 random points; the relative error grows only as |x| ->
/// 0, where the Coulomb torque it scales vanishes. |x| > 20 is +-1 to double precision.
static double smooth_sign(double x) noexcept {
  if (x > 20.0) return 1.0;
  if (x < -20.0) return -1.0;
  const double e = std::exp(2.0 * x);
  return (e - 1.0) / (e + 1.0);
}

double coulomb_magnitude(const JointFriction& f, double v) noexcept {
  double coulomb = f.coulomb;
  if (f.stribeck_velocity > 0.0) {
    const double r = v / f.stribeck_velocity;
    if (r * r < 40.0)
      coulomb += (f.stribeck_static - f.coulomb) * std::exp(-r * r);  // else < 5e-18
  }
  return coulomb;
}

double friction_torque(const JointFriction& f, double v) noexcept {
  const double sgn =
      f.sign_smoothing > 0.0 ? smooth_sign(v / f.sign_smoothing) : (v > 0.0) - (v < 0.0);
  return f.viscous * v + coulomb_magnitude(f, v) * sgn;
}

double friction_slope(const JointFriction& f, double v) noexcept {
  double slope = f.viscous;
  const double magnitude = coulomb_magnitude(f, v);
  double sgn = (v > 0.0) - (v < 0.0);
  if (f.sign_smoothing > 0.0) {
    sgn = smooth_sign(v / f.sign_smoothing);
    slope += magnitude * (1.0 - sgn * sgn) / f.sign_smoothing;
  }
  if (f.stribeck_velocity > 0.0) {
    const double r = v / f.stribeck_velocity;
    if (r * r < 40.0)
      slope += sgn * (f.stribeck_static - f.coulomb) * std::exp(-r * r) * (-2.0 * r) /
               f.stribeck_velocity;
  }
  return slope;
}

const Vec& friction_torque(const Model& model, Data& data, const Vec& v) noexcept {
  for (int i = 0; i < model.nv(); ++i)
    data.friction[i] = friction_torque(model.joint(i).friction, v[i]);
  return data.friction;
}

Status forward_dynamics(const Model& model, Data& data, const Vec& q, const Vec& v,
                        const Vec& u) noexcept {
  const int n = model.nv();
  assert(q.size() == n && v.size() == n && u.size() == n);
  joint_transforms(model, data, q);
  crba_pass(model, data);
  rnea_any<true, false>(model, data, v, v, data.n);
  double rhs[kMaxJoints] = {};
  for (int i = 0; i < n; ++i) {
    data.friction[i] = friction_torque(model.joint(i).friction, v[i]);
    rhs[i] = u[i] - data.n[i] - data.friction[i];
  }
  data.qdd.resize(n);
  if (!cholesky_solve(data.B, data.L, rhs, data.qdd.data(), n)) return Status::kNotPositive;
  return all_finite(data.qdd) ? Status::kOk : Status::kNotFinite;
}

Status friction_implicit_step(const Model& model, Data& data, const Vec& q, const Vec& v,
                              const Vec& u, double h) noexcept {
  const int n = model.nv();
  assert(q.size() == n && v.size() == n && u.size() == n);
  joint_transforms(model, data, q);
  crba_pass(model, data);
  rnea_any<true, false>(model, data, v, v, data.n);
  double rhs[kMaxJoints] = {};
  for (int i = 0; i < n; ++i) {
    const JointFriction& f = model.joint(i).friction;
    data.friction[i] = friction_torque(f, v[i]);
    rhs[i] = h * (u[i] - data.n[i] - data.friction[i]);
    // a negative slope (past the Stribeck peak) is left explicit: it would
    // only weaken the diagonal it is meant to strengthen
    data.B(i, i) += h * std::max(0.0, friction_slope(f, v[i]));
  }
  data.qdd.resize(n);
  if (!cholesky_solve(data.B, data.L, rhs, data.qdd.data(), n)) return Status::kNotPositive;
  return all_finite(data.qdd) ? Status::kOk : Status::kNotFinite;
}

void forward_kinematics(const Model& model, Data& data, const Vec& q) noexcept {
  joint_transforms(model, data, q);
  for (int i = 0; i < model.nv(); ++i) {
    const Mat3 R = rotation(model, data, i).matrix();
    if (i == 0) {
      data.world_rot[0] = R;
      data.world_pos[0] = data.trans[0];
    } else {
      data.world_pos[i].noalias() = data.world_pos[i - 1] + data.world_rot[i - 1] * data.trans[i];
      data.world_rot[i].noalias() = data.world_rot[i - 1] * R;
    }
  }
}

double kinetic_energy(const Model& model, Data& data, const Vec& q, const Vec& v) noexcept {
  return 0.5 * v.dot(inertia_product(model, data, q, v));  // B v without forming B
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
