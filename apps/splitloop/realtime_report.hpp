#pragma once
// Shared by `rc`, `mc` and `loopback`: signals that stop a runtime, and the
// summaries they print and write.

#include <atomic>
#include <csignal>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "splitloop/experiment/deploy.hpp"
#include "splitloop/experiment/outputs.hpp"

namespace splitloop::app {

/// SIGINT / SIGTERM call `stop` (once installed, for the life of the process).
void on_stop_signal(std::function<void()> stop);

/// Prints the loud warning of a run without authentication.
void warn_unauthenticated(const char* who);

/// summary.json of one RC robot: the same form as `splitloop run`, plus the
/// real-time sections (link counters, round trip, safety events, cycles).
nlohmann::json rc_summary(const experiment::Scenario& sc, const node::RcRobotResult& r,
                          const node::RcRunResult& run, experiment::Metrics& metrics);

/// One human-readable paragraph per robot.
std::string rc_text(const experiment::Scenario& sc, const node::RcRobotResult& r,
                    const experiment::Metrics& m);

nlohmann::json mc_summary(const node::McRunResult& r);

}  // namespace splitloop::app
