#pragma once
// Virtual-time co-simulation of robot, RC, MC and network (DESIGN section 5):
// an event scheduler advances the plant in substeps, runs the RC and MC
// tasks at their periods with their execution times, and delivers messages
// through one ChannelModel per direction. Deterministic for a seed: events
// at the same instant run in a fixed order (deliveries, actuation, log, RC
// tick, MC tick) and ties keep their insertion order.
//
// Timeline of one RC period k (t = k * rc_period):
//   t              RC reads the sensors, runs its part, takes the newest command
//   t + rc_send    the sample leaves for the MC (central, split)
//   t + rc_exec    the torque reaches the robot
// and of one MC period (t = k * mc_period + mc_phase):
//   t              MC takes the newest sample and computes
//   t + mc_exec    the command leaves for the RC

#include <cstdint>
#include <vector>

#include "splitloop/control/reference.hpp"
#include "splitloop/net/channel.hpp"
#include "splitloop/node/nodes.hpp"
#include "splitloop/plant/simulated_robot.hpp"

namespace splitloop::node {

struct Timing {
  TimeNs rc_period = 1'000'000;
  TimeNs mc_period = 1'000'000;
  TimeNs rc_exec = 100'000;   // sample -> torque applied
  TimeNs rc_send = 20'000;    // sample -> sample sent
  TimeNs mc_phase = 500'000;  // MC ticks at k * mc_period + mc_phase
  TimeNs mc_exec = 200'000;   // MC tick -> command sent
};

struct CosimConfig {
  Placement placement = Placement::kSplit;
  Timing timing;
  net::ChannelSpec uplink;    // RC -> MC
  net::ChannelSpec downlink;  // MC -> RC
  std::uint64_t seed = 1;     // network randomness
  TimeNs duration = 12 * kNsPerS;
  TimeNs log_period = kNsPerMs;
  control::ReferenceSpec reference;  // the reference the error is measured against
  /// Split only: measure eq. 14's disturbance d each RC period (costs one
  /// n^ evaluation per period; off by default).
  bool diagnose_model_term = false;
};

struct LinkStats {
  std::uint64_t sent = 0;
  std::uint64_t lost = 0;       // dropped by the channel
  std::uint64_t delivered = 0;  // arrived and became the newest
  std::uint64_t stale = 0;      // arrived after a newer one: discarded
  std::uint64_t in_flight = 0;  // still travelling when the run ended
};

/// Time series at the log period; joint quantities row-major (n per row).
struct RunLog {
  int n = 0;
  std::vector<double> t;       // [s]
  std::vector<double> qd, q;   // reference and true position [rad]
  std::vector<double> u;       // torque at the robot [N m]
  std::vector<double> s, y;    // sliding variable and acceleration command of the law
  std::vector<double> age_ms;  // age of the command applied (central: u, split: n^); -1 none
  std::size_t rows() const noexcept { return t.size(); }
};

struct CosimResult {
  RunLog log;
  LinkStats uplink, downlink;
  plant::PlantCounters plant;
  std::vector<double> tick_age_ms;  // per RC tick, the applied command's age (>= 0 only)
  std::uint64_t rc_ticks = 0, mc_ticks = 0;
  std::uint64_t rc_without_command = 0;  // RC ticks before any command arrived
  std::uint64_t controller_faults = 0;   // updates that returned an error status
  SafetyCounters safety;                 // the RC's guard
  /// diagnose_model_term: |d_i| per RC period, row-major (n per row) [N m].
  std::vector<double> model_term_error;
};

/// Throws splitloop::Error naming the field if a timing or channel is out of range.
void validate(const CosimConfig& config);

/// Runs one experiment. `mc` is nullptr for the local placement.
CosimResult run_cosim(const CosimConfig& config, plant::SimulatedRobot& robot, RcNode& rc,
                      McNode* mc);

}  // namespace splitloop::node
