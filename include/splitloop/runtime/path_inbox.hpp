#pragma once
// Timed paths (ROS 2 JointTrajectory messages, docs/motion.md "ROS 2") from
// another thread into the control loop: the DDS bridge posts each message's
// path, the loop takes the newest at its next period. A triple buffer: the
// writer never waits for the loop and the loop never waits for the writer
// (one atomic exchange each); a path posted over one not yet taken replaces
// it (counted), as a new JointTrajectory replaces the one before. Its three
// slots are allocated once, before the loop.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>

#include "splitloop/core/counters.hpp"
#include "splitloop/core/time.hpp"
#include "splitloop/motion/path.hpp"
#include "splitloop/net/messages.hpp"

namespace splitloop::runtime {

/// What became of the paths one robot was sent.
struct PathCounters {
  std::uint64_t received = 0;  // messages on the topic
  std::uint64_t invalid = 0;   // refused where they were received (names, sizes, times, limits)
  std::uint64_t replaced = 0;  // replaced by a newer one before the loop took them
  std::array<std::uint64_t, net::kGoalVerdictCount> verdicts{};  // the loop's, by net::GoalVerdict
};

}  // namespace splitloop::runtime

namespace splitloop {
template <>
struct CounterTable<runtime::PathCounters> {
  using S = runtime::PathCounters;
  static constexpr std::string_view group = "trajectories";
  static constexpr std::array<CounterRow<S>, 3> rows{{
      {"received", "messages", "JointTrajectory messages on the topic.", &S::received},
      {"invalid", "messages",
       "Messages refused where they were received (names, sizes, times, limits).", &S::invalid},
      {"replaced", "messages", "Paths replaced by a newer one before the loop took them.",
       &S::replaced},
  }};
};
}  // namespace splitloop

namespace splitloop::runtime {

class PathInbox {
 public:
  PathInbox();

  // ---- the writer (one thread)
  /// Posts `path`, its t = 0 at `start_realtime` on CLOCK_REALTIME [ns]
  /// (0: when the loop takes it).
  void post(const motion::TimedPath& path, TimeNs start_realtime) noexcept;
  /// A message refused before it was posted.
  void refused() noexcept { bump(invalid_); }
  void received() noexcept { bump(received_); }

  // ---- the loop
  /// The newest path posted since the last take (nullptr: none).
  const motion::TimedPath* take(TimeNs& start_realtime) noexcept;
  /// What the node made of it.
  void verdict(net::GoalVerdict v) noexcept { bump(verdicts_[static_cast<std::size_t>(v)]); }

  /// Any thread.
  PathCounters counters() const noexcept;

 private:
  struct Slot {
    motion::TimedPath path;
    TimeNs start_realtime = 0;
  };
  static constexpr std::uint32_t kFresh = 4;  // beside the slot index (0..2)
  static void bump(std::atomic<std::uint64_t>& c) noexcept {
    c.store(c.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);  // one writer
  }
  std::array<std::unique_ptr<Slot>, 3> slots_;
  std::uint32_t back_ = 0, front_ = 2;    // the writer's slot, the loop's slot
  std::atomic<std::uint32_t> middle_{1};  // the slot in between, | kFresh when posted
  std::atomic<std::uint64_t> received_{0}, invalid_{0}, replaced_{0};
  std::array<std::atomic<std::uint64_t>, net::kGoalVerdictCount> verdicts_{};
};

}  // namespace splitloop::runtime
