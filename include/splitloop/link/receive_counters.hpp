#pragma once
// How every datagram a side received ended, by fate: what both sides' links
// count (docs/wire-protocol.md, "Counters"), what the runtimes publish.

#include <array>
#include <cstdint>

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
  std::uint64_t total() const noexcept;
  std::uint64_t refused_total() const noexcept { return total() - accepted - handshakes - late; }
};

}  // namespace splitloop::link
