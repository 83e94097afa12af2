#include "splitloop/experiment/runner.hpp"

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/urdf.hpp"

namespace splitloop::experiment {

std::unique_ptr<plant::SimulatedRobot> make_plant(const Scenario& sc,
                                                  const dynamics::Model& identified) {
  const int n = identified.nv();
  plant::UncertaintyProfile unc = sc.uncertainty;
  unc.seed = Rng::derive(sc.seed, 10);
  plant::PlantConfig pc = sc.plant;
  pc.seed = Rng::derive(sc.seed, 11);
  if (sc.random_quantisation_offset) {
    Rng rng(Rng::derive(sc.seed, 12));
    pc.quantisation_offset = Vec(n);
    for (int i = 0; i < n; ++i) pc.quantisation_offset[i] = rng.uniform();
  }
  const control::Reference reference(sc.reference);
  control::ReferenceSample r0;
  reference.sample(0, r0);
  Vec q0 = r0.q, v0 = Vec::Zero(n);
  if (sc.start == Start::kOnReference) v0 = r0.v;
  if (sc.start == Start::kExplicit) q0 = sc.q0;
  return std::make_unique<plant::SimulatedRobot>(
      dynamics::Model(plant::perturb(identified.spec(), unc)), pc, q0, v0);
}

control::ControllerConfig controller_config(const Scenario& sc, const dynamics::Model& identified,
                                            TimeNs period) {
  control::ControllerConfig cc;
  cc.identified = &identified;
  cc.reference = sc.reference;
  cc.law = sc.law;
  cc.dt = to_seconds(period);
  cc.sign_smoothing = sc.sign_smoothing;
  cc.friction_on_rc = sc.friction_on_rc;
  return cc;
}

RunOutcome run_scenario(const Scenario& sc, bool keep_log) {
  const auto start = std::chrono::steady_clock::now();
  const dynamics::Model identified = dynamics::load_urdf(sc.urdf);
  const std::unique_ptr<plant::SimulatedRobot> robot = make_plant(sc, identified);
  const node::Timing& timing = sc.active_timing();
  const control::ControllerConfig cc = controller_config(sc, identified, timing.rc_period);

  node::RcNode rc({sc.placement, cc, sc.estimator, sc.safety});
  std::unique_ptr<node::McNode> mc;
  if (sc.placement != node::Placement::kLocal) {
    mc = std::make_unique<node::McNode>(node::McNodeConfig{
        sc.placement, controller_config(sc, identified, timing.mc_period), sc.safety.rejoin_s});
  }

  node::CosimConfig cfg;
  cfg.placement = sc.placement;
  cfg.timing = timing;
  cfg.uplink = sc.uplink;
  cfg.downlink = sc.downlink;
  cfg.seed = Rng::derive(sc.seed, 13);
  cfg.duration = from_seconds(sc.duration_s);
  cfg.log_period = from_seconds(1.0 / sc.log_rate_hz);
  cfg.reference = sc.reference;
  cfg.diagnose_model_term = sc.diagnose_model_term;

  RunOutcome out;
  out.scenario = sc;
  out.result = node::run_cosim(cfg, *robot, rc, mc.get());
  out.metrics = compute_metrics(out.result, sc.settling_s);
  if (!keep_log) out.result.log = {};
  out.result.tick_age_ms = {};
  out.result.model_term_error = {};
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

std::vector<RunOutcome> run_batch(const std::vector<Scenario>& scenarios,
                                  const BatchOptions& options) {
  std::vector<RunOutcome> outcomes(scenarios.size());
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

}  // namespace splitloop::experiment
