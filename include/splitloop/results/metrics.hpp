#pragma once
// What a run measured (docs/cosim.md, "Metrics", defines each):
// - tracking error e = q_d - q of the true plant, sampled by the logger
//   (not by the controllers), at the log rate (1 kHz by default);
// - eq. 20 RMS per joint, sqrt(sum e^2 / (N - 1)) in degrees, over the whole
//   run and after the settling time; max |e|;
// - chattering index of u per joint: RMS of the second difference of the
//   torque at the log rate [N m] (a smooth torque scores ~0, a torque that
//   flips sign every sample scores ~4x its amplitude);
// - messages sent / delivered / stale / lost per direction;
// - age of the n^ (split) or u (central) applied each RC period.

#include <cstdint>
#include <vector>

#include "splitloop/node/run_record.hpp"

namespace splitloop::results {

struct Distribution {
  double mean = 0, p50 = 0, p99 = 0, max = 0;
  std::uint64_t count = 0;
};
Distribution distribution(std::vector<double> values);

/// The tracking errors are in each joint's display unit: degrees for a
/// revolute joint, millimetres for a prismatic one (`types`; the _deg names
/// are the common case's, and summary.json reports each kind under its own
/// key: results/outputs.hpp).
struct Metrics {
  std::vector<dynamics::JointType> types;  // size n (empty: all revolute)
  Vec rms_deg;                             // eq. 20 over the whole run [deg or mm]
  Vec rms_settled_deg;                     // eq. 20 after the settling time [deg or mm]
  Vec max_abs_deg;                         // max |e| over the whole run [deg or mm]
  Vec chattering_nm;                       // RMS of the second difference of u
  Vec rms_torque_nm;                       // RMS of u
  std::size_t samples = 0;
  Distribution command_age_ms;
  node::LinkStats uplink, downlink;
  std::uint64_t saturated_writes = 0, rejected_writes = 0, controller_faults = 0;
  /// The simulated arm's arrivals at its end stops, and the first one's
  /// time [s] and joint (0-based; -1: none).
  std::uint64_t end_stop_hits = 0;
  double first_end_stop_s = -1;
  int first_end_stop_joint = -1;
  node::RcCounters rc;  // the RC node's (periods, faults, refused writes)
  node::SafetyCounters safety;
  bool finite = true;  // no NaN/Inf anywhere in the log
  /// With diagnose_model_term: eq. 14's |d| per joint, RMS and p99 [N m].
  Vec model_term_error_rms_nm, model_term_error_p99_nm;
};

Metrics compute_metrics(const node::RunRecord& result, double settling_s);

/// Joint i's type in a log (revolute where the log does not say).
inline dynamics::JointType joint_type(const node::RunLog& log, int i) {
  return log.types.empty() ? dynamics::JointType::kRevolute
                           : log.types[static_cast<std::size_t>(i)];
}
/// Per joint, the factor from SI to the display unit: 180/pi (deg) or 1000 (mm).
Vec display_scale(const node::RunLog& log);

}  // namespace splitloop::results
