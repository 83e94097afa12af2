#pragma once
// Parameter sweeps: a base scenario, one or more axes (a key and its values),
// several seeds per point. Every combination of axis values is a point; every
// point runs once per seed; all runs go through run_batch (both cores).
//
// Axis syntax (the --set of `splitloop sweep`):
//   network.t_max_ms=0:10:200     from:step:to, inclusive
//   placement=central,split       a list
//   controller.beta=10            one value

#include <nlohmann/json.hpp>
#include <string>

#include <yaml-cpp/yaml.h>
#include <vector>

#include "splitloop/study/runner.hpp"

namespace splitloop::study {

struct SweepAxis {
  std::string key;
  std::vector<std::string> values;  // YAML text, applied with scenario::set_path
};
/// Parses an axis; throws splitloop::Error naming the problem.
SweepAxis parse_axis(const std::string& text);

struct SweepPoint {
  std::vector<std::string> values;        // one per axis
  std::vector<results::RunOutcome> runs;  // one per seed
  Vec mean_rms_deg, mean_rms_settled_deg, mean_max_abs_deg;
  std::size_t failed = 0;   // runs that could not be built or were not finite
  std::size_t tripped = 0;  // runs whose RC guard tripped (their RMS is in the means)
};

struct SweepResult {
  std::vector<dynamics::JointType> types;  // the arm's joints (their errors' units)
  std::vector<SweepAxis> axes;
  std::vector<SweepPoint> points;
  double wall_s = 0.0;
  std::size_t runs = 0;
};

struct SweepOptions {
  int seeds = 5;
  std::uint64_t first_seed = 1;
  std::vector<scenario::Override> fixed;  // applied to every run before the axes
  BatchOptions batch;
};

/// `--set key=values` texts as a sweep: keys with several values are its
/// axes, keys with one value fixed overrides (into options.fixed). Throws
/// splitloop::Error when there is no axis.
std::vector<SweepAxis> sweep_axes(const std::vector<std::string>& sets, SweepOptions& options);

/// The scenarios of a sweep of the scenario file `base`, in point-major,
/// seed-minor order.
std::vector<scenario::Scenario> sweep_scenarios(const std::string& base,
                                                const std::vector<SweepAxis>& axes,
                                                const SweepOptions& options);

SweepResult run_sweep(const std::string& base, const std::vector<SweepAxis>& axes,
                      const SweepOptions& options);
/// The same for a scenario given as YAML (a program's, e.g. Python's dict):
/// `source` names it in errors, and its relative paths are read from the
/// current folder when it is "".
std::vector<scenario::Scenario> sweep_scenarios(const YAML::Node& base, const std::string& source,
                                                const std::vector<SweepAxis>& axes,
                                                const SweepOptions& options);
SweepResult run_sweep(const YAML::Node& base, const std::string& source,
                      const std::vector<SweepAxis>& axes, const SweepOptions& options);

/// sweep.json: the axes, and per point its values, the mean RMS (whole run,
/// settled, max |e|), the per-seed RMS, failures, stable seeds, safe
/// periods, the oldest command, and the first seed's link and eq. 14 figures.
nlohmann::json sweep_json(const SweepResult& sweep);
/// A run that stayed stable: built, finite, max |e| below 5 deg.
bool stable(const results::RunOutcome& run);
/// Over a point's seeds: the mean number of periods the RC spent in its safe
/// state, and the oldest n^ (or u) it applied [ms].
double mean_safe_periods(const SweepPoint& p);
double oldest_command_ms(const SweepPoint& p);

/// Mean over runs that finished (finite); NaN-free.
Vec mean_of(const std::vector<results::RunOutcome>& runs, Vec results::Metrics::*field);

}  // namespace splitloop::study
