#pragma once
// Virtual-time co-simulation of robot, RC, MC and network (docs/cosim.md):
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
#include "splitloop/node/run_record.hpp"
#include "splitloop/plant/simulated_robot.hpp"

namespace splitloop::cosim {

struct Timing {
  TimeNs rc_period = 1'000'000;
  TimeNs mc_period = 1'000'000;
  TimeNs rc_exec = 100'000;   // sample -> torque applied
  TimeNs rc_send = 20'000;    // sample -> sample sent
  TimeNs mc_phase = 500'000;  // MC ticks at k * mc_period + mc_phase
  TimeNs mc_exec = 200'000;   // MC tick -> command sent
};

struct CosimConfig {
  node::Placement placement = node::Placement::kSplit;
  Timing timing;
  net::ChannelSpec uplink;    // RC -> MC
  net::ChannelSpec downlink;  // MC -> RC
  /// MCs serving the RC at once (docs/networks.md, "Replicated MCs"): each
  /// sample goes to every one over a path of its own (these channels, their
  /// own random streams), and the RC applies the freshest command.
  int replicas = 1;
  std::uint64_t seed = 1;  // network randomness
  TimeNs duration = 12 * kNsPerS;
  TimeNs log_period = kNsPerMs;
  control::ReferenceSpec reference;  // the reference the error is measured against
  /// Split only: measure eq. 14's disturbance d each RC period (costs one
  /// n^ evaluation per period; off by default).
  bool diagnose_model_term = false;
  /// A commander streams the reference as setpoints (docs/motion.md,
  /// "Streaming") every `period` over `link` to the node that generates the
  /// reference (the RC in local and split, the MC in central), which follows
  /// them instead of evaluating the reference itself; the log keeps the
  /// reference as the ground truth the error is measured against.
  struct Stream {
    bool enabled = false;
    TimeNs period = kNsPerMs;
    net::ChannelSpec link;
  } stream;
};

/// Throws splitloop::Error naming the field if a timing or channel is out of range.
void validate(const CosimConfig& config);

/// Runs one experiment. `mc` is nullptr for the local placement. The RC
/// reads and commands `io` (default: the simulated robot itself; a wrapper
/// around it injects sensor faults); the log shows the simulated robot's truth.
node::RunRecord run_cosim(const CosimConfig& config, plant::SimulatedRobot& robot, node::RcNode& rc,
                          node::McNode* mc, robot::Robot* io = nullptr);
/// The same with config.replicas MC nodes (the first's law and counters are
/// the run's; the uplink and downlink counts sum every path).
node::RunRecord run_cosim(const CosimConfig& config, plant::SimulatedRobot& robot, node::RcNode& rc,
                          const std::vector<node::McNode*>& mcs, robot::Robot* io = nullptr);

}  // namespace splitloop::cosim
