#pragma once
// Live figures of a running MC or RC, for whoever watches from another
// thread (the metrics endpoint, the PlotJuggler stream: splitloop::monitor;
// the DDS bridge: splitloop::dds). The real-time loop publishes copies of
// its counters and histograms here (one robot per period, the loop's own
// every tenth period) and each robot's state every period (the MC: with
// every command it sends); readers never slow it down. Everything is a
// relaxed atomic with one writer: a reader sees each value whole, and the
// values of one robot may be up to a round of publishing apart. A robot's
// state goes through a sequence lock, so that a reader gets one period's
// q, v, q_d and u together. Allocated once, before the loop.

#include <array>
#include <atomic>
#include <cstdint>
#include <vector>

#include <tuple>

#include "splitloop/core/counters.hpp"
#include "splitloop/core/types.hpp"
#include "splitloop/link/mc_link.hpp"
#include "splitloop/link/rc_link.hpp"
#include "splitloop/link/receive_counters.hpp"
#include "splitloop/net/wire.hpp"
#include "splitloop/node/nodes.hpp"
#include "splitloop/rt/periodic.hpp"
#include "splitloop/runtime/robot_counters.hpp"

namespace splitloop::runtime {

/// A value one thread writes and any thread reads.
class LiveValue {
 public:
  void set(std::uint64_t v) noexcept { v_.store(v, std::memory_order_relaxed); }
  std::uint64_t get() const noexcept { return v_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint64_t> v_{0};
};

/// A latency histogram as Prometheus has it: cumulative counts at fixed bounds.
class LiveHistogram {
 public:
  static constexpr std::array<TimeNs, 13> kBounds = {
      10'000,    25'000,    50'000,     100'000,    250'000,    500'000,    1'000'000,
      2'500'000, 5'000'000, 10'000'000, 25'000'000, 50'000'000, 100'000'000};
  /// Writer: copies `h` (one pass over its buckets).
  void publish(const rt::Histogram& h) noexcept;
  /// How many values were below kBounds[i].
  std::uint64_t below(std::size_t i) const noexcept {
    return below_[i].load(std::memory_order_relaxed);
  }
  std::uint64_t count() const noexcept { return count_.get(); }
  double sum_seconds() const noexcept {
    return static_cast<double>(sum_ns_.load(std::memory_order_relaxed)) * 1e-9;
  }

 private:
  std::array<std::atomic<std::uint64_t>, kBounds.size()> below_{};
  LiveValue count_;
  std::atomic<std::int64_t> sum_ns_{0};
};

/// A counters struct S, live: one value per row of its table
/// (core/counters.hpp), in the table's order.
template <typename S>
class LiveCounters {
 public:
  using Struct = S;
  void publish(const S& s) noexcept {
    for (std::size_t i = 0; i < values_.size(); ++i)
      values_[i].set(s.*CounterTable<S>::rows[i].member);
  }
  std::uint64_t get(std::size_t row) const noexcept { return values_[row].get(); }
  /// The value of one member (a row of the table).
  std::uint64_t get(std::uint64_t S::*member) const noexcept {
    for (std::size_t i = 0; i < values_.size(); ++i)
      if (CounterTable<S>::rows[i].member == member) return values_[i].get();
    return 0;
  }

 private:
  std::array<LiveValue, counter_count<S>()> values_;
};

/// ReceiveCounters, live: every datagram's fate.
struct LiveReceive {
  LiveCounters<link::ReceiveCounters> counters;         // the table's rows
  std::array<LiveValue, net::kWireErrorCount> refused;  // by net::WireError
  void publish(const link::ReceiveCounters& c) noexcept;
  std::uint64_t get(std::uint64_t link::ReceiveCounters::*m) const noexcept {
    return counters.get(m);
  }
  /// Every refusal, whatever its reason (link::ReceiveCounters::refused_total).
  std::uint64_t refused_total() const noexcept;
};

/// A periodic loop's figures (rt::CycleStats).
struct LiveLoop {
  LiveValue cycles, overruns, missed_periods;
  LiveHistogram wakeup, compute;
  void publish(const rt::CycleStats& s) noexcept;
};

/// One period of one robot: as the RC saw it, or as the MC saw its sample.
struct StateSnapshot {
  double t = 0;  // RC: experiment clock; MC: the sample's time, RC clock [s]
  int n = 0;
  std::array<double, kMaxJoints> q{}, v{};      // measured position, estimated velocity
  std::array<double, kMaxJoints> q_ref{}, u{};  // reference (RC only), torque
  bool has_u = true;           // the MC knows the torque only when it computes it (central)
  double command_age_ms = -1;  // -1: no command applied (or unknown: MC)
  bool safe = false;           // in the safe state (MC: as the sample says)
};

/// The newest StateSnapshot behind a sequence lock: the writer never waits,
/// a reader retries while a write is under way.
class LiveState {
 public:
  void publish(const StateSnapshot& s) noexcept;
  /// False until the first publish (or if every retry met a write).
  bool read(StateSnapshot& out) const noexcept;

 private:
  std::atomic<std::uint32_t> seq_{0};  // odd while a write is under way
  std::atomic<double> t_{0}, age_{0};
  std::atomic<int> n_{0};
  std::atomic<bool> safe_{false}, has_u_{false};
  std::array<std::atomic<double>, kMaxJoints> q_{}, v_{}, q_ref_{}, u_{};
};

/// One MC robot's figures: its counters by table (`kGroups`: what the
/// metrics endpoint and the health show, each group's rows in order).
struct McRobotLive {
  std::uint32_t robot_id = 0;
  LiveReceive received;
  LiveCounters<McRobotCounters> robot;
  LiveCounters<link::McLinkCounters> link;
  LiveCounters<node::McCounters> node;
  static constexpr auto kGroups =
      std::make_tuple(&McRobotLive::robot, &McRobotLive::link, &McRobotLive::node);
  LiveHistogram service;  // a sample's kernel arrival to its command sent
  LiveState state;        // the newest sample answered (and central's torque)
};

struct McLive {
  explicit McLive(std::size_t n) : robots(n) {}
  LiveLoop loop;
  LiveReceive unrouted;
  std::vector<McRobotLive> robots;  // in the order of McRuntimeConfig::robots
};

struct RcRobotLive {
  std::uint32_t robot_id = 0;
  /// Which joints are prismatic (set before the run): their errors are
  /// shown in mm, the others' in degrees.
  std::array<bool, kMaxJoints> prismatic{};
  LiveReceive received;
  LiveCounters<RcRobotCounters> robot;
  LiveCounters<link::RcLinkCounters> link;
  LiveCounters<node::RcCounters> node;
  LiveCounters<node::SafetyCounters> safety;
  static constexpr auto kGroups = std::make_tuple(&RcRobotLive::robot, &RcRobotLive::link,
                                                  &RcRobotLive::node, &RcRobotLive::safety);
  LiveHistogram round_trip;  // a sample sent to its command's kernel arrival
  LiveState state;
  /// The run's first period's state, kept: a watcher that samples `state`
  /// at its own rate would miss the start, where the largest error often is.
  LiveState first;
};

struct RcLive {
  explicit RcLive(std::size_t n) : robots(n) {}
  LiveLoop loop;
  LiveReceive unrouted;
  std::vector<RcRobotLive> robots;  // in the order of RcRuntimeConfig::robots
};

}  // namespace splitloop::runtime
