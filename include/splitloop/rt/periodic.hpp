#pragma once
// Real-time loops: the monotonic clock, periodic tasks on absolute deadlines
// (clock_nanosleep with TIMER_ABSTIME), their cycle statistics, and the
// process settings a real-time loop wants (SCHED_FIFO, locked memory, CPU
// affinity), applied where permitted.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "splitloop/core/time.hpp"

namespace splitloop::rt {

/// CLOCK_MONOTONIC [ns].
TimeNs now() noexcept;
/// CLOCK_REALTIME [ns], the clock of the kernel's receive timestamps (SO_TIMESTAMPNS).
TimeNs realtime_now() noexcept;
/// Sleeps until t (CLOCK_MONOTONIC, absolute; restarts on signals).
void sleep_until(TimeNs t) noexcept;

/// Durations in a fixed set of buckets (1 us wide to 1 ms, 10 us to 10 ms,
/// 100 us to 100 ms, then one overflow bucket): no allocation after construction.
class Histogram {
 public:
  Histogram();
  void add(TimeNs d) noexcept;
  std::uint64_t count() const noexcept { return count_; }
  TimeNs max() const noexcept { return max_; }
  double mean_ns() const noexcept {
    return count_ ? static_cast<double>(sum_) / static_cast<double>(count_) : 0.0;
  }
  /// Upper edge of the bucket holding the p-quantile (p in [0, 1]) [ns].
  TimeNs percentile(double p) const noexcept;
  std::int64_t sum_ns() const noexcept { return sum_; }
  /// For ascending `bounds` (each a bucket edge: a whole us below 1 ms, 10 us
  /// below 10 ms, 100 us below 100 ms), out[i] = how many values were below
  /// bounds[i]; beyond 100 ms only the values below 100 ms are resolved. One
  /// pass over the buckets; allocation-free.
  void cumulative(std::span<const TimeNs> bounds, std::span<std::uint64_t> out) const noexcept;
  /// Adds another histogram's values (shards of one server).
  void merge(const Histogram& o) noexcept;

 private:
  static constexpr int kBuckets = 1000 + 900 + 900 + 1;
  static int bucket(TimeNs d) noexcept;
  static TimeNs upper_edge(int b) noexcept;
  std::array<std::uint64_t, kBuckets> counts_{};
  std::uint64_t count_ = 0;
  TimeNs max_ = 0;
  std::int64_t sum_ = 0;
};

struct CycleStats {
  Histogram wakeup;   // actual wake - deadline
  Histogram compute;  // done() - wake
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;        // cycles that ended after the next deadline
  std::uint64_t missed_periods = 0;  // deadlines skipped to keep the phase
  /// Adds another loop's figures (shards of one server).
  void merge(const CycleStats& o) noexcept {
    wakeup.merge(o.wakeup);
    compute.merge(o.compute);
    cycles += o.cycles;
    overruns += o.overruns;
    missed_periods += o.missed_periods;
  }
};

class PeriodicTask {
 public:
  /// First deadline at `start` (default: one period from now).
  explicit PeriodicTask(TimeNs period, TimeNs start = 0);
  /// Sleeps until the next deadline and returns it (the cycle's nominal time).
  TimeNs wait() noexcept;
  /// The next deadline, for a loop that waits by other means (ppoll).
  TimeNs deadline() const noexcept { return deadline_; }
  /// For such a loop: if `now` has reached the deadline, starts the cycle
  /// (records the wake-up latency) and returns true; done() ends it.
  bool start_if_due(TimeNs now) noexcept;
  /// Ends the cycle: records its compute time; counts an overrun, and skips
  /// the deadlines already past, if it ran beyond the next one.
  void done() noexcept;
  const CycleStats& stats() const noexcept { return stats_; }
  TimeNs period() const noexcept { return period_; }

 private:
  TimeNs period_;
  TimeNs deadline_;
  TimeNs woke_ = 0;
  CycleStats stats_;
};

struct RtSettings {
  int priority = 0;  // SCHED_FIFO priority 1..99; 0 leaves the scheduler alone
  int cpu = -1;      // pin to this CPU; -1 leaves the affinity alone
  bool lock_memory = true;
  bool strict = false;  // any setting that cannot be applied is an error
};

struct RtReport {
  bool fifo = false, locked = false, pinned = false;
  std::vector<std::string> warnings;
};

/// Applies the settings to the calling thread/process. Where the system
/// refuses (no privilege, no such CPU), warns in the report, or throws
/// splitloop::Error in strict mode.
RtReport apply(const RtSettings& settings);

}  // namespace splitloop::rt
