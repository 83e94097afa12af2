#pragma once
// How the true plant differs from the identified model the controller uses.
//
// The identified model (e.g. config/robots/smart3s2_planar.urdf) is what
// identification produced; the real robot differs by parameter errors and by
// effects the model lacks. perturb() builds the true plant's model from the
// identified one.

#include <cstdint>
#include <vector>

#include "splitloop/dynamics/model.hpp"

namespace splitloop::plant {

struct UncertaintyProfile {
  // Relative errors of the true plant, in percent. Per joint: one value applies
  // to every joint, n values to each in turn, none means 0.
  std::vector<double> mass_pct;     // link mass (centre of mass kept)
  std::vector<double> com_pct;      // centre-of-mass distance from the joint frame origin
  std::vector<double> inertia_pct;  // rotational inertia about the centre of mass
  std::vector<double> viscous_pct;  // viscous friction Fv
  std::vector<double> coulomb_pct;  // Coulomb friction Fd
  /// Extra uniform random error in [-random_pct, +random_pct] percent, drawn
  /// per joint and per parameter from `seed`, added to the errors above.
  double random_pct = 0.0;
  /// Friction the model lacks, added to the true plant's (after the percent
  /// errors), per joint: viscous [N m s/rad], Coulomb [N m].
  std::vector<double> viscous_add, coulomb_add;
  /// Then every one of the 10 standard inertial parameters of each body
  /// (dynamics/regressor.hpp: XX..ZZ about the joint origin, MX, MY, MZ, M)
  /// and both friction coefficients times its own uniform factor in
  /// [1 - p/100, 1 + p/100], drawn from `seed`; a body whose draw is not
  /// physical (pseudo-inertia not positive definite) is moved from the draw
  /// toward the model's body until it is (inside the box, the physical body
  /// nearest the draw on that segment).
  double random_parameter_pct = 0.0;
  /// The same bound per joint (its body and its friction), size n, in place
  /// of the one above when given: an identification's per-joint certainty.
  std::vector<double> random_parameter_pct_per_joint;
  std::uint64_t seed = 0;

  // Effects the identified model lacks.
  /// Stribeck breakaway: static friction = ratio x Coulomb (>= 1; 1 = none).
  double stribeck_ratio = 1.0;
  /// Stribeck velocity per joint [rad/s or m/s] (none, one or n values;
  /// none or 0: no Stribeck peak).
  std::vector<double> stribeck_velocity;
  /// Smoothing of the plant's Coulomb sign, v_eps per joint [rad/s or m/s]
  /// (none, one or n values; none: 0.01 rad/s for a revolute joint, 0.001
  /// m/s for a prismatic one): the true plant needs it > 0 for a non-stiff
  /// integration (see docs/plant.md).
  std::vector<double> sign_smoothing;
};

/// The true plant's spec: identified spec with the profile applied. Throws
/// splitloop::Error if a per-joint list has neither 0, 1 nor n entries, if
/// an error drives a mass, inertia or friction negative, or if the model's
/// own body is not physical.
dynamics::ModelSpec perturb(const dynamics::ModelSpec& identified,
                            const UncertaintyProfile& profile);

}  // namespace splitloop::plant
