#include "splitloop/plant/simulated_robot.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "splitloop/core/error.hpp"

namespace splitloop::plant {
namespace {

/// Expands an empty per-joint vector to n copies of `fill`; checks the size.
Vec per_joint(const Vec& v, int n, double fill, const char* name) {
  if (v.size() == 0) return Vec::Constant(n, fill);
  if (v.size() != n)
    throw Error(
        expected_found(cat("plant ", name), cat(n, " values (one per joint)"), cat(v.size())));
  if (!all_finite(v)) throw Error(expected_found(cat("plant ", name), "finite values", "NaN/Inf"));
  return v;
}

void require(bool ok, const char* name, int joint, const char* expected, double found) {
  if (!ok) throw Error(expected_found(cat("plant ", name, "[", joint, "]"), expected, cat(found)));
}

}  // namespace

SimulatedRobot::SimulatedRobot(dynamics::Model model, PlantConfig config, const Vec& q0,
                               const Vec& v0, std::unique_ptr<ExternalPhysics> physics)
    : model_(std::move(model)),
      config_(std::move(config)),
      data_(model_),
      rng_(config_.seed),
      physics_(std::move(physics)),
      integrator_(config_.integrator) {
  const int n = model_.nv();
  if (config_.substep <= 0)
    throw Error(expected_found("plant substep", "> 0 ns", cat(config_.substep)));
  if (q0.size() != n || v0.size() != n)
    throw Error(expected_found("plant initial state", cat(n, " positions and velocities"),
                               cat(q0.size(), " and ", v0.size())));
  if (!all_finite(q0) || !all_finite(v0))
    throw Error(expected_found("plant initial state", "finite values", "NaN/Inf"));

  Vec effort(n);
  for (int i = 0; i < n; ++i) effort[i] = model_.joint(i).limits.effort;
  config_.quantisation = per_joint(config_.quantisation, n, 0.0, "quantisation");
  config_.quantisation_offset =
      per_joint(config_.quantisation_offset, n, 0.0, "quantisation_offset");
  config_.noise_std = per_joint(config_.noise_std, n, 0.0, "noise_std");
  config_.actuator_time_constant =
      per_joint(config_.actuator_time_constant, n, 0.0, "actuator_time_constant");
  config_.torque_limit = config_.torque_limit.size() == 0
                             ? effort
                             : per_joint(config_.torque_limit, n, 0.0, "torque_limit");
  const double h = to_seconds(config_.substep);
  lag_rate_ = Vec::Zero(n);
  for (int i = 0; i < n; ++i) {
    require(config_.quantisation[i] >= 0.0, "quantisation", i, ">= 0 [rad]",
            config_.quantisation[i]);
    require(config_.quantisation_offset[i] >= 0.0 && config_.quantisation_offset[i] < 1.0,
            "quantisation_offset", i, "a fraction of a count in [0, 1)",
            config_.quantisation_offset[i]);
    require(config_.noise_std[i] >= 0.0, "noise_std", i, ">= 0 [rad]", config_.noise_std[i]);
    require(config_.torque_limit[i] > 0.0, "torque_limit", i, "> 0 [N m]", config_.torque_limit[i]);
    const double T = config_.actuator_time_constant[i];
    require(T >= 0.0, "actuator_time_constant", i, ">= 0 [s]", T);
    if (T > 0.0) {
      require(T >= h, "actuator_time_constant", i, "0 or >= the substep [s]", T);
      lag_rate_[i] = 1.0 / T;
      has_lag_ = true;
    }
  }

  q_ = q0;
  v_ = v0;
  command_ = Vec::Zero(n);
  applied_ = Vec::Zero(n);
  if (physics_) {
    physics_->set_state(q_, v_);
    return;  // its own friction model and integrator: the check below is about ours
  }

  // Friction makes the ODE stiff: near v = 0 the Coulomb term has slope
  // F / v_eps. Explicit integrators are stable only while h * slope * (B^-1)_ii
  // stays small (stability ends near 2-2.8); beyond 1 at the start the
  // friction is integrated implicitly, stable however light the link.
  Mat B = dynamics::crba(model_, data_, q0);
  const Mat Binv = B.llt().solve(Mat::Identity(n, n));
  double worst = 0.0;
  int worst_joint = 0;
  for (int i = 0; i < n; ++i) {
    const dynamics::JointFriction& f = model_.joint(i).friction;
    const double dry = std::max(f.coulomb, f.stribeck_velocity > 0.0 ? f.stribeck_static : 0.0);
    if (dry > 0.0 && f.sign_smoothing <= 0.0)
      throw Error(expected_found(cat("plant joint '", model_.joint(i).name, "' friction"),
                                 "sign_smoothing > 0 with Coulomb friction (an exact sign is "
                                 "infinitely stiff: uncertainty.sign_smoothing, e.g. 0.01 rad/s)",
                                 "0"));
    const double slope = f.viscous + (dry > 0.0 ? dry / f.sign_smoothing : 0.0);
    if (h * slope * Binv(i, i) > worst) {
      worst = h * slope * Binv(i, i);
      worst_joint = i;
    }
  }
  if (worst > 1.0 && integrator_ != Integrator::kImplicitFriction) {
    integrator_note_ =
        cat("joint '", model_.joint(worst_joint).name, "': its friction is too stiff for ",
            name_of(kIntegratorNames, integrator_), " at a ", to_seconds(config_.substep) * 1e3,
            " ms substep (h (Fv + Fd / v_eps) (B^-1)_ii = ", std::round(worst * 100.0) / 100.0,
            " > 1): integrated implicitly");
    integrator_ = Integrator::kImplicitFriction;
  }
}

std::string_view SimulatedRobot::physics_name() const noexcept {
  return physics_ ? physics_->name() : std::string_view("splitloop");
}

Status SimulatedRobot::read(TimeNs t, robot::JointMeasurement& out) noexcept {
  advance_to(t);
  out.t = time_;
  measure(out.q, rng_);
  return Status::kOk;
}

void SimulatedRobot::measure(Vec& out, Rng& noise) const noexcept {
  const int n = model_.nv();
  out.resize(n);
  for (int i = 0; i < n; ++i) {
    double x = q_[i];
    if (config_.noise_std[i] > 0.0) x += config_.noise_std[i] * noise.normal();
    const double step = config_.quantisation[i];
    if (step > 0.0) {
      const double phase = config_.quantisation_offset[i];
      x = step * (std::nearbyint(x / step - phase) + phase);
    }
    out[i] = x;
  }
}

Status SimulatedRobot::write(TimeNs t, const Vec& u) noexcept {
  advance_to(t);
  const int n = model_.nv();
  ++counters_.writes;
  if (u.size() != n) {
    ++counters_.rejected_writes;
    return Status::kBadSize;
  }
  if (!all_finite(u)) {
    ++counters_.rejected_writes;
    return Status::kNotFinite;
  }
  bool clipped = false;
  for (int i = 0; i < n; ++i) {
    const double lim = config_.torque_limit[i];
    const double x = std::clamp(u[i], -lim, lim);
    clipped |= x != u[i];
    command_[i] = x;
  }
  if (!has_lag_) applied_ = command_;
  if (clipped) {
    ++counters_.saturated_writes;
    return Status::kSaturated;
  }
  return Status::kOk;
}

void SimulatedRobot::advance_to(TimeNs t) noexcept {
  while (time_ < t) {
    const TimeNs dt = std::min(config_.substep, t - time_);
    step(to_seconds(dt));
    time_ += dt;
  }
}

Status SimulatedRobot::reset_state(const Vec& q, const Vec& v) noexcept {
  if (q.size() != model_.nv() || v.size() != model_.nv()) return Status::kBadSize;
  if (!all_finite(q) || !all_finite(v)) return Status::kNotFinite;
  q_ = q;
  v_ = v;
  if (physics_) physics_->set_state(q_, v_);
  return Status::kOk;
}

double SimulatedRobot::energy() noexcept {
  return dynamics::kinetic_energy(model_, data_, q_, v_) +
         dynamics::potential_energy(model_, data_, q_);
}

bool SimulatedRobot::accel(const Vec& q, const Vec& v, const Vec& tau, Vec& out) noexcept {
  if (dynamics::forward_dynamics(model_, data_, q, v, tau) != Status::kOk) return false;
  out = data_.qdd;
  return true;
}

void SimulatedRobot::step(double h) noexcept {
  ++counters_.substeps;
  if (physics_)
    step_external(h);
  else if (integrator_ == Integrator::kRk4)
    step_rk4(h);
  else if (integrator_ == Integrator::kSemiImplicitEuler)
    step_euler(h);
  else
    step_implicit(h);
  if (config_.end_stops) end_stops();
}

void SimulatedRobot::end_stops() noexcept {
  for (int i = 0; i < model_.nv(); ++i) {
    const dynamics::JointLimits& l = model_.joint(i).limits;
    const bool below = q_[i] <= l.lower, above = q_[i] >= l.upper;
    if (!physics_ && (below || above)) {  // MuJoCo's constraint stops its own joints
      q_[i] = below ? l.lower : l.upper;
      if ((below && v_[i] < 0) || (above && v_[i] > 0)) v_[i] = 0.0;
    }
    const std::uint64_t bit = std::uint64_t{1} << i;
    if ((below || above) && !(at_stop_ & bit)) {
      ++counters_.end_stop_hits;
      if (counters_.first_end_stop_joint < 0) {
        counters_.first_end_stop_joint = i;
        counters_.first_end_stop_t = time_;
      }
    }
    at_stop_ = below || above ? at_stop_ | bit : at_stop_ & ~bit;
  }
}

void SimulatedRobot::step_euler(double h) noexcept {
  if (dynamics::forward_dynamics(model_, data_, q_, v_, applied_) != Status::kOk) {
    ++counters_.dynamics_failures;
    return;
  }
  const int n = model_.nv();
  for (int i = 0; i < n; ++i) {
    v_[i] += h * data_.qdd[i];
    q_[i] += h * v_[i];
  }
  lag_step(h);
}

void SimulatedRobot::step_implicit(double h) noexcept {
  if (dynamics::friction_implicit_step(model_, data_, q_, v_, applied_, h) != Status::kOk) {
    ++counters_.dynamics_failures;
    return;
  }
  const int n = model_.nv();
  for (int i = 0; i < n; ++i) {
    v_[i] += data_.qdd[i];  // the velocity change itself
    q_[i] += h * v_[i];
  }
  lag_step(h);
}

void SimulatedRobot::step_external(double h) noexcept {
  if (!physics_->step(h, applied_, q_, v_)) {
    ++counters_.dynamics_failures;
    return;
  }
  lag_step(h);
}

void SimulatedRobot::lag_step(double h) noexcept {
  if (!has_lag_) return;
  for (int i = 0; i < model_.nv(); ++i)
    applied_[i] += (1.0 - std::exp(-h * lag_rate_[i])) * (command_[i] - applied_[i]);
}

void SimulatedRobot::step_rk4(double h) noexcept {
  const int n = model_.nv();
  // State (q, v, applied torque); the torque lags the held command.
  Vec a1(n), a2(n), a3(n), a4(n);
  Vec q(n), v(n), tau(n);
  const auto tau_rate = [&](const Vec& x) -> Vec { return (command_ - x).cwiseProduct(lag_rate_); };
  bool ok = accel(q_, v_, applied_, a1);
  const Vec t1 = tau_rate(applied_);

  q = q_ + 0.5 * h * v_;
  v = v_ + 0.5 * h * a1;
  tau = applied_ + 0.5 * h * t1;
  const Vec v2 = v;
  ok = ok && accel(q, v, tau, a2);
  const Vec t2 = tau_rate(tau);

  q = q_ + 0.5 * h * v2;
  v = v_ + 0.5 * h * a2;
  tau = applied_ + 0.5 * h * t2;
  const Vec v3 = v;
  ok = ok && accel(q, v, tau, a3);
  const Vec t3 = tau_rate(tau);

  q = q_ + h * v3;
  v = v_ + h * a3;
  tau = applied_ + h * t3;
  const Vec v4 = v;
  ok = ok && accel(q, v, tau, a4);
  const Vec t4 = tau_rate(tau);
  if (!ok) {
    ++counters_.dynamics_failures;
    return;
  }
  q_ += (h / 6.0) * (v_ + 2.0 * v2 + 2.0 * v3 + v4);
  v_ += (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  if (has_lag_) applied_ += (h / 6.0) * (t1 + 2.0 * t2 + 2.0 * t3 + t4);
}

}  // namespace splitloop::plant
