#pragma once
// What runs leave on disk: a CSV log (a `t` column first, one column per
// signal and joint: PlotJuggler and pandas read it as is) and summary.json.

#include <nlohmann/json.hpp>
#include <string>

#include "splitloop/experiment/runner.hpp"
#include "splitloop/node/link.hpp"
#include "splitloop/rt/periodic.hpp"

namespace splitloop::experiment {

/// Columns: t, qd_i, q_i, e_deg_i, u_i, s_i, y_i (i = 1..n), age_ms.
void write_csv(const std::string& path, const node::RunLog& log);
/// Reads such a file back (the e_deg columns are derived, not read); throws
/// splitloop::Error naming the file, the line and what was found.
node::RunLog read_csv(const std::string& path);

nlohmann::json to_json(const Vec& v);
nlohmann::json to_json(const Metrics& m);
/// The scenario's identity: what a results table needs to tell runs apart.
nlohmann::json describe(const Scenario& s);
/// describe() + metrics + run facts.
nlohmann::json summary_json(const RunOutcome& run);

/// Real-time results.
nlohmann::json to_json(
    const rt::Histogram& h);  // ns -> {count, mean_us, p50_us, p99_us, p999_us, max_us}
nlohmann::json to_json(const rt::CycleStats& c);
nlohmann::json to_json(const rt::RtReport& r);
nlohmann::json to_json(const node::ReceiveCounters& c);
nlohmann::json to_json(const node::SafetyCounters& c);

/// Writes text to a file; throws splitloop::Error naming the path if it cannot.
void write_file(const std::string& path, const std::string& text);
/// Creates a folder (and parents); throws splitloop::Error if it cannot.
void make_dirs(const std::string& path);

}  // namespace splitloop::experiment
