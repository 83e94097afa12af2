#pragma once
// Runs scenarios in virtual time: builds the run from a Scenario
// (system.hpp), runs the co-simulation, and measures it. Many scenarios run
// on a pool of threads.

#include <functional>
#include <string>
#include <vector>

#include "splitloop/experiment/metrics.hpp"
#include "splitloop/experiment/scenario.hpp"

namespace splitloop::experiment {

struct RunOutcome {
  Scenario scenario;
  node::RunRecord result;  // the log is empty when not kept
  Metrics metrics;
  double wall_s = 0.0;  // time this run took
  std::string error;    // set if the run could not be built (bad combination)
  /// The integrator the true plant used, and why when not the configured one.
  plant::Integrator plant_integrator = plant::Integrator::kRk4;
  std::string plant_note;
};

/// Builds and runs one scenario. Throws splitloop::Error on a scenario that
/// cannot be built.
RunOutcome run_scenario(const Scenario& scenario, bool keep_log = true);

struct BatchOptions {
  int threads = 0;  // 0: one per core
  bool keep_logs = false;
  /// If set, decides per scenario index whether its log is kept (overrides keep_logs).
  std::function<bool(std::size_t index)> keep_log;
  /// Called after each run (from the worker threads, serialised).
  std::function<void(std::size_t done, std::size_t total)> progress;
};

/// Runs all scenarios; outcomes in the same order. A scenario that fails to
/// build gives an outcome with `error` set instead of stopping the batch.
std::vector<RunOutcome> run_batch(const std::vector<Scenario>& scenarios,
                                  const BatchOptions& options = {});

}  // namespace splitloop::experiment
