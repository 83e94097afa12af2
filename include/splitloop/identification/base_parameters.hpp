#pragma once
// The base parameters of an arm (Gautier & Khalil 1990; Gautier 1991): the
// combinations of its standard parameters (dynamics/regressor.hpp) that the
// joint torques depend on. Found numerically: the regressor at random
// states, QR with column pivoting, its rank; the first `rank` pivoted
// columns are independent, every other column is a fixed combination of
// them, so
//   Y pi = Y_b pi_b,   pi_b = K pi,   K = [1  beta] P^T.
// Parameters that no motion can reveal are eliminated, never guessed.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "splitloop/dynamics/model.hpp"
#include "splitloop/dynamics/regressor.hpp"

namespace splitloop::identification {

struct BaseParameters {
  dynamics::ParameterLayout layout;
  int rank = 0;
  std::vector<int> independent;  // the standard parameter behind each base parameter
  Eigen::MatrixXd K;             // rank x layout.size()
  /// pi_b = K pi.
  Eigen::VectorXd of(const Eigen::VectorXd& pi) const { return K * pi; }
  /// The base columns of a regressor block: Y_b = Y(:, independent).
  Eigen::MatrixXd columns(const Eigen::MatrixXd& Y) const;
  /// "ZZ2 + 0.65 M3 - 0.42 MX3": base parameter i as its combination.
  std::string describe(int i) const;
};

/// The name of standard parameter k: XX1 ... M1 ... Fv1, Fc1, ..., off1, ...
std::string parameter_name(const dynamics::ParameterLayout& layout, int k);

/// From `samples` random states (q within the joint limits, velocities and
/// accelerations of unit scale), deterministic for `seed`.
BaseParameters find_base_parameters(const dynamics::Model& model,
                                    const dynamics::ParameterLayout& layout, int samples = 0,
                                    std::uint64_t seed = 1);

}  // namespace splitloop::identification
