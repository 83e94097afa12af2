#include "splitloop/control/velocity_estimator.hpp"

#include <cmath>

#include "splitloop/core/error.hpp"

namespace splitloop::control {

VelocityEstimator::VelocityEstimator(EstimatorSpec spec, int n, double dt)
    : spec_(std::move(spec)), n_(n), dt_(dt) {
  if (!(dt > 0.0)) throw Error(expected_found("estimator sample period", "> 0 [s]", cat(dt)));
  if (spec_.type == EstimatorType::kFilteredDifference) {
    if (!(spec_.cutoff_hz >= 0.0) || !std::isfinite(spec_.cutoff_hz))
      throw Error(expected_found("estimator cutoff_hz", ">= 0 [Hz]", cat(spec_.cutoff_hz)));
    alpha_ = spec_.cutoff_hz > 0.0 ? 1.0 - std::exp(-2.0 * M_PI * spec_.cutoff_hz * dt) : 1.0;
  } else {
    if (spec_.lipschitz.size() != n)
      throw Error(expected_found("estimator lipschitz", cat(n, " values (one per joint)"),
                                 cat(spec_.lipschitz.size())));
    for (int i = 0; i < n; ++i)
      if (!(spec_.lipschitz[i] > 0.0) || !std::isfinite(spec_.lipschitz[i]))
        throw Error(expected_found(cat("estimator lipschitz[", i, "]"), "> 0 [rad/s^2]",
                                   cat(spec_.lipschitz[i])));
    if (spec_.substeps < 1)
      throw Error(expected_found("estimator substeps", ">= 1", cat(spec_.substeps)));
  }
  last_q_ = Vec::Zero(n);
  v_ = Vec::Zero(n);
  z0_ = Vec::Zero(n);
  z1_ = Vec::Zero(n);
}

void VelocityEstimator::reset(const Vec& q, const Vec& v0) noexcept {
  last_q_ = q;
  v_ = v0;
  z0_ = q;
  z1_ = v0;
  started_ = true;
}

const Vec& VelocityEstimator::update(const Vec& q, double dt) noexcept {
  if (!started_) {
    reset(q, Vec::Zero(n_));
    return v_;
  }
  if (!(dt > 0.0)) dt = dt_;
  if (spec_.type == EstimatorType::kFilteredDifference) {
    // the filter's pole follows the actual interval
    const double a = dt == dt_               ? alpha_
                     : spec_.cutoff_hz > 0.0 ? 1.0 - std::exp(-2.0 * M_PI * spec_.cutoff_hz * dt)
                                             : 1.0;
    for (int i = 0; i < n_; ++i) {
      const double raw = (q[i] - last_q_[i]) / dt;
      v_[i] += a * (raw - v_[i]);
    }
  } else {
    const double h = dt / spec_.substeps;
    for (int i = 0; i < n_; ++i) {
      const double L = spec_.lipschitz[i];
      const double l1 = 1.5 * std::sqrt(L), l0 = 1.1 * L;
      double z0 = z0_[i], z1 = z1_[i];
      for (int k = 0; k < spec_.substeps; ++k) {
        const double e = z0 - q[i];
        const double sg = (e > 0.0) - (e < 0.0);
        const double dz0 = -l1 * std::sqrt(std::abs(e)) * sg + z1;
        z1 += h * (-l0 * sg);
        z0 += h * dz0;
      }
      z0_[i] = z0;
      z1_[i] = z1;
      // z1 is the derivative estimate; z0' equals it in the sliding mode
      // but carries the switching term, so z1 is the smoother output.
      v_[i] = z1;
    }
  }
  last_q_ = q;
  return v_;
}

}  // namespace splitloop::control
