#pragma once
// What one run leaves, whichever world ran it: the scenario it ran, its
// record (log and counters), what was measured from it, and how it went.

#include <string>

#include "splitloop/node/run_record.hpp"
#include "splitloop/results/metrics.hpp"
#include "splitloop/scenario/scenario.hpp"

namespace splitloop::results {

struct RunOutcome {
  scenario::Scenario scenario;
  node::RunRecord result;  // the log is empty when not kept
  Metrics metrics;
  double wall_s = 0.0;  // time this run took
  std::string error;    // set if the run could not be built (bad combination)
  /// The integrator the true plant used, and why when not the configured one.
  plant::Integrator plant_integrator = plant::Integrator::kRk4;
  std::string plant_note;
};

}  // namespace splitloop::results
