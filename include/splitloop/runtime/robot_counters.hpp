#pragma once
// What the real-time runtimes count of each robot beside its node's and its
// link's counters, with their tables (core/counters.hpp).

#include <array>
#include <cstdint>
#include <string_view>

#include "splitloop/core/counters.hpp"

namespace splitloop::runtime {

/// What the RC runtime counts of each robot beside its node and its link.
struct RcRobotCounters {
  std::uint64_t samples_sent = 0;
  std::uint64_t injected_losses = 0;  // datagrams the scenario's impairment dropped
  std::uint64_t send_failures = 0;    // datagrams the kernel refused
  std::uint64_t overflows = 0;        // datagrams the impairment's queue had no room for
  std::uint64_t handovers_begun = 0;  // hand-overs to the other MC begun
  std::uint64_t safe_state = 0;       // gauge: 1 while the robot is in its safe state
};

}  // namespace splitloop::runtime

namespace splitloop {
template <>
struct CounterTable<runtime::RcRobotCounters> {
  using S = runtime::RcRobotCounters;
  static constexpr std::string_view group = "";
  static constexpr std::array<CounterRow<S>, 6> rows{{
      {"samples_sent", "datagrams", "Samples sent to the MC.", &S::samples_sent},
      {"injected_losses", "datagrams", "Datagrams the scenario's injected impairment dropped.",
       &S::injected_losses},
      {"send_failures", "datagrams", "Datagrams the kernel refused to send.", &S::send_failures},
      {"overflows", "datagrams", "Datagrams the impairment's delay queue had no room for.",
       &S::overflows},
      {"handovers_begun", "hand-overs", "Hand-overs to the other MC begun.", &S::handovers_begun},
      {"safe_state", "state", "1 while the robot is in its safe state.", &S::safe_state,
       CounterKind::kGauge},
  }};
};
}  // namespace splitloop

namespace splitloop::runtime {

/// What the MC runtime counts of each robot beside its node and its link.
struct McRobotCounters {
  std::uint64_t samples = 0;        // accepted samples
  std::uint64_t stale_samples = 0;  // accepted but older than the newest held
  std::uint64_t commands_sent = 0;
  std::uint64_t injected_losses = 0;  // datagrams the scenario's impairment dropped
  std::uint64_t session_active = 0;   // gauge: 1 while the robot has an active session
};

}  // namespace splitloop::runtime

namespace splitloop {
template <>
struct CounterTable<runtime::McRobotCounters> {
  using S = runtime::McRobotCounters;
  static constexpr std::string_view group = "";
  static constexpr std::array<CounterRow<S>, 5> rows{{
      {"samples", "datagrams", "Samples accepted.", &S::samples},
      {"stale_samples", "datagrams", "Samples accepted but older than the newest held.",
       &S::stale_samples},
      {"commands_sent", "datagrams", "Commands (model terms, torques) sent.", &S::commands_sent},
      {"injected_losses", "datagrams", "Datagrams the scenario's injected impairment dropped.",
       &S::injected_losses},
      {"session_active", "state", "1 while the robot has an active session.", &S::session_active,
       CounterKind::kGauge},
  }};
};
}  // namespace splitloop
