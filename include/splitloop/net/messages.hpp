#pragma once
// What MC and RC tell each other, as plain values. The wire codec
// (docs/wire-protocol.md) turns these into datagrams; the co-simulation
// carries them as they are.

#include <cstdint>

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

}  // namespace splitloop::net
