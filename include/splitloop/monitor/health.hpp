#pragma once
// A running MC's or RC's health as ROS diagnostics have it
// (diagnostic_msgs/DiagnosticStatus): one status for the loop (each shard of
// an MC) and one per robot, each with a level, a one-line message and its
// figures as key-value pairs. A level says what changed since the previous
// report (deadline misses, samples that stopped, a safe state entered), so
// that a watcher sees a fault while it lasts, not forever after. The DDS
// bridge publishes them on /diagnostics; the rules are in docs/monitoring.md.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "splitloop/runtime/telemetry.hpp"

namespace splitloop::monitor {

struct Health {
  enum Level : std::uint8_t { kOk = 0, kWarn = 1, kError = 2, kStale = 3 };
  std::uint8_t level = kOk;
  std::string name;         // "<ns>/mc", "<ns>/mc/robot_7", "<ns>/rc/robot_7", ...
  std::string message;      // one line
  std::string hardware_id;  // the process's address
  std::vector<std::pair<std::string, std::string>> values;
};

/// An MC's (every shard's) health, report after report.
class McHealth {
 public:
  McHealth(std::vector<const runtime::McLive*> shards, std::string ns, std::string hardware_id);
  /// The statuses now: the loop of each shard, then each robot.
  std::vector<Health> report();

 private:
  struct Seen {
    std::uint64_t samples = 0, law_faults = 0, overruns = 0;
  };
  std::vector<const runtime::McLive*> shards_;
  std::string ns_, hardware_id_;
  std::vector<Seen> loops_, robots_;  // at the previous report
};

/// An RC's health, report after report.
class RcHealth {
 public:
  RcHealth(const runtime::RcLive& rc, std::string ns, std::string hardware_id);
  std::vector<Health> report();

 private:
  struct Seen {
    std::uint64_t samples = 0, safe_entries = 0, handovers = 0, overruns = 0;
  };
  const runtime::RcLive& rc_;
  std::string ns_, hardware_id_;
  Seen loop_;
  std::vector<Seen> robots_;
};

}  // namespace splitloop::monitor
