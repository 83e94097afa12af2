#include "splitloop/experiment/scenario.hpp"

#include <cmath>
#include <filesystem>

#include "scenario_yaml.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/experiment/system.hpp"
#include "yaml_reader.hpp"

namespace splitloop::experiment {
namespace {

constexpr double kDeg = M_PI / 180.0;

TimeNs ms(double x) { return from_ms(x); }

Vec constant(int n, double x) { return Vec::Constant(n, x); }

control::ReferenceType parse_reference_type(const std::string& s) {
  if (s == "step") return control::ReferenceType::kStep;
  if (s == "sin") return control::ReferenceType::kSin;
  if (s == "fourier") return control::ReferenceType::kFourier;
  return control::ReferenceType::kSpline;
}

void read_channel(YamlReader& r, net::ChannelSpec& c) {
  c.base_latency_ms = r.number("base_latency_ms", c.base_latency_ms, at_least(0));
  c.t_max_ms = r.number("t_max_ms", c.t_max_ms, at_least(0));
  c.distribution =
      r.choice("distribution",
               c.distribution == net::DelayDistribution::kUniform ? "uniform" : "constant",
               {"uniform", "constant"}) == "uniform"
          ? net::DelayDistribution::kUniform
          : net::DelayDistribution::kConstant;
  c.loss = r.number("loss", c.loss, between(0, 1));
  c.reorder_probability = r.number("reorder_probability", c.reorder_probability, between(0, 1));
  c.reorder_extra_ms = r.number("reorder_extra_ms", c.reorder_extra_ms, at_least(0));
  c.outage_start_ms = r.number("outage_start_ms", c.outage_start_ms);
  c.outage_end_ms = r.number("outage_end_ms", c.outage_end_ms);
  if (r.has("gilbert_elliott")) {
    YamlReader g = r.child("gilbert_elliott");
    c.burst.enabled = g.boolean("enabled", true);
    c.burst.p_good_to_bad = g.number("p_good_to_bad", c.burst.p_good_to_bad, between(0, 1));
    c.burst.p_bad_to_good = g.number("p_bad_to_good", c.burst.p_bad_to_good, between(0, 1));
    c.burst.loss_good = g.number("loss_good", c.burst.loss_good, between(0, 1));
    c.burst.loss_bad = g.number("loss_bad", c.burst.loss_bad, between(0, 1));
    g.finish();
  } else {
    r.child("gilbert_elliott").finish();
  }
}

void read_timing(YamlReader& r, node::Timing& t, const char* rate_key, double default_hz,
                 const char* exec_key, double default_exec_ms) {
  const double hz = r.number(rate_key, default_hz, positive());
  t.rc_period = t.mc_period = from_seconds(1.0 / hz);
  t.rc_exec = ms(r.number(exec_key, default_exec_ms, at_least(0)));
}

}  // namespace

std::string to_string(Start s) {
  switch (s) {
    case Start::kOnReference:
      return "on_reference";
    case Start::kRest:
      return "rest";
    case Start::kExplicit:
      return "explicit";
  }
  return "?";
}

std::string to_string(Scenario::Engine e) {
  return e == Scenario::Engine::kMujoco ? "mujoco" : "splitloop";
}

bool mujoco_available() noexcept {
#ifdef SPLITLOOP_WITH_MUJOCO
  return true;
#else
  return false;
#endif
}

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw Error(
        expected_found("--set", "key=value (e.g. network.t_max_ms=30)", cat("'", text, "'")));
  return {text.substr(0, eq), text.substr(eq + 1)};
}

control::ReferenceSpec paper_reference(control::ReferenceType type, int n) {
  control::ReferenceSpec r;
  r.type = type;
  r.base = Vec::Zero(n);
  r.amplitude = Vec::Zero(n);
  const auto fill = [&](Vec& v, std::initializer_list<double> xs, double fallback) {
    int i = 0;
    for (double x : xs)
      if (i < n) v[i++] = x * kDeg;
    for (; i < n; ++i) v[i] = fallback * kDeg;
  };
  switch (type) {
    case control::ReferenceType::kStep:
      fill(r.amplitude, {2, 2, 2}, 2);
      r.step_time_s = 0.5;
      break;
    case control::ReferenceType::kSin:
      fill(r.amplitude, {30, 30, 40}, 30);
      r.frequency_hz = 0.25;
      break;
    case control::ReferenceType::kSpline:
      fill(r.amplitude, {70, 40, 60}, 40);
      fill(r.base, {-20, 0, 0}, 0);
      r.period_s = 6.0;
      break;
    case control::ReferenceType::kFourier:  // no paper values: the coefficients are required
      r.frequency_hz = 0.1;
      break;
  }
  return r;
}

Scenario parse_scenario(const YAML::Node& root, const std::string& file) {
  YamlReader top(root, file);
  Scenario sc;
  sc.file = file;
  const std::filesystem::path dir =
      file.empty() ? std::filesystem::current_path() : std::filesystem::path(file).parent_path();
  sc.name =
      top.string("name", file.empty() ? "scenario" : std::filesystem::path(file).stem().string());

  // --- robot
  YamlReader robot = top.child("robot");
  const std::string urdf = robot.string("urdf", "");
  if (urdf.empty())
    throw Error(expected_found(robot.where("urdf"), "the path of the robot's URDF", "nothing"));
  sc.urdf =
      std::filesystem::path(urdf).is_absolute() ? urdf : (dir / urdf).lexically_normal().string();
  sc.model = std::make_shared<const dynamics::Model>(dynamics::load_urdf(sc.urdf));
  const int n = sc.model->nv();
  const std::string start = robot.choice("start", "on_reference", {"on_reference", "rest", "q0"});
  sc.start = start == "on_reference" ? Start::kOnReference
             : start == "rest"       ? Start::kRest
                                     : Start::kExplicit;
  sc.q0 = robot.per_joint("q0_deg", n, Vec(), {}, kDeg);
  if (sc.start == Start::kExplicit && sc.q0.size() == 0)
    throw Error(expected_found(robot.where("q0_deg"), "joint positions for start: q0", "nothing"));
  robot.finish();

  // --- plant (the true robot)
  YamlReader plant = top.child("plant");
  const std::string plant_urdf = plant.string("urdf", "");
  if (plant_urdf.empty()) {
    sc.plant_model = sc.model;
  } else {
    sc.plant_urdf = std::filesystem::path(plant_urdf).is_absolute()
                        ? plant_urdf
                        : (dir / plant_urdf).lexically_normal().string();
    sc.plant_model = std::make_shared<const dynamics::Model>(dynamics::load_urdf(sc.plant_urdf));
    std::string want, found;
    for (int i = 0; i < n; ++i) want += cat(i ? ", " : "", sc.model->joint(i).name);
    for (int i = 0; i < sc.plant_model->nv(); ++i)
      found += cat(i ? ", " : "", sc.plant_model->joint(i).name);
    if (want != found)
      throw Error(expected_found(plant.where("urdf"),
                                 cat("a robot with the model's joints (", want, ")"),
                                 cat("'", sc.plant_urdf, "' with joints ", found)));
  }
  const std::string engine = plant.choice("engine", "splitloop", {"splitloop", "mujoco"});
  sc.engine = engine == "mujoco" ? Scenario::Engine::kMujoco : Scenario::Engine::kSplitloop;
  if (sc.engine == Scenario::Engine::kMujoco && !mujoco_available())
    throw Error(expected_found(plant.where("engine"),
                               "splitloop (this build has no MuJoCo: SPLITLOOP_WITH_MUJOCO=OFF)",
                               "mujoco"));
  sc.plant.integrator = plant.choice("integrator", "rk4", {"rk4", "euler"}) == "rk4"
                            ? plant::Integrator::kRk4
                            : plant::Integrator::kSemiImplicitEuler;
  sc.plant.substep = ms(plant.number("substep_ms", 0.1, positive()));
  sc.plant.quantisation =
      plant.per_joint("quantisation_rad", n, constant(n, 2.0 * M_PI / 1048576.0), at_least(0));
  if (plant.has("quantisation_offset") && plant.string("quantisation_offset", "") == "random") {
    sc.random_quantisation_offset = true;
  } else if (plant.has("quantisation_offset")) {
    sc.random_quantisation_offset = false;
    sc.plant.quantisation_offset =
        plant.per_joint("quantisation_offset", n, Vec(), between(0, 0.999999));
  } else {
    plant.string("quantisation_offset", "random");
  }
  sc.plant.noise_std = plant.per_joint("noise_std_rad", n, constant(n, 0.0), at_least(0));
  sc.plant.actuator_time_constant =
      plant.per_joint("actuator_lag_ms", n, constant(n, 0.0), at_least(0), 1e-3);
  sc.plant.torque_limit = plant.per_joint("torque_limit", n, Vec(), positive());
  plant.finish();

  // --- uncertainty: how the true plant differs from the identified model
  YamlReader unc = top.child("uncertainty");
  const auto list = [&](const char* key) {
    const Vec v = unc.per_joint(key, n, Vec(), at_least(-99));
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  sc.uncertainty.mass_pct = list("mass_pct");
  sc.uncertainty.com_pct = list("com_pct");
  sc.uncertainty.inertia_pct = list("inertia_pct");
  sc.uncertainty.viscous_pct = list("viscous_pct");
  sc.uncertainty.coulomb_pct = list("coulomb_pct");
  sc.uncertainty.random_pct = unc.number("random_pct", 0.0, between(0, 99));
  const auto absolute = [&](const char* key) {
    const Vec v = unc.per_joint(key, n, Vec(), at_least(0));
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  sc.uncertainty.viscous_add = absolute("viscous_add");
  sc.uncertainty.coulomb_add = absolute("coulomb_add");
  sc.uncertainty.random_parameter_pct = unc.number("random_parameter_pct", 0.0, between(0, 99));
  sc.uncertainty.stribeck_ratio = unc.number("stribeck_ratio", 1.0, at_least(1));
  sc.uncertainty.stribeck_velocity = unc.number("stribeck_velocity", 0.0, at_least(0));
  sc.uncertainty.sign_smoothing = unc.number("sign_smoothing", 0.01, positive());
  const std::int64_t plant_seed = unc.integer("seed", -1, at_least(0));
  if (plant_seed >= 0) sc.plant_seed = static_cast<std::uint64_t>(plant_seed);
  unc.finish();

  // --- reference
  YamlReader ref = top.child("reference");
  const std::string type = ref.choice("type", "sin", {"step", "sin", "spline", "fourier"});
  sc.reference = paper_reference(parse_reference_type(type), n);
  const bool spline = sc.reference.type == control::ReferenceType::kSpline;
  const bool fourier = sc.reference.type == control::ReferenceType::kFourier;
  if (!fourier)
    sc.reference.amplitude = ref.per_joint(spline ? "amplitude_deg_per_s" : "amplitude_deg", n,
                                           sc.reference.amplitude, {}, kDeg);
  sc.reference.base = ref.per_joint("base_deg", n, sc.reference.base, {}, kDeg);
  if (sc.reference.type == control::ReferenceType::kSin || fourier)
    sc.reference.frequency_hz = ref.number("frequency_hz", sc.reference.frequency_hz, positive());
  if (fourier) {
    const auto a = ref.per_joint_lists("fourier_a", n, 50);
    const auto b = ref.per_joint_lists("fourier_b", n, 50);
    if (a.empty() || b.empty())
      throw Error(expected_found(ref.where(a.empty() ? "fourier_a" : "fourier_b"),
                                 "the Fourier coefficients [rad/s] of every joint (splitloop "
                                 "excite writes them)",
                                 "nothing"));
    if (a.front().size() != b.front().size())
      throw Error(expected_found(ref.where("fourier_b"),
                                 cat(a.front().size(), " coefficients per joint, as fourier_a"),
                                 cat(b.front().size())));
    sc.reference.harmonics = static_cast<int>(a.front().size());
    for (const auto* m : {&a, &b})
      for (const auto& row : *m)
        (m == &a ? sc.reference.fourier_a : sc.reference.fourier_b)
            .insert((m == &a ? sc.reference.fourier_a : sc.reference.fourier_b).end(), row.begin(),
                    row.end());
  }
  if (sc.reference.type == control::ReferenceType::kStep)
    sc.reference.step_time_s = ref.number("step_time_s", sc.reference.step_time_s, at_least(0));
  if (spline) sc.reference.period_s = ref.number("period_s", sc.reference.period_s, positive());
  sc.reference.smooth_s = ref.number("smooth_s", 0.0, at_least(0));
  ref.finish();
  (void)control::Reference(sc.reference);  // validates

  // --- controller
  YamlReader ctl = top.child("controller");
  const std::string law = ctl.choice("law", "sosm", {"sosm", "pd", "smc", "super_twisting"});
  const double beta = ctl.number("beta", 10.0, positive());
  Vec w_default = n == 3 ? Vec(Vec3(230.0, 1330.0, 10220.0)) : Vec();
  const Vec w_max = ctl.per_joint("w_max", n, w_default, positive());
  if (w_max.size() == 0 && (law == "sosm" || law == "super_twisting"))
    throw Error(expected_found(ctl.where("w_max"), cat(n, " values of W_max [rad/s^3]"),
                               "nothing (Table 1's values fit only the 3-joint arm)"));
  sc.law.sosm.beta = beta;
  sc.law.sosm.alpha_star = ctl.number("alpha_star", 0.9, positive(1));
  sc.law.sosm.w_max = w_max;
  sc.law.sosm.form = ctl.choice("form", "compensated", {"compensated", "paper"}) == "paper"
                         ? control::SosmForm::kPaper
                         : control::SosmForm::kCompensated;
  sc.law.sosm.hysteresis = ctl.number("hysteresis", 0.0, at_least(0));
  sc.sign_smoothing = ctl.number("sign_smoothing", 0.0, at_least(0));
  sc.friction_on_rc = ctl.boolean("friction_on_rc", false);
  sc.coulomb_fraction = ctl.number("coulomb_fraction", 1.0, between(0.0, 1.0));
  const std::string friction_velocity_at = ctl.where("friction_velocity");
  sc.friction_velocity =
      ctl.choice("friction_velocity", "estimated", {"estimated", "reference"}) == "reference"
          ? control::FrictionVelocity::kReference
          : control::FrictionVelocity::kEstimated;
  {
    YamlReader pd = ctl.child("pd");
    sc.law.pd.kp = pd.per_joint("kp", n, constant(n, 900.0), at_least(0));
    sc.law.pd.kd = pd.per_joint("kd", n, constant(n, 60.0), at_least(0));
    pd.finish();
    YamlReader smc = ctl.child("smc");
    sc.law.smc.beta = beta;
    sc.law.smc.k = smc.per_joint("k", n, constant(n, 20.0), positive());
    sc.law.smc.boundary_layer = smc.number("boundary_layer", 0.0, at_least(0));
    smc.finish();
    YamlReader st = ctl.child("super_twisting");
    sc.law.super_twisting.beta = beta;
    Vec k1 = w_max.size() ? Vec(1.5 * w_max.cwiseSqrt()) : Vec();
    Vec k2 = w_max.size() ? Vec(1.1 * w_max) : Vec();
    sc.law.super_twisting.k1 = st.per_joint("k1", n, k1, positive());
    sc.law.super_twisting.k2 = st.per_joint("k2", n, k2, positive());
    st.finish();
  }
  sc.law.type = law == "sosm"  ? control::LawSpec::Type::kSosm
                : law == "pd"  ? control::LawSpec::Type::kPd
                : law == "smc" ? control::LawSpec::Type::kSmc
                               : control::LawSpec::Type::kSuperTwisting;
  ctl.finish();

  // --- velocity estimator (on the RC)
  YamlReader est = top.child("estimator");
  sc.estimator.type =
      est.choice("type", "filtered_difference", {"filtered_difference", "levant"}) == "levant"
          ? control::EstimatorType::kLevant
          : control::EstimatorType::kFilteredDifference;
  sc.estimator.cutoff_hz = est.number("cutoff_hz", 200.0, at_least(0));
  sc.estimator.lipschitz = est.per_joint("lipschitz", n, constant(n, 50.0), positive());
  sc.estimator.substeps = static_cast<int>(est.integer("substeps", 10, between(1, 1000)));
  est.finish();

  // --- the RC's guard
  YamlReader saf = top.child("safety");
  sc.safety.enabled = saf.boolean("enabled", true);
  sc.safety.stale_after = ms(saf.number("stale_ms", 50.0, positive()));
  sc.safety.sensor_stale_after = ms(saf.number("sensor_stale_ms", 10.0, positive()));
  sc.safety.mode = saf.choice("mode", "hold", {"hold", "brake"}) == "hold" ? node::SafeMode::kHold
                                                                           : node::SafeMode::kBrake;
  sc.safety.hold_kp = saf.per_joint("hold_kp", n, Vec(), positive());
  sc.safety.hold_kd = saf.per_joint("hold_kd", n, Vec(), positive());
  sc.safety.torque_rate = saf.number("torque_rate", 2000.0, positive());
  sc.safety.torque_limit = saf.per_joint("torque_limit", n, Vec(), positive());
  sc.safety.velocity_limit = saf.per_joint("velocity_limit", n, Vec(), positive());
  sc.safety.position_margin = saf.number("position_margin_rad", 0.05, at_least(0));
  sc.safety.trip_on_limits = saf.boolean("trip_on_limits", true);
  sc.safety.resume_after = static_cast<int>(saf.integer("resume_after", 10, between(1, 100000)));
  sc.safety.rejoin_s = saf.number("rejoin_s", 1.0, positive());
  saf.finish();

  // --- placement and timing
  sc.placement =
      node::parse_placement(top.choice("placement", "split", {"local", "central", "split"}));
  if (sc.placement == node::Placement::kSplit && !sc.friction_on_rc &&
      sc.friction_velocity == control::FrictionVelocity::kReference)
    throw Error(expected_found(friction_velocity_at,
                               "`estimated` in split unless controller.friction_on_rc is true "
                               "(the MC's H block has no reference)",
                               "`reference`"));
  YamlReader tm = top.child("timing");
  read_timing(tm, sc.timing, "control_hz", 1000.0, "rc_exec_ms", 0.1);
  sc.timing.rc_send = ms(tm.number("rc_send_ms", 0.02, at_least(0)));
  sc.timing.mc_phase = ms(tm.number("mc_phase_ms", 0.5, at_least(0)));
  sc.timing.mc_exec = ms(tm.number("mc_exec_ms", 0.2, at_least(0)));
  read_timing(tm, sc.local_timing, "local_hz", 500.0, "local_exec_ms", 1.0);
  tm.finish();

  // --- network: one spec for both directions, optional per-direction overrides
  YamlReader net = top.child("network");
  net::ChannelSpec both;
  read_channel(net, both);
  sc.uplink = sc.downlink = both;
  for (auto [key, spec] : {std::pair{"uplink", &sc.uplink}, std::pair{"downlink", &sc.downlink}}) {
    YamlReader dir_reader = net.child(key);
    read_channel(dir_reader, *spec);
    dir_reader.finish();
  }
  net.finish();

  // --- run
  sc.duration_s = top.number("duration_s", 12.0, positive(3600));
  sc.settling_s = top.number("settling_s", 2.0, at_least(0));
  if (sc.settling_s >= sc.duration_s)
    throw Error(expected_found(top.where("settling_s"),
                               cat("less than duration_s = ", sc.duration_s), cat(sc.settling_s)));
  sc.seed = static_cast<std::uint64_t>(top.integer("seed", 1, at_least(0)));
  sc.log_rate_hz = top.number("log_rate_hz", 1000.0, positive(100000));
  sc.diagnose_model_term = top.boolean("diagnose_model_term", false);
  top.finish();

  // cross-checks that need several sections
  try {
    node::validate(cosim_config(sc));
  } catch (const Error& e) {
    throw Error(cat(file, ": ", e.what()));
  }
  return sc;
}

namespace {

Scenario with_overrides(YAML::Node root, const std::string& file,
                        const std::vector<Override>& overrides) {
  for (const auto& [key, value] : overrides) set_path(root, key, value);
  return parse_scenario(root, file);
}

}  // namespace

Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides) {
  return with_overrides(load_yaml(path), path, overrides);
}

Scenario scenario_from_text(const std::string& yaml, const std::string& file,
                            const std::vector<Override>& overrides) {
  return with_overrides(parse_yaml(yaml, file), file, overrides);
}

}  // namespace splitloop::experiment
