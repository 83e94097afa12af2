#pragma once
// What runs leave on disk: a CSV log (a `t` column first, one column per
// signal and joint: PlotJuggler and pandas read it as is) and summary.json.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "splitloop/core/counters.hpp"
#include "splitloop/link/goal_server.hpp"
#include "splitloop/results/run_outcome.hpp"
#include "splitloop/rt/periodic.hpp"
#include "splitloop/runtime/path_inbox.hpp"
#include "splitloop/runtime/transport.hpp"

namespace splitloop::results {

/// Columns: t, qd_i, q_i, [qm_i,] e_deg_i, u_i, [tau_i,] s_i, y_i (i = 1..n),
/// age_ms; qm and tau only when the log holds them (docs/scenarios.md).
void write_csv(const std::string& path, const node::RunLog& log);

/// One column of log.csv: its name, and its values, either in the log itself
/// (data[k * stride] for row k: no copy) or derived from it (`computed`).
struct LogColumn {
  std::string name;
  const double* data = nullptr;
  std::size_t stride = 1;
  std::vector<double> computed;  // e_deg_i: (qd - q) in degrees
  bool time_like = false;        // t, age_ms: written with 4 decimals
  double at(std::size_t k) const { return computed.empty() ? data[k * stride] : computed[k]; }
};
/// The columns of log.csv, in its order, with its names (write_csv writes
/// them; the Python bindings hand them out as numpy arrays).
std::vector<LogColumn> log_columns(const node::RunLog& log);

/// A CSV file of numbers under a header of unique column names.
struct Table {
  std::string file;
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;  // one per name, all of rows() values
  std::size_t rows() const noexcept { return columns.empty() ? 0 : columns.front().size(); }
  /// Index of the column called `name`, or -1.
  int find(const std::string& name) const noexcept;
  /// How many columns block_1, block_2, ... there are in a row from 1.
  int joints(const std::string& block) const noexcept;
  /// Columns name_1 .. name_n, row-major into `out`; false if there is no
  /// name_1; throws splitloop::Error if name_1 is there and another is not.
  bool block(const std::string& name, int n, std::vector<double>& out) const;
};
inline constexpr std::uintmax_t kMaxTableBytes = std::uintmax_t{1} << 30;  // 1 GiB
/// A run log has 11 columns per joint at most: 4096 is room for any, and a
/// bound on what a header can make the reader do.
inline constexpr std::size_t kMaxTableColumns = 4096;
/// Reads any such file; throws splitloop::Error naming the file, the line,
/// the column and what was found (a non-number, a short row, a repeated name).
Table read_table(const std::string& path);

/// A run's log back (by column name; e_deg is derived, not read): t, qd, q
/// and u are required; qm and tau stay empty, s and y NaN and age_ms -1 where
/// their columns are missing.
node::RunLog read_csv(const std::string& path);

nlohmann::json to_json(const Vec& v);
nlohmann::json to_json(const Metrics& m);
/// Per-joint values under the key of each joint's kind: all of `v` under
/// `revolute_key` for an arm of revolute joints only; otherwise each kind's
/// joints under its own key (`prismatic_key` for the prismatic ones: their
/// mm, N, ...) and null at the other kind's places, so that every key says
/// its unit and the indices stay the joints'.
void put_per_kind(nlohmann::json& j, const std::string& revolute_key,
                  const std::string& prismatic_key, const Vec& v,
                  const std::vector<dynamics::JointType>& types);
/// The values put_per_kind wrote, back in one vector.
Vec get_per_kind(const nlohmann::json& j, const std::string& revolute_key,
                 const std::string& prismatic_key, const std::vector<dynamics::JointType>& types);
/// Tracking errors for people: "[deg] 0.0081 / 0.0139 / 0.0163" for an arm
/// of one kind, "0.0081 deg / 0.0139 deg / 0.28 mm / 0.018 deg" otherwise.
std::string errors_text(const Vec& v, const std::vector<dynamics::JointType>& types,
                        int precision = 4);
/// The scenario's identity: what a results table needs to tell runs apart.
nlohmann::json describe(const scenario::Scenario& s);
/// describe() + metrics + run facts.
nlohmann::json summary_json(const RunOutcome& run);

/// A counters struct as a JSON object: every row of its table
/// (core/counters.hpp), name: value, in the table's order.
template <typename S>
nlohmann::json counters_json(const S& s) {
  nlohmann::json j = nlohmann::json::object();
  for_each_counter(
      s, [&](const CounterRow<S>& row, std::uint64_t v) { j[std::string(row.name)] = v; });
  return j;
}
/// counters_json(s) into `j`: at its top level, or under the table's group.
template <typename S>
void put_counters(nlohmann::json& j, const S& s) {
  nlohmann::json& to = CounterTable<S>::group.empty() ? j : j[std::string(CounterTable<S>::group)];
  for_each_counter(
      s, [&](const CounterRow<S>& row, std::uint64_t v) { to[std::string(row.name)] = v; });
}
/// "name 3, other 0" for every row of s's table: the final print.
template <typename S>
std::string counters_text(const S& s) {
  std::string out;
  for_each_counter(s, [&](const CounterRow<S>& row, std::uint64_t v) {
    out += (out.empty() ? "" : ", ") + std::string(row.name) + " " + std::to_string(v);
  });
  return out;
}

/// Real-time results.
nlohmann::json to_json(
    const rt::Histogram& h);  // ns -> {count, mean_us, p50_us, p99_us, p999_us, max_us}
nlohmann::json to_json(const rt::CycleStats& c);
nlohmann::json to_json(const rt::RtReport& r);
nlohmann::json to_json(const link::ReceiveCounters& c);
/// A command port's counters (docs/motion.md): received by fate, goals, answers.
nlohmann::json to_json(const link::GoalCounters& c);
/// Timed paths' counters (ROS 2 JointTrajectory; docs/motion.md): received,
/// invalid, replaced, followed, and the loop's verdicts by name.
nlohmann::json to_json(const runtime::PathCounters& c);
nlohmann::json to_json(const node::SafetyCounters& c);
/// Each entry into the safe state and each exit: t_s, event (safe /
/// resumed), reason (why it tripped; for an exit, the trip it ended).
nlohmann::json safety_events_json(const node::RunRecord& r);
/// The same in words, one line per trip: when, why, whether and when it
/// resumed and on what; "" when the guard never tripped. `indent` starts
/// each line. What every command that runs a robot prints.
std::string safety_text(const node::RunRecord& r, const node::SafetyConfig& safety,
                        const std::string& indent = "  ");

/// Writes text to a file; throws splitloop::Error naming the path if it cannot.
void write_file(const std::string& path, const std::string& text);
/// Creates a folder (and parents); throws splitloop::Error if it cannot.
void make_dirs(const std::string& path);

}  // namespace splitloop::results
