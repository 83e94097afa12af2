#pragma once
// Runs scenarios in virtual time: builds the run from a Scenario
// (system.hpp), runs the co-simulation, and measures it. Many scenarios run
// on a pool of threads.

#include <functional>
#include <string>
#include <vector>

#include "splitloop/results/run_outcome.hpp"
#include "splitloop/scenario/scenario.hpp"

namespace splitloop::study {

/// Builds and runs one scenario. Throws splitloop::Error on a scenario that
/// cannot be built.
results::RunOutcome run_scenario(const scenario::Scenario& scenario, bool keep_log = true);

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
std::vector<results::RunOutcome> run_batch(const std::vector<scenario::Scenario>& scenarios,
                                           const BatchOptions& options = {});

}  // namespace splitloop::study
