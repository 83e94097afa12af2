#pragma once
// The node side of goals at run time (docs/motion.md, "Goals at run time";
// the bytes: docs/wire-protocol.md, "Goals"): which GOAL datagrams a node
// takes. In this order: the header; the type (GOAL only); the tag under the
// robot's goal key (net::goal_key of the commander key: never a robot's
// PSK); the payload; freshness (the send time, the commander's
// CLOCK_REALTIME, within `freshness` of this node's, and not before this
// node started: answered `stale`); the commander's replay window (a
// sequence number seen before, or too old: refused silently). A goal that
// passes is the node's to apply; every answer is a GOAL_STATUS tagged under
// the same key, to the GOAL's source.
//
// Commanders are told apart by the header's session field (their random id).
// The node keeps the replay windows of kCommanders of them; a slot is
// reused only once its commander has been silent for longer than the
// freshness window (so no goal of its can still be fresh): with every slot
// in use a new commander is answered `busy`. Noexcept, allocation-free.

#include <array>
#include <cstdint>
#include <span>

#include "splitloop/core/counters.hpp"
#include "splitloop/link/receive_counters.hpp"
#include "splitloop/net/auth.hpp"

namespace splitloop::link {

/// Every datagram on the command port ends in exactly one of `received`'s
/// counters (accepted: handed to the node), `stale` or `busy`.
struct GoalCounters {
  ReceiveCounters received;          // by fate; `accepted` = `goals`
  std::uint64_t goals = 0;           // goals handed to the node (then accepted or refused by it)
  std::uint64_t stale = 0;           // answered `stale`
  std::uint64_t busy = 0;            // answered `busy`
  std::uint64_t answers = 0;         // GOAL_STATUS sent
  std::uint64_t streamed = 0;        // stream setpoints followed (of `goals`; never answered)
  std::uint64_t stream_dropped = 0;  // stream setpoints not followed: older than the last,
                                     // outside or passing a limit, safe state, other robot
};

}  // namespace splitloop::link

namespace splitloop {
template <>
struct CounterTable<link::GoalCounters> {
  using S = link::GoalCounters;
  static constexpr std::string_view group = "commands";
  static constexpr std::array<CounterRow<S>, 6> rows{{
      {"goals", "goals", "Goals handed to the node (then accepted or refused by it).", &S::goals},
      {"stale", "goals", "Goals answered stale.", &S::stale},
      {"busy", "goals", "Goals answered busy.", &S::busy},
      {"answers", "datagrams", "GOAL_STATUS answers sent.", &S::answers},
      {"streamed", "setpoints", "Stream setpoints followed.", &S::streamed},
      {"stream_dropped", "setpoints",
       "Stream setpoints not followed: older than the last, outside or passing a limit, in the "
       "safe state, or for another robot.",
       &S::stream_dropped},
  }};
};
}  // namespace splitloop

namespace splitloop::link {

class GoalServer {
 public:
  static constexpr int kCommanders = 16;
  /// `started` and every `now` below: this node's CLOCK_REALTIME [ns].
  GoalServer(const net::MacKey& commander_key, TimeNs freshness, TimeNs started) noexcept;

  enum class Verdict : std::uint8_t {
    kDrop,    // refused silently (counted)
    kAnswer,  // refused with an answer: `status.verdict` says why; call answer()
    kGoal,    // for the node: fill `status` (node::apply_goal), then answer()
  };
  /// One datagram from the command port. On kGoal / kAnswer, `h` is its
  /// header and `goal` its payload (kGoal).
  Verdict on_datagram(std::span<const std::uint8_t> d, TimeNs now, net::Header& h, net::Goal& goal,
                      net::GoalStatus& status) noexcept;
  /// Encodes the answer to the GOAL of header `h` (its robot, commander id
  /// and sequence echoed; `joints` the status's size). 0 if it does not fit.
  std::size_t answer(const net::Header& h, const net::GoalStatus& status, TimeNs now,
                     std::span<std::uint8_t> out) noexcept;
  const GoalCounters& counters() const noexcept { return counters_; }
  /// What the node did with a stream setpoint (counted; it is not answered).
  void count_stream(bool followed) noexcept {
    ++(followed ? counters_.streamed : counters_.stream_dropped);
  }

 private:
  struct Commander {
    std::uint64_t id = 0;  // 0: free
    TimeNs last = 0;       // its newest send time taken [ns]
    net::ReplayWindow window;
  };
  Commander* commander(std::uint64_t id, TimeNs now) noexcept;
  net::MacKey key_;
  TimeNs freshness_, started_;
  std::array<Commander, kCommanders> commanders_{};
  GoalCounters counters_;
};

}  // namespace splitloop::link
