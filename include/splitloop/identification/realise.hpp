#pragma once
// From identified base parameters back to a robot: a full set of standard
// parameters that reproduces them, physically consistent, and otherwise as
// close to the prior (the CAD model) as possible.
//
// The set of full parameter vectors with K pi = pi_b is an affine subspace;
// the physical ones are those whose every body has a positive definite
// pseudo-inertia J (Wensing, Kim & Slotine 2017: positive mass, inertia
// about the centre of mass positive definite with the triangle
// inequalities) and non-negative friction. Both sets are convex, so
// Dykstra's alternating projections find the point of their intersection
// nearest the prior, in a metric that makes each body's J dimensionless
// (its prior mass and radius of gyration). When the intersection is empty
// (the estimate itself is not physical), the nearest physical point to the
// affine subspace is taken instead and the base parameters it misses are
// reported.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "splitloop/dynamics/model.hpp"
#include "splitloop/identification/base_parameters.hpp"

namespace splitloop::identification {

struct Realisation {
  dynamics::ModelSpec spec;  // the prior's with the realised inertials and friction
  Eigen::VectorXd pi;        // the realised standard parameters
  Vec offsets;               // when the layout has them (URDF cannot hold them)
  bool exact = false;        // K pi = pi_b to rounding
  /// max |K pi - pi_b| / max(|pi_b|, 1) over the base parameters.
  double base_residual = 0.0;
  int iterations = 0;              // 0: the prior's nearest point was already physical
  std::vector<std::string> notes;  // what was done, in words
};

/// `std_dev` (one per base parameter, may be empty) is only used to say, when
/// the estimate is not physical, how far the result is from it in sigmas.
Realisation realise(const dynamics::Model& prior, const BaseParameters& base,
                    const Eigen::VectorXd& pi_b, const Eigen::VectorXd& std_dev = {});

}  // namespace splitloop::identification
