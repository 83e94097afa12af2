#pragma once
// Excitation trajectories for identification (Swevers, Ganseman, Tukel,
// De Schutter & Van Brussel 1997; Park 2006): per joint a finite Fourier
// series (control/reference.hpp, type fourier) whose coefficients make the
// base regressor (base_parameters.hpp) along the trajectory as well
// conditioned as the search finds, within the robot's limits:
//   - at rest at the start and at every period's end (sum a = 0, sum l b = 0,
//     eliminated exactly: each joint's last coefficients follow from the others);
//   - positions inside the URDF's range less a margin, velocities below a
//     fraction of the URDF's limits, accelerations below a bound, and the
//     prior model's torque below a fraction of the effort limits.
// Each candidate is scaled per joint to the tightest of those bounds, so
// every candidate the search sees is feasible; the search (a (1+1)
// evolution strategy with the one-fifth success rule, from the best of
// several random starts) then only shapes the trajectory. Deterministic for
// a seed.

#include <cstdint>

#include "splitloop/control/reference.hpp"
#include "splitloop/dynamics/model.hpp"
#include "splitloop/identification/base_parameters.hpp"

namespace splitloop::identification {

struct ExcitationOptions {
  double period_s = 10.0;           // of the fundamental
  int harmonics = 5;                // L
  double position_margin = 0.1;     // fraction of each joint's range kept clear at both ends
  double velocity_fraction = 0.8;   // of the URDF velocity limits
  double acceleration_limit = 5.0;  // [rad/s^2] (or [m/s^2]) per joint
  double torque_fraction = 0.8;     // of the URDF effort limits, with the prior model
  int samples = 200;                // per period, where the condition number is taken
  int random_starts = 20;
  int evaluations = 2000;  // candidates the search evaluates in all
  bool offset = false;     // the base parameters include torque offsets
  std::uint64_t seed = 1;
};

struct Excitation {
  control::ReferenceSpec reference;  // type fourier, one period of period_s
  double condition = 0.0;            // of the base regressor over one period, unit-norm columns
  double start_condition = 0.0;      // of the best random start
  int evaluations = 0;
  Vec position_min, position_max;                     // reached over a period [rad]
  Vec velocity_peak, acceleration_peak, torque_peak;  // |.| max, the torque with the prior
};

/// Throws splitloop::Error when a joint has no room to move (its range less
/// the margins is empty) or the prior's gravity torque alone exceeds the
/// torque bound.
Excitation design_excitation(const dynamics::Model& prior, const ExcitationOptions& options);

/// The condition number of the base regressor along `reference` at `samples`
/// instants of one period, its columns scaled to unit norm (so that units do
/// not count as poor excitation). Exposed for tests and reports.
double regressor_condition(const dynamics::Model& model, const BaseParameters& base,
                           const control::ReferenceSpec& reference, int samples);

}  // namespace splitloop::identification
