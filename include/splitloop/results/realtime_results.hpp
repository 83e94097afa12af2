#pragma once
// What the real-time processes leave: the RC's summary.json per robot (the
// form of `splitloop run`, plus the link, round-trip, safety and cycle
// sections), the MC's mc.json, the text both print, and the loopback's
// merge of the two sides (each knows half of each link).

#include <nlohmann/json.hpp>
#include <string>

#include "splitloop/results/metrics.hpp"
#include "splitloop/runtime/mc_runtime.hpp"
#include "splitloop/runtime/rc_runtime.hpp"
#include "splitloop/scenario/scenario.hpp"

namespace splitloop::results {

/// summary.json of one RC robot; `metrics` gets what was computed.
nlohmann::json rc_summary(const scenario::Scenario& sc, const runtime::RcRobotResult& r,
                          const runtime::RcRunResult& run, Metrics& metrics);
/// One human-readable paragraph per robot.
std::string rc_text(const scenario::Scenario& sc, const runtime::RcRobotResult& r,
                    const Metrics& m);

nlohmann::json mc_summary(const runtime::McRunResult& r);
/// One line for the whole MC run.
std::string mc_text(const runtime::McRunResult& r);

/// The loopback's summary: the RC's (robot 1), with the halves of each link
/// only the MC knows (samples delivered or stale at the MC, commands it sent
/// or lost) and the MC's summary under "mc".
nlohmann::json merge_loopback(nlohmann::json rc, const nlohmann::json& mc);

/// Central: the MC's s and y (its law log, by sample time) written into the
/// RC's log, whose s and y columns are NaN there. Returns the rows filled.
std::size_t merge_law_log(node::RunLog& rc_log, const runtime::McLawLog& mc_law);
/// The same from the MC's law.csv.
std::size_t merge_law_csv(node::RunLog& rc_log, const std::string& law_csv);
void write_law_csv(const std::string& path, const runtime::McLawLog& law);

// ---- the folders a real run leaves (docs/realtime.md, "What a run leaves")

/// Where a robot's files go in a node's output folder `out`: `out` itself
/// when the node serves one robot, else out/robot_<id>.
std::string robot_dir(const std::string& out, std::uint32_t robot_id, std::size_t robots);
/// An MC's: mc.json, and each central robot's law.csv (s and y of its law).
void write_mc_results(const std::string& out, const runtime::McRunResult& r);
/// An RC's: each robot's summary.json (the first's log.csv beside it) and,
/// with several robots, fleet.json. `scenarios`: each robot's, in order.
/// Returns each robot's metrics (what the summaries say), in order.
std::vector<Metrics> write_rc_results(const std::string& out,
                                      const std::vector<scenario::Scenario>& scenarios,
                                      const runtime::RcRunResult& r);

}  // namespace splitloop::results
