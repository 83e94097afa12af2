#include "splitloop/scenario/system.hpp"

#include "splitloop/core/error.hpp"
#ifdef SPLITLOOP_WITH_MUJOCO
#include "splitloop/mujoco/mujoco_physics.hpp"
#endif

namespace splitloop::scenario {

std::uint64_t seed_of(const Scenario& sc, Stream stream, std::uint32_t robot_id) {
  const std::uint64_t s = Rng::derive(sc.seed, static_cast<std::uint64_t>(stream));
  return robot_id == 0 ? s : Rng::derive(s, robot_id);
}

std::uint64_t plant_parameter_seed(const Scenario& sc) {
  return sc.plant_seed ? *sc.plant_seed : seed_of(sc, Stream::kPlantParameters);
}

std::unique_ptr<plant::SimulatedRobot> make_plant(const Scenario& sc) {
  const dynamics::Model& truth = *sc.plant_model;  // the true robot before the profile
  const int n = truth.nv();
  plant::UncertaintyProfile unc = sc.uncertainty;
  unc.seed = plant_parameter_seed(sc);
  plant::PlantConfig pc = sc.plant;
  pc.seed = seed_of(sc, Stream::kSensorNoise);
  if (sc.random_quantisation_offset) {
    Rng rng(seed_of(sc, Stream::kQuantisationOffset));
    pc.quantisation_offset = Vec(n);
    for (int i = 0; i < n; ++i) pc.quantisation_offset[i] = rng.uniform();
  }
  const control::Reference reference(sc.reference);
  control::ReferenceSample r0;
  reference.sample(0, r0);
  Vec q0 = r0.q, v0 = Vec::Zero(n);
  if (sc.start == Start::kOnReference) v0 = r0.v;
  if (sc.start == Start::kExplicit) q0 = sc.q0;
  dynamics::ModelSpec spec = plant::perturb(truth.spec(), unc);
  std::unique_ptr<plant::ExternalPhysics> physics;
#ifdef SPLITLOOP_WITH_MUJOCO
  if (sc.engine == Scenario::Engine::kMujoco)
    physics = mujoco::make_physics(spec, pc.integrator, pc.end_stops);
#endif
  return std::make_unique<plant::SimulatedRobot>(dynamics::Model(std::move(spec)), pc, q0, v0,
                                                 std::move(physics));
}

control::ControllerConfig controller_config(const Scenario& sc, TimeNs period) {
  control::ControllerConfig cc;
  cc.identified = sc.model.get();
  cc.reference = sc.reference;
  cc.law = sc.law;
  cc.dt = to_seconds(period);
  cc.sign_smoothing = sc.sign_smoothing;
  cc.friction_on_rc = sc.friction_on_rc;
  cc.friction_velocity = sc.friction_velocity;
  cc.coulomb_fraction = sc.coulomb_fraction;
  cc.rejoin = sc.rejoin_limits;
  cc.goals = sc.goal_limits;
  cc.stream_timeout = sc.stream_timeout;
  return cc;
}

node::RcNodeConfig rc_node_config(const Scenario& sc) {
  return {sc.placement, controller_config(sc, sc.active_timing().rc_period), sc.estimator,
          sc.safety, sc.replicas};
}

node::McNodeConfig mc_node_config(const Scenario& sc) {
  return {sc.placement, controller_config(sc, sc.timing.mc_period)};
}

cosim::CosimConfig cosim_config(const Scenario& sc) {
  cosim::CosimConfig cfg;
  cfg.placement = sc.placement;
  cfg.timing = sc.active_timing();
  cfg.uplink = sc.uplink;
  cfg.downlink = sc.downlink;
  cfg.replicas = sc.replicas;
  cfg.seed = seed_of(sc, Stream::kNetwork);
  cfg.duration = from_seconds(sc.duration_s);
  cfg.log_period = from_seconds(1.0 / sc.log_rate_hz);
  cfg.reference = sc.reference;
  cfg.diagnose_model_term = sc.diagnose_model_term;
  cfg.stream.enabled = sc.stream.enabled;
  cfg.stream.period = from_seconds(1.0 / sc.stream.rate_hz);
  cfg.stream.link = sc.stream.link;
  return cfg;
}

runtime::RcRobotSetup rc_robot_setup(const Scenario& sc, std::uint32_t id) {
  auto robot = make_plant(sc);
  const plant::SimulatedRobot* truth = robot.get();
  return rc_robot_setup(sc, id, std::move(robot), truth);
}

runtime::RcRobotSetup rc_robot_setup(const Scenario& sc, std::uint32_t id,
                                     std::unique_ptr<robot::Robot> driver,
                                     const plant::SimulatedRobot* truth) {
  if (!driver) throw Error("rc_robot_setup: no driver given (a robot::Robot)");
  if (sc.replicas > 1)
    throw Error(expected_found(
        cat(sc.file.empty() ? std::string() : sc.file + ": ", "replicas"),
        "1 for a real RC (it serves one MC, with a cold standby: docs/safety.md)",
        cat(sc.replicas, ": replicated MCs run in the co-simulation (splitloop run, sweep)")));
  runtime::RcRobotSetup s;
  s.robot_id = id;
  s.identified = sc.model;
  s.robot = std::move(driver);
  s.truth = truth;
  s.node = rc_node_config(sc);
  s.reference = sc.reference;
  s.uplink = sc.uplink;
  s.seed = seed_of(sc, Stream::kUplink, id);
  return s;
}

runtime::McRobotSetup mc_robot_setup(const Scenario& sc, std::uint32_t id) {
  runtime::McRobotSetup s;
  s.robot_id = id;
  s.identified = sc.model;
  s.node = mc_node_config(sc);
  s.rc_period = sc.timing.rc_period;
  s.stale_after = sc.safety.stale_after;
  s.downlink = sc.downlink;
  s.seed = seed_of(sc, Stream::kDownlink, id);
  return s;
}

}  // namespace splitloop::scenario
