#include "splitloop/study/runner.hpp"

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "splitloop/core/error.hpp"
#include "splitloop/scenario/system.hpp"

namespace splitloop::study {

results::RunOutcome run_scenario(const scenario::Scenario& sc, bool keep_log) {
  const auto start = std::chrono::steady_clock::now();
  const std::unique_ptr<plant::SimulatedRobot> robot = scenario::make_plant(sc);
  node::RcNode rc(scenario::rc_node_config(sc));
  std::vector<std::unique_ptr<node::McNode>> mcs;  // one per replica
  std::vector<node::McNode*> replicas;
  if (sc.placement != node::Placement::kLocal)
    for (int r = 0; r < sc.replicas; ++r) {
      mcs.push_back(std::make_unique<node::McNode>(scenario::mc_node_config(sc)));
      replicas.push_back(mcs.back().get());
    }

  results::RunOutcome out;
  out.scenario = sc;
  out.result = cosim::run_cosim(scenario::cosim_config(sc), *robot, rc, replicas);
  out.metrics = results::compute_metrics(out.result, sc.settling_s);
  out.plant_integrator = robot->integrator();
  out.plant_note = robot->integrator_note();
  if (!keep_log) out.result.log = {};
  out.result.tick_age_ms = {};
  out.result.model_term_error = {};
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

std::vector<results::RunOutcome> run_batch(const std::vector<scenario::Scenario>& scenarios,
                                           const BatchOptions& options) {
  std::vector<results::RunOutcome> outcomes(scenarios.size());
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mutex;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const auto threads = static_cast<std::size_t>(options.threads > 0 ? options.threads : cores);
  const auto work = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < scenarios.size();) {
      try {
        outcomes[i] =
            run_scenario(scenarios[i], options.keep_log ? options.keep_log(i) : options.keep_logs);
      } catch (const std::exception& e) {
        outcomes[i].scenario = scenarios[i];
        outcomes[i].error = e.what();
      }
      const std::lock_guard<std::mutex> lock(mutex);
      ++done;
      if (options.progress) options.progress(done, scenarios.size());
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < std::min(threads, scenarios.size()); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return outcomes;
}

}  // namespace splitloop::study
