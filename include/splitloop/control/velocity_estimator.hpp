#pragma once
// Joint velocity from sampled positions (docs/design.md: q' is needed, s'
// is not). Runs on the RC at its control period, from evenly spaced samples.
//
// - Filtered difference (default): v_raw = (q_k - q_(k-1)) / dt, then a
//   first-order low-pass with cut-off fc: v_k = v_(k-1) + a (v_raw - v_(k-1)),
//   a = 1 - exp(-2 pi fc dt). fc = 0 disables the filter (plain difference).
// - Levant's first-order robust exact differentiator,
//     z0' = -lambda1 |z0 - q|^(1/2) sgn(z0 - q) + z1,   z1' = -lambda0 sgn(z0 - q),
//   lambda1 = 1.5 sqrt(L), lambda0 = 1.1 L, with L a bound on |q''| per joint;
//   integrated with `substeps` Euler steps per sample (q held between samples).

#include <cstdint>

#include "splitloop/core/names.hpp"
#include "splitloop/core/status.hpp"
#include "splitloop/core/types.hpp"

namespace splitloop::control {

enum class EstimatorType : std::uint8_t { kFilteredDifference, kLevant };
inline constexpr Names<EstimatorType, 2> kEstimatorNames{
    {{EstimatorType::kFilteredDifference, "filtered_difference"},
     {EstimatorType::kLevant, "levant"}}};

struct EstimatorSpec {
  EstimatorType type = EstimatorType::kFilteredDifference;
  double cutoff_hz = 200.0;  // filtered difference; 0 = no filter
  Vec lipschitz;             // Levant: L per joint [rad/s^2]
  int substeps = 10;         // Levant: integration steps per sample
};

class VelocityEstimator {
 public:
  /// Validates and sizes for n joints at sample period dt [s]. Throws splitloop::Error.
  VelocityEstimator(EstimatorSpec spec, int n, double dt);

  /// Starts from position q with velocity v0 (usually 0).
  void reset(const Vec& q, const Vec& v0) noexcept;
  /// Feeds the next sample, taken one nominal period after the last;
  /// returns the velocity estimate [rad/s].
  const Vec& update(const Vec& q) noexcept { return update(q, dt_); }
  /// The same, `dt` [s] after the last sample (a real loop that missed a
  /// period must not read the longer gap as a higher speed).
  const Vec& update(const Vec& q, double dt) noexcept;
  const Vec& velocity() const noexcept { return v_; }
  const EstimatorSpec& spec() const noexcept { return spec_; }

 private:
  EstimatorSpec spec_;
  int n_;
  double dt_;
  double alpha_ = 1.0;
  Vec last_q_, v_, z0_, z1_;
  bool started_ = false;
};

}  // namespace splitloop::control
