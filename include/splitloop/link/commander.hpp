#pragma once
// The commander side of goals at run time (docs/motion.md, "Goals at run
// time"): what `splitloop move` and a program of the user's (examples/05)
// use to tell a running robot where to go. Not real time: it waits.
//
// Each request is one GOAL under the robot's goal key, numbered from 1, sent
// with this machine's CLOCK_REALTIME; an answer counts only when its tag
// verifies and it echoes this commander's id and that number. A request with
// no answer within `answer_timeout` is sent again under a new number (the
// node refuses a number twice), `attempts` times in all.

#include <cstdint>
#include <string>
#include <vector>

#include "splitloop/dynamics/model.hpp"
#include "splitloop/net/auth.hpp"
#include "splitloop/net/udp.hpp"

namespace splitloop::link {

struct CommanderConfig {
  net::Endpoint node;  // the command port of the node that generates the reference
  net::MacKey key;     // the commander key (the node's `command.key`)
  std::uint32_t robot_id = 1;
  TimeNs answer_timeout = 200 * kNsPerMs;
  int attempts = 5;
};

class Commander {
 public:
  /// Binds an ephemeral local port; throws splitloop::Error without a key.
  explicit Commander(CommanderConfig config);
  /// The robot's joint count (asked with a query of one joint: the node
  /// answers `joints` with it, or an answer of that size).
  int joints();
  /// To rest at q in at least `min_duration` [s] (0: as fast as the limits allow).
  net::GoalStatus move(const Vec& q, double min_duration = 0.0);
  /// To rest now, as fast as the limits allow.
  net::GoalStatus stop();
  /// Only the state (q, q_ref, moving, safe).
  net::GoalStatus query();
  /// Each joint's type, as the node's answer to a query says (asked once).
  std::vector<dynamics::JointType> joint_types();
  /// The last answer's verdict in words (for a refusal: why, and what to
  /// do); with the goal sent, a refusal of a joint names its value in its
  /// unit, and with the robot's model (optional) its name and limits too.
  std::string explain(const net::GoalStatus& s, const Vec& goal = Vec(),
                      const dynamics::Model* model = nullptr) const;
  /// Answers that did not count (not verified, not ours, not the number asked).
  std::uint64_t ignored() const noexcept { return ignored_; }

  /// Throws splitloop::Error naming the node and the attempts when no answer came.
  net::GoalStatus request(net::GoalKind kind, const Vec& q, double min_duration);
  /// One setpoint of a stream, stamped `sent` (this machine's CLOCK_REALTIME
  /// when it was made [ns]): sent at once, never answered. False if the
  /// kernel did not take it.
  bool stream(const Vec& q, TimeNs sent);

 private:
  CommanderConfig config_;
  net::MacKey goal_key_;
  net::UdpSocket socket_;
  std::uint64_t id_ = 0, seq_ = 0, ignored_ = 0;
  int joints_ = 0;
  std::vector<dynamics::JointType> types_;
};

}  // namespace splitloop::link
