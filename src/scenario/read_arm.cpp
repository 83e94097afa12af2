// The scenario's arm: `robot` (the controller's model), `plant` (the true
// arm) and `uncertainty` (how the two differ) (docs/scenarios.md).

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "sections.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/scenario/paths.hpp"

namespace splitloop::scenario::detail {

void read_robot(YamlReader r, const std::filesystem::path& dir, Scenario& sc) {
  r.known({"urdf", "start", "q0_deg"});
  const std::string urdf = r.string("urdf", "");
  if (urdf.empty())
    throw Error(expected_found(r.where("urdf"), "the path of the robot's URDF", "nothing"));
  sc.urdf = resolve_path(urdf, dir);
  std::vector<std::string> warnings;
  sc.model = std::make_shared<const dynamics::Model>(dynamics::load_urdf(sc.urdf, &warnings));
  sc.warnings.insert(sc.warnings.end(), warnings.begin(), warnings.end());
  sc.start = r.option("start", Start::kOnReference, kStartNames);
  sc.q0 = r.joint_values("q0_deg", *sc.model, Dim::kPosition, Plain::kDegrees, Vec());
  if (sc.start == Start::kExplicit && sc.q0.size() == 0)
    throw Error(expected_found(r.where("q0_deg"), "joint positions for start: q0", "nothing"));
  r.finish();
}

void read_plant(YamlReader r, const std::filesystem::path& dir, Scenario& sc) {
  r.known({"urdf", "engine", "integrator", "substep_ms", "quantisation_rad", "quantisation_offset",
           "noise_std_rad", "actuator_lag_ms", "torque_limit", "end_stops"});
  const int n = sc.model->nv();
  const std::string plant_urdf = r.string("urdf", "");
  if (plant_urdf.empty()) {
    sc.plant_model = sc.model;
  } else {
    sc.plant_urdf = resolve_path(plant_urdf, dir);
    std::vector<std::string> warnings;
    sc.plant_model =
        std::make_shared<const dynamics::Model>(dynamics::load_urdf(sc.plant_urdf, &warnings));
    sc.warnings.insert(sc.warnings.end(), warnings.begin(), warnings.end());
    std::string want, found;
    for (int i = 0; i < n; ++i) want += cat(i ? ", " : "", sc.model->joint(i).name);
    for (int i = 0; i < sc.plant_model->nv(); ++i)
      found += cat(i ? ", " : "", sc.plant_model->joint(i).name);
    if (want != found)
      throw Error(expected_found(r.where("urdf"),
                                 cat("a robot with the model's joints (", want, ")"),
                                 cat("'", sc.plant_urdf, "' with joints ", found)));
  }
  sc.engine = r.option("engine", Engine::kSplitloop, kEngineNames);
  if (sc.engine == Engine::kMujoco && !mujoco_available())
    throw Error(expected_found(r.where("engine"),
                               "splitloop (this build has no MuJoCo: SPLITLOOP_WITH_MUJOCO=OFF)",
                               "mujoco"));
  sc.plant.integrator = r.option("integrator", plant::Integrator::kRk4, plant::kIntegratorNames);
  sc.plant.substep = ms(r.number("substep_ms", 0.1, positive(kMaxMs)));
  // a 20-bit resolver; a linear encoder of 1 um
  sc.plant.quantisation =
      r.joint_values("quantisation_rad", *sc.model, Dim::kPosition, Plain::kSi,
                     by_kind(*sc.model, 2.0 * M_PI / 1048576.0, 1e-6), at_least(0));
  if (r.has("quantisation_offset") && r.string("quantisation_offset", "") == "random") {
    sc.random_quantisation_offset = true;
  } else if (r.has("quantisation_offset")) {
    sc.random_quantisation_offset = false;
    sc.plant.quantisation_offset =
        r.per_joint("quantisation_offset", n, Vec(), between(0, 0.999999));
  } else {
    r.string("quantisation_offset", "random");
  }
  sc.plant.noise_std = r.joint_values("noise_std_rad", *sc.model, Dim::kPosition, Plain::kSi,
                                      constant(n, 0.0), at_least(0));
  sc.plant.actuator_time_constant =
      r.per_joint("actuator_lag_ms", n, constant(n, 0.0), at_least(0), 1e-3);
  sc.plant.torque_limit =
      r.joint_values("torque_limit", *sc.model, Dim::kEffort, Plain::kSi, Vec(), positive());
  // the true arm's limits as its end stops: on by default for an arm of its
  // own (plant.urdf), off for the model's perturbed copy (the paper's set-up)
  sc.plant.end_stops = r.boolean("end_stops", !sc.plant_urdf.empty());
  r.finish();
}

void read_uncertainty(YamlReader r, Scenario& sc) {
  r.known({"mass_pct", "com_pct", "inertia_pct", "viscous_pct", "coulomb_pct", "random_pct",
           "viscous_add", "coulomb_add", "random_parameter_pct", "stribeck_ratio",
           "stribeck_velocity", "sign_smoothing", "seed"});
  const int n = sc.model->nv();
  const auto list = [&](const char* key, Range range) {
    const Vec v = r.per_joint(key, n, Vec(), range);
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  plant::UncertaintyProfile& u = sc.uncertainty;
  u.mass_pct = list("mass_pct", at_least(-99));
  u.com_pct = list("com_pct", at_least(-99));
  u.inertia_pct = list("inertia_pct", at_least(-99));
  u.viscous_pct = list("viscous_pct", at_least(-99));
  u.coulomb_pct = list("coulomb_pct", at_least(-99));
  u.random_pct = r.number("random_pct", 0.0, between(0, 99));
  u.viscous_add = list("viscous_add", at_least(0));
  u.coulomb_add = list("coulomb_add", at_least(0));
  u.random_parameter_pct = r.number("random_parameter_pct", 0.0, between(0, 99));
  u.stribeck_ratio = r.number("stribeck_ratio", 1.0, at_least(1));
  const auto joint_list = [&](const char* key, Range range) {
    const Vec v = r.joint_values(key, *sc.model, Dim::kVelocity, Plain::kSi, Vec(), range);
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  u.stribeck_velocity = joint_list("stribeck_velocity", at_least(0));
  u.sign_smoothing = joint_list("sign_smoothing", positive());  // none: 0.01 rad/s, 0.001 m/s
  const std::int64_t plant_seed = r.integer("seed", -1, at_least(0));
  if (plant_seed >= 0) sc.plant_seed = static_cast<std::uint64_t>(plant_seed);
  r.finish();
}

}  // namespace splitloop::scenario::detail
