#pragma once
// Rigid-body algorithms for serial arms, as free functions over
// (const Model&, Data&, inputs). Each is allocation-free, noexcept, and writes
// its result into `data`, returning a reference to it (Pinocchio's style).
//
// Conventions: q [rad|m], v = q' [rad/s|m/s], a = q'' [rad/s^2|m/s^2], all of
// size model.nv(). Gravity acts as model.gravity() in the base frame. Callers
// pass vectors of the right size; sizes are checked by debug assertions only.

#include "splitloop/core/status.hpp"
#include "splitloop/dynamics/data.hpp"
#include "splitloop/dynamics/model.hpp"

namespace splitloop::dynamics {

/// Inverse dynamics tau = B(q) a + C(q,v) v + g(q) (no friction) by the
/// recursive Newton-Euler algorithm. Writes data.tau.
const Vec& rnea(const Model& model, Data& data, const Vec& q, const Vec& v, const Vec& a) noexcept;

/// Bias forces n(q,v) = C(q,v) v + g(q) (RNEA with a = 0). Writes data.n.
const Vec& bias(const Model& model, Data& data, const Vec& q, const Vec& v) noexcept;

/// Gravity torques g(q) (RNEA with v = a = 0). Writes data.g.
const Vec& gravity(const Model& model, Data& data, const Vec& q) noexcept;

/// Joint-space inertia matrix B(q) by the composite-rigid-body algorithm.
/// Writes data.B (full, symmetric).
const Mat& crba(const Model& model, Data& data, const Vec& q) noexcept;

/// B(q) y without forming B: RNEA with no gravity and no velocity, O(n).
/// Writes data.By.
const Vec& inertia_product(const Model& model, Data& data, const Vec& q, const Vec& y) noexcept;

/// Friction torques of the model's joints at velocity v. Writes data.friction.
const Vec& friction_torque(const Model& model, Data& data, const Vec& v) noexcept;

/// Friction of one joint (see JointFriction).
double friction_torque(const JointFriction& f, double v) noexcept;

/// The Coulomb part's magnitude at v, Stribeck peak included:
/// friction_torque = viscous v + coulomb_magnitude(f, v) sgn(v).
double coulomb_magnitude(const JointFriction& f, double v) noexcept;

/// d friction_torque / dv of one joint at v: Fv, plus Fd / v_eps at rest for
/// a smoothed sign (what makes the dynamics stiff), minus the Stribeck peak's
/// decay (negative just past breakaway).
double friction_slope(const JointFriction& f, double v) noexcept;

/// Forward dynamics q'' = B(q)^-1 (u - n(q,v) - friction(v)) by CRBA + RNEA and
/// a Cholesky factorisation of B. Writes data.qdd (and data.B, data.L,
/// data.n, data.friction). Returns kNotPositive if B is not positive
/// definite, kNotFinite if the result is not finite.
Status forward_dynamics(const Model& model, Data& data, const Vec& q, const Vec& v,
                        const Vec& u) noexcept;

/// The velocity change of one linearly implicit step of length h with the
/// friction's slope D = diag(friction_slope) taken at the end of the step:
/// (B(q) + h D) dv = h (u - n(q,v) - friction(v)). Stable for any friction
/// however stiff (a joint stuck by its Coulomb friction stays stuck), first
/// order in h. Writes dv into data.qdd (and data.n, data.friction, data.L;
/// data.B holds B + h D after it); statuses as forward_dynamics.
Status friction_implicit_step(const Model& model, Data& data, const Vec& q, const Vec& v,
                              const Vec& u, double h) noexcept;

/// World poses of all joint frames at q. Writes data.world_rot, data.world_pos.
void forward_kinematics(const Model& model, Data& data, const Vec& q) noexcept;

/// Kinetic energy 1/2 v' B(q) v [J]. Writes data.By (= B v).
double kinetic_energy(const Model& model, Data& data, const Vec& q, const Vec& v) noexcept;

/// Potential energy -sum_i m_i gravity . c_i [J], zero with every centre of
/// mass at the base origin's height. Writes data.world_*.
double potential_energy(const Model& model, Data& data, const Vec& q) noexcept;

}  // namespace splitloop::dynamics
