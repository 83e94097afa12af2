#pragma once
// Identification of an arm's dynamic parameters from a logged run
// (docs/identification.md): positions and joint torques at the log rate in,
// base parameters with their standard deviations out.
//
//   prepare:   zero-phase Butterworth on positions and torques (the same
//              filter on both, so that they stay consistent), velocities and
//              accelerations by central differences, decimation, the log's
//              ends dropped, and per joint the samples near a velocity
//              reversal left out (there the filtered torque smears the
//              Coulomb jump that the model's sgn(q') keeps sharp), and those
//              slower than a fraction of the joint's peak speed (static and
//              Stribeck friction, which the model does not have);
//   estimate:  the base regressor (base_parameters.hpp) stacked over the
//              samples, ordinary least squares for each joint's residual
//              sigma, then weighted least squares with weights 1/sigma_j
//              (Gautier 1997), each estimate's standard deviation from the
//              weighted residual;
//   validate:  a model's torque prediction against another log.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "splitloop/dynamics/model.hpp"
#include "splitloop/identification/base_parameters.hpp"

namespace splitloop::identification {

/// A logged run: n joints, rows at a uniform rate; q [rad], tau [N m] row-major.
struct MotionLog {
  int n = 0;
  std::vector<double> t, q, tau;
  std::size_t rows() const noexcept { return t.size(); }
};

struct IdentifyOptions {
  double cutoff_hz = 10.0;        // low-pass of positions and torques
  int filter_order = 4;           // Butterworth, per pass (zero phase: twice)
  double rate_hz = 0.0;           // after decimation; 0: 20 x cutoff, at most the log's rate
  double trim_s = -1.0;           // dropped at each end; < 0: 3 / cutoff
  double reversal_window_s = -1;  // left out around a velocity reversal; < 0: 3 / cutoff
  /// Left out while a joint is slower than this fraction of its peak speed in
  /// the log: at rest and near it the friction is static and Stribeck's, not
  /// the Coulomb + viscous the model has (and the arm rests at each period's end).
  double min_speed_fraction = 0.05;
  bool offset = false;     // a constant torque per joint among the parameters
  std::uint64_t seed = 1;  // random states of the base-parameter search
};

/// The samples the estimate uses.
struct Prepared {
  int n = 0;
  double rate_hz = 0.0;                 // of these samples
  std::vector<double> t, q, v, a, tau;  // row-major
  std::vector<std::uint8_t> use;        // per sample and joint: 1 = in the estimate
  std::size_t rows() const noexcept { return t.size(); }
};

/// Throws splitloop::Error on a log too short for the filter, not uniformly
/// sampled, not finite, or with a row count that does not fit n.
Prepared prepare(const MotionLog& log, const IdentifyOptions& options);

struct Estimate {
  BaseParameters base;
  Eigen::VectorXd value;      // pi_b
  Eigen::VectorXd std_dev;    // standard deviation of each
  Eigen::VectorXd sigma;      // residual sigma per joint (ordinary least squares) [N m]
  double condition = 0.0;     // of the weighted base regressor, columns scaled to unit norm
  std::size_t equations = 0;  // joint-torque equations used
  /// Per joint, the RMS over its equations of each base regressor column
  /// (joints x base parameters) and of its torque: |value_i| column_rms(j, i)
  /// / torque_rms(j) is base parameter i's share of joint j's torque.
  Eigen::MatrixXd column_rms;
  Eigen::VectorXd torque_rms;
  /// Relative standard deviation of base parameter i [%].
  double relative_std_pct(int i) const;
};

/// How well each joint's parameters were identified: per joint, the largest
/// relative standard deviation [%] of the base parameters led by its body's
/// inertial parameters or its friction (a base parameter belongs to the
/// standard parameter behind it), among those that matter. Left out, and
/// named: a parameter whose share of the torque is below 0.1 % (a product of
/// inertia near 0: its relative deviation says nothing, and its absolute one
/// moves no torque), and one whose relative deviation exceeds 100 % (a value
/// the data does not determine).
struct JointUncertainty {
  std::vector<double> relative_std_pct;            // per joint; 0: nothing that matters
  std::vector<std::vector<std::string>> left_out;  // per joint: "XZ2 (0.004 % of the torque)"
};
JointUncertainty joint_uncertainty(const Estimate& estimate, int joints);

/// Throws splitloop::Error when the samples do not excite the base
/// parameters (rank-deficient regressor: name the ones missing).
Estimate estimate(const dynamics::Model& prior, const Prepared& data,
                  const IdentifyOptions& options);

/// A model's torque prediction on prepared samples: rnea + viscous + exact-
/// sign Coulomb friction (+ offsets, if given) against the logged torque.
struct Validation {
  Vec rms_error;   // per joint [N m], over the samples in use
  Vec rms_torque;  // per joint [N m], the logged torque's RMS over the same
  /// Per sample and joint (row-major, as Prepared::tau): the prediction, NaN
  /// where the sample is not in use.
  std::vector<double> predicted;
  Vec relative() const { return rms_error.cwiseQuotient(rms_torque); }
};
Validation validate(const dynamics::Model& model, const Prepared& data, const Vec& offsets = Vec());

}  // namespace splitloop::identification
