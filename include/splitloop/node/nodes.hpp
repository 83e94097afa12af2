#pragma once
// The two nodes of the paper's system as step functions: they get inputs
// (a sensor reading, an arrived message, the time of a tick) and return
// outputs (a torque, a message to send). They never read a clock, sleep or
// touch a socket, so the virtual-time co-simulation and the real-time UDP
// runtime drive the very same code. tick() and receive() are real time:
// noexcept and allocation-free.
//
// Placements (DESIGN section 3):
//   local   - RC computes everything (paper's "standard structure", 500 Hz)
//   central - MC computes u = B^ y + n^ from the newest sample; RC forwards it
//   split   - MC computes n^ (H); RC computes the reference, the SOSM and
//             tau' = B^ y and adds the newest n^ (LW)

#include <cstdint>
#include <string>

#include "splitloop/control/controller.hpp"
#include "splitloop/control/velocity_estimator.hpp"
#include "splitloop/net/channel.hpp"
#include "splitloop/net/messages.hpp"
#include "splitloop/plant/robot.hpp"

namespace splitloop::node {

enum class Placement : std::uint8_t { kLocal, kCentral, kSplit };
std::string to_string(Placement p);
/// Parses "local" | "central" | "split"; throws splitloop::Error otherwise.
Placement parse_placement(const std::string& s);

struct RcNodeConfig {
  Placement placement = Placement::kSplit;
  /// The RC's controller: the whole law (local), LW (split), or only the
  /// model for holding against gravity until the first command (central).
  control::ControllerConfig control;
  control::EstimatorSpec estimator;
};

/// What one RC period produced.
struct RcTick {
  Vec u;                    // torque to apply [N m]
  Vec y;                    // acceleration command, where the law runs on the RC [rad/s^2]
  bool send = false;        // a sample to send to the MC
  net::Sample sample;
  Status status = Status::kOk;  // kNoData: no command yet, holding against gravity
  TimeNs command_age = -1;  // now - sample time of the command applied; -1 if none
};

class RcNode {
 public:
  explicit RcNode(const RcNodeConfig& config);
  /// One RC period: a new sensor reading in, the torque to apply out.
  Status tick(const plant::JointMeasurement& m, RcTick& out) noexcept;
  /// A command from the MC arrived (newest-wins by sequence number).
  void receive(const net::Command& c) noexcept;

  Placement placement() const noexcept { return config_.placement; }
  const net::Latest<net::Command>& inbox() const noexcept { return inbox_; }
  /// The law running on the RC (local, split), or nullptr (central).
  const control::Tracker* tracker() const noexcept;
  const Vec& velocity() const noexcept { return estimator_.velocity(); }

  /// Diagnostics (split only, not for the real-time path): the disturbance
  /// of paper eq. 14, d = n^ applied (computed by the MC from an older
  /// sample) - n^ of the RC's newest sample, for the last tick [N m].
  /// False if there is nothing to compare yet.
  bool model_term_error(Vec& d) noexcept;

 private:
  RcNodeConfig config_;
  control::VelocityEstimator estimator_;
  control::InverseDynamicsController full_;  // local
  control::LwBlock lw_;                      // split
  control::ModelTerms hold_;                 // central: gravity until the first command
  net::Latest<net::Command> inbox_;
  control::ControllerOutput out_;
  std::uint64_t next_seq_ = 1;
  Vec u_;
  Vec last_q_;  // the newest sample, for model_term_error
};

struct McNodeConfig {
  Placement placement = Placement::kSplit;  // central or split
  control::ControllerConfig control;
};

struct McTick {
  bool send = false;
  net::Command command;
  Vec y;  // acceleration command (central) [rad/s^2]
  Status status = Status::kNoData;
};

class McNode {
 public:
  explicit McNode(const McNodeConfig& config);
  /// A sample from the RC arrived (newest-wins).
  void receive(const net::Sample& s) noexcept;
  /// One MC period: computes from the newest sample (if any) the command to send.
  Status tick(TimeNs now, McTick& out) noexcept;

  const net::Latest<net::Sample>& inbox() const noexcept { return inbox_; }
  /// The law running on the MC (central), or nullptr (split).
  const control::Tracker* tracker() const noexcept;

 private:
  McNodeConfig config_;
  control::InverseDynamicsController full_;  // central
  control::HBlock h_;                        // split
  net::Latest<net::Sample> inbox_;
  control::ControllerOutput out_;
  std::uint64_t next_seq_ = 1;
};

}  // namespace splitloop::node
