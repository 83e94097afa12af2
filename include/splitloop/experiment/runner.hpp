#pragma once
// Runs scenarios in virtual time: builds the identified model, the true
// plant, the RC and MC nodes and the co-simulation from a Scenario, runs
// it, and measures it. Many scenarios run on a pool of threads.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "splitloop/experiment/metrics.hpp"
#include "splitloop/experiment/scenario.hpp"
#include "splitloop/plant/simulated_robot.hpp"

namespace splitloop::experiment {

/// The building blocks every run takes from a Scenario, shared by the
/// co-simulation and the real RC and MC (deploy.hpp), so that a loopback run
/// and its virtual-time twin drive the same plant and the same controller.
///
/// The true plant: `identified` with the scenario's parameter errors, its
/// sensor and start state, every random draw derived from the scenario seed.
std::unique_ptr<plant::SimulatedRobot> make_plant(const Scenario& sc,
                                                  const dynamics::Model& identified);
/// The controller of a node running at `period` on the identified model
/// (which must outlive the configuration).
control::ControllerConfig controller_config(const Scenario& sc, const dynamics::Model& identified,
                                            TimeNs period);

struct RunOutcome {
  Scenario scenario;
  node::CosimResult result;  // the log is empty when not kept
  Metrics metrics;
  double wall_s = 0.0;  // time this run took
  std::string error;    // set if the run could not be built (bad combination)
};

/// Builds and runs one scenario. Throws splitloop::Error on a scenario that
/// cannot be built (e.g. friction too stiff for the plant's substep).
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
