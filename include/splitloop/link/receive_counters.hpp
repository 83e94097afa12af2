#pragma once
// How every datagram a side received ended, by fate: what both sides' links
// count (docs/wire-protocol.md, "Counters"), what the runtimes publish.

#include <array>
#include <cstdint>

#include "splitloop/core/counters.hpp"
#include "splitloop/net/wire.hpp"

namespace splitloop::link {

/// Every datagram received ends in exactly one of these (names as in the
/// JSON results; docs/wire-protocol.md, "Counters").
struct ReceiveCounters {
  std::uint64_t accepted = 0;                                 // in session, verified, fresh
  std::array<std::uint64_t, net::kWireErrorCount> refused{};  // by net::WireError
  std::uint64_t truncated = 0;                                // longer than any valid datagram
  std::uint64_t unknown_robot = 0;                            // no such robot id here
  std::uint64_t wrong_session = 0;  // not the active (or pending) session, or an answer to
                                    // another HELLO than the current one
  std::uint64_t wrong_type = 0;     // a valid type this receiver never takes in this placement
  std::uint64_t replayed = 0;       // seen before (replay window)
  std::uint64_t too_old = 0;        // older than the replay window
  std::uint64_t handshakes = 0;  // HELLO (MC), COOKIE / WELCOME / REJECT (RC) verified and handled
  std::uint64_t late = 0;        // valid traffic that arrived after the robot's run ended
  /// Every datagram received: the table's rows and `refused`.
  std::uint64_t total() const noexcept;
  /// Every refusal: the table's kRefusal rows and `refused`.
  std::uint64_t refused_total() const noexcept;
};

}  // namespace splitloop::link

namespace splitloop {
/// The fates (counters) and the refusals by name beside `refused`'s, which
/// are by net::WireError (docs/wire-protocol.md, "Counters").
template <>
struct CounterTable<link::ReceiveCounters> {
  using S = link::ReceiveCounters;
  static constexpr std::string_view group = "received";
  static constexpr auto kRefusal = CounterKind::kRefusal;
  static constexpr std::array<CounterRow<S>, 9> rows{{
      {"accepted", "datagrams", "In session, verified and fresh.", &S::accepted},
      {"handshakes", "datagrams", "Handshake datagrams verified and handled.", &S::handshakes},
      {"late", "datagrams", "Valid traffic after the robot's run ended.", &S::late},
      {"truncated", "datagrams", "Longer than any valid datagram.", &S::truncated, kRefusal},
      {"unknown_robot", "datagrams", "No such robot id here.", &S::unknown_robot, kRefusal},
      {"wrong_session", "datagrams",
       "Not the active (or pending) session, or an answer to another HELLO.", &S::wrong_session,
       kRefusal},
      {"wrong_type", "datagrams", "A type this receiver never takes in this placement.",
       &S::wrong_type, kRefusal},
      {"replayed", "datagrams", "Seen before (the replay window).", &S::replayed, kRefusal},
      {"too_old", "datagrams", "Older than the replay window.", &S::too_old, kRefusal},
  }};
};
}  // namespace splitloop
