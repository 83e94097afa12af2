#pragma once
// What MC and RC tell each other, as plain values. The wire codec
// (docs/wire-protocol.md) turns these into datagrams; the co-simulation
// carries them as they are.

#include <cstdint>

#include "splitloop/core/names.hpp"
#include "splitloop/core/time.hpp"
#include "splitloop/core/types.hpp"

namespace splitloop::net {

/// RC -> MC: one sensor sample with the RC's velocity estimate.
struct Sample {
  std::uint64_t seq = 0;  // sample sequence number, +1 per RC period
  TimeNs t_sample = 0;    // when the sensors were read (RC clock)
  Vec q;                  // joint positions [rad]
  Vec v;                  // estimated joint velocities [rad/s]
  bool safe = false;      // the RC is in its safe state (the MC restarts its law from q)
};

enum class CommandKind : std::uint8_t {
  kModelTerm = 1,  // split: n^ for the RC to add to its tau' = B^ y
  kTorque = 2,     // central: the full torque u
};

/// MC -> RC: the answer to one sample.
struct Command {
  CommandKind kind = CommandKind::kModelTerm;
  std::uint64_t seq = 0;         // command sequence number, +1 per MC period
  std::uint64_t sample_seq = 0;  // the sample this was computed from
  TimeNs t_sample = 0;           // that sample's time (RC clock): its age is what matters
  Vec values;                    // n^ or u [N m]
};

/// Commander -> node (docs/motion.md, "Goals at run time"): where to go.
enum class GoalKind : std::uint8_t {
  kMove = 1,    // to q (at rest there), in at least min_duration_s
  kStop = 2,    // to rest now, as fast as the limits allow
  kQuery = 3,   // nothing: only the status
  kStream = 4,  // a setpoint of a stream: followed, never answered (docs/motion.md, "Streaming")
};

struct Goal {
  GoalKind kind = GoalKind::kQuery;
  double min_duration_s = 0.0;  // kMove: 0 = time-optimal [s]
  Vec q;            // kMove: the goal, kStream: the setpoint [rad or m]; otherwise zeros
  TimeNs sent = 0;  // not on the wire: the header's send time, set by the receiver
  TimeNs age = 0;   // not on the wire: the receiver's clock - sent (>= 0) [ns]
};

/// The node's answer to a goal: accepted, or why not.
enum class GoalVerdict : std::uint8_t {
  kAccepted = 0,
  kOutsideLimits = 1,  // detail: the first joint (from 1) outside the URDF's limits
  kSafe = 2,           // the robot is in its safe state
  kUnknownRobot = 3,   // this node does not generate the reference of that robot
  kJoints = 4,         // detail: the robot's joint count
  kStale = 5,          // the goal's send time is not within the node's freshness window
  kNotRunning = 6,     // the robot's run has not begun, or has ended
  kNoSolution = 7,     // the generator found no motion (should not happen)
  kBadDuration = 8,    // min_duration_s negative or above 10^6 s
  kBusy = 9,           // too many commanders at once (detail: how many the node keeps)
  kPassesLimits = 10,  // the motion to the goal would pass a position limit on its way
                       // (detail: the joint from 1): moving too fast towards it to stop before
};
inline constexpr int kGoalVerdictCount = 11;
/// As docs/wire-protocol.md and the commander's messages spell them.
inline constexpr Names<GoalVerdict, kGoalVerdictCount> kGoalVerdictNames{
    {{GoalVerdict::kAccepted, "accepted"},
     {GoalVerdict::kOutsideLimits, "outside-limits"},
     {GoalVerdict::kSafe, "safe"},
     {GoalVerdict::kUnknownRobot, "unknown-robot"},
     {GoalVerdict::kJoints, "joints"},
     {GoalVerdict::kStale, "stale"},
     {GoalVerdict::kNotRunning, "not-running"},
     {GoalVerdict::kNoSolution, "no-solution"},
     {GoalVerdict::kBadDuration, "bad-duration"},
     {GoalVerdict::kBusy, "busy"},
     {GoalVerdict::kPassesLimits, "passes-limits"}}};

/// Bits of GoalStatus::state.
inline constexpr std::uint8_t kGoalStateSafe = 0x01;       // the robot is in its safe state
inline constexpr std::uint8_t kGoalStateMoving = 0x02;     // a goal's motion is under way
inline constexpr std::uint8_t kGoalStateCommanded = 0x04;  // the reference is a goal's

/// Node -> commander: the verdict on one goal, and the robot's state.
struct GoalStatus {
  GoalVerdict verdict = GoalVerdict::kAccepted;
  std::uint8_t state = 0;  // kGoalState* bits
  /// see GoalVerdict; an accepted query: the prismatic joints, bit i for
  /// joint i + 1 (their values in m, the others' in rad)
  std::uint32_t detail = 0;
  double duration_s = 0.0;   // accepted kMove / kStop: the planned motion's duration [s]
  double remaining_s = 0.0;  // what is left of the current motion [s]
  Vec q;                     // the robot's measured positions (newest)
  Vec q_ref;                 // the reference's positions now
};

}  // namespace splitloop::net
