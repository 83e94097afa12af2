#include "splitloop/scenario/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/scenario_yaml.hpp"
#include "splitloop/scenario/system.hpp"
#include "splitloop/scenario/waypoints.hpp"
#include "splitloop/scenario/yaml_reader.hpp"

namespace splitloop::scenario {
namespace {

TimeNs ms(double x) { return from_ms(x); }

Vec constant(int n, double x) { return Vec::Constant(n, x); }

using dynamics::Dim;
using dynamics::Plain;

/// controller.sign_smoothing: auto: 1 % of each joint's velocity limit, or
/// where the URDF gives none 0.01 rad/s (0.001 m/s).
Vec auto_sign_smoothing(const dynamics::Model& m) {
  Vec v(m.nv());
  for (int i = 0; i < m.nv(); ++i) {
    const double limit = m.joint(i).limits.velocity;
    v[i] = std::isfinite(limit) && limit > 0
               ? 0.01 * limit
               : (m.joint(i).type == dynamics::JointType::kPrismatic ? 0.001 : 0.01);
  }
  return v;
}

/// A default per joint by its kind: `revolute` [rad, rad/s, ...] or `prismatic` [m, m/s, ...].
Vec by_kind(const dynamics::Model& m, double revolute, double prismatic) {
  Vec v(m.nv());
  for (int i = 0; i < m.nv(); ++i)
    v[i] = m.joint(i).type == dynamics::JointType::kPrismatic ? prismatic : revolute;
  return v;
}

// One reader per section of the file (docs/scenarios.md lists every key).
// Each declares its keys first, so that a misspelt key is refused before a
// default it failed to replace is; defaults that depend on other values are
// computed by the parts that own them.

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

/// reference.type: trajectory: the waypoints file and the limits
/// (control/trajectory.hpp).
void read_trajectory(YamlReader& r, const std::filesystem::path& dir, const dynamics::Model& m,
                     control::ReferenceSpec& ref) {
  const int n = m.nv();
  const std::string file = r.string("file", "");
  if (file.empty())
    throw Error(expected_found(r.where("file"),
                               "the path of a CSV of waypoints (t, q_1..q_n; docs/scenarios.md)",
                               "nothing"));
  ref.source = resolve_path(file, dir);
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i) names.push_back(m.joint(i).name);
  const Waypoints w = read_waypoints(ref.source, names);
  // every waypoint inside its joint's limits, before any segment is judged:
  // a file in the wrong unit (mm, degrees) is that, not a segment too short
  for (std::size_t row = 0; row < w.rows(); ++row)
    for (int i = 0; i < n; ++i) {
      const double q = w.q[row * static_cast<std::size_t>(n) + static_cast<std::size_t>(i)];
      const dynamics::JointLimits& l = m.joint(i).limits;
      if (q < l.lower || q > l.upper)
        throw Error(expected_found(
            cat(ref.source, ":", w.lines[row], ": waypoint ", row + 1, ", joint ", i + 1, " ('",
                m.joint(i).name, "')"),
            cat(dynamics::format_value(l.lower, m.joint(i).type, Dim::kPosition), " to ",
                dynamics::format_value(l.upper, m.joint(i).type, Dim::kPosition),
                " (its URDF limits; the file's values are in rad or m)"),
            cat(q, " (", dynamics::format_value(q, m.joint(i).type, Dim::kPosition), ")")));
    }
  ref.waypoints = w.q;
  ref.waypoint_times = w.t;
  ref.base = Vec(n);
  for (int i = 0; i < n; ++i) ref.base[i] = w.q[static_cast<std::size_t>(i)];
  YamlReader lim = r.child("limits");
  lim.known({"velocity", "acceleration", "jerk"});
  // half the URDF's velocity, as goals: a motion at the limit itself trips
  // the guard at the first bit of tracking error
  Vec urdf_v(n);
  for (int i = 0; i < n; ++i) urdf_v[i] = 0.5 * m.joint(i).limits.velocity;
  if (!urdf_v.allFinite()) urdf_v.resize(0);  // a joint without one: the key is needed
  const auto required = [&](const char* key, const Vec& fallback, Dim dim, const char* unit) {
    const Vec v = lim.joint_values(key, m, dim, Plain::kSi, fallback, positive());
    if (v.size() == 0)
      throw Error(expected_found(lim.where(key),
                                 cat(n, " limits (one per joint, or one for all) [", unit, "]"),
                                 "nothing"));
    return v;
  };
  ref.limits.velocity =
      required("velocity", urdf_v, Dim::kVelocity, "rad/s or m/s; default: half the URDF's");
  // by default what the arm does with torque to spare, as goals: half its
  // effort over its inertia at the first waypoint, the velocity reached in
  // no less than 0.2 s, that acceleration in 50 ms
  Vec a(n);
  dynamics::Data data(m);
  Vec first(n);
  for (int i = 0; i < n; ++i) first[i] = w.q[static_cast<std::size_t>(i)];
  const Mat B = dynamics::crba(m, data, first);
  for (int i = 0; i < n; ++i) {
    const double effort = m.joint(i).limits.effort;
    const double v = ref.limits.velocity[i] / 0.2;
    a[i] = std::isfinite(effort) && B(i, i) > 0 ? std::min(0.5 * effort / B(i, i), v) : v;
  }
  ref.limits.acceleration = required("acceleration", a, Dim::kAcceleration, "rad/s^2 or m/s^2");
  ref.limits.jerk =
      required("jerk", Vec(ref.limits.acceleration / 0.05), Dim::kJerk, "rad/s^3 or m/s^3");
  lim.finish();
}

void read_reference(YamlReader r, const std::filesystem::path& dir, Scenario& sc) {
  r.known({"type", "amplitude_deg", "amplitude_deg_per_s", "base_deg", "frequency_hz", "fourier_a",
           "fourier_b", "step_time_s", "period_s", "smooth_s", "file", "limits"});
  const int n = sc.model->nv();
  const control::ReferenceType type =
      r.option("type", control::ReferenceType::kSin, control::kReferenceTypeNames);
  control::ReferenceSpec& ref = sc.reference;
  ref = control::paper_reference(type, n);
  if (type == control::ReferenceType::kTrajectory) {
    read_trajectory(r, dir, *sc.model, ref);
    for (const std::string& key : r.take_unused_known())
      sc.warnings.push_back(cat(key, ": not used by a trajectory reference"));
    r.finish();
    (void)control::Reference(ref);  // validates: the spline within the limits
    return;
  }
  const bool spline = type == control::ReferenceType::kSpline;
  const bool fourier = type == control::ReferenceType::kFourier;
  if (!fourier) {
    // the paper's amplitudes fit the paper's arm only: any other must say its own
    const char* key = spline ? "amplitude_deg_per_s" : "amplitude_deg";
    if (!r.has(key) && !is_paper_arm(*sc.model))
      throw Error(expected_found(
          r.where(key), cat(n, " amplitudes for this arm (", spline ? "[deg/s]" : "[deg]", ")"),
          cat("nothing (the paper's defaults fit only its SMART3-S2, not '", sc.model->name(),
              "')")));
    ref.amplitude = r.joint_values(key, *sc.model, spline ? Dim::kVelocity : Dim::kPosition,
                                   Plain::kDegrees, ref.amplitude);
  }
  ref.base = r.joint_values("base_deg", *sc.model, Dim::kPosition, Plain::kDegrees, ref.base);
  if (type == control::ReferenceType::kSin || fourier)
    ref.frequency_hz = r.number("frequency_hz", ref.frequency_hz, positive());
  if (fourier) {
    const auto a = r.per_joint_lists("fourier_a", n, 50);
    const auto b = r.per_joint_lists("fourier_b", n, 50);
    if (a.empty() || b.empty())
      throw Error(expected_found(r.where(a.empty() ? "fourier_a" : "fourier_b"),
                                 "the Fourier coefficients [rad/s] of every joint (splitloop "
                                 "excite writes them)",
                                 "nothing"));
    if (a.front().size() != b.front().size())
      throw Error(expected_found(r.where("fourier_b"),
                                 cat(a.front().size(), " coefficients per joint, as fourier_a"),
                                 cat(b.front().size())));
    ref.harmonics = static_cast<int>(a.front().size());
    for (const auto& row : a) ref.fourier_a.insert(ref.fourier_a.end(), row.begin(), row.end());
    for (const auto& row : b) ref.fourier_b.insert(ref.fourier_b.end(), row.begin(), row.end());
  }
  if (type == control::ReferenceType::kStep)
    ref.step_time_s = r.number("step_time_s", ref.step_time_s, at_least(0));
  if (spline) ref.period_s = r.number("period_s", ref.period_s, positive());
  ref.smooth_s = r.number("smooth_s", 0.0, at_least(0));
  // a key of another reference type (left in the file when --set changed
  // the type): said, not refused
  for (const std::string& key : r.take_unused_known())
    sc.warnings.push_back(cat(key, ": not used by a ", control::to_string(type), " reference"));
  r.finish();
  (void)control::Reference(ref);  // validates
}

// Each law's own block under `controller` (its name in control::kLaws):
// its reader. A new law: its row there and its reader here.
using LawBlockReader = void (*)(YamlReader& block, int n, double beta, const Vec& w_max,
                                control::LawSpec& law);
void read_pd_block(YamlReader& b, int n, double, const Vec&, control::LawSpec& law) {
  b.known({"kp", "kd"});
  law.pd.kp = b.per_joint("kp", n, constant(n, 900.0), at_least(0));
  law.pd.kd = b.per_joint("kd", n, constant(n, 60.0), at_least(0));
}
void read_smc_block(YamlReader& b, int n, double beta, const Vec&, control::LawSpec& law) {
  b.known({"k", "boundary_layer"});
  law.smc.beta = beta;
  law.smc.k = b.per_joint("k", n, constant(n, 20.0), positive());
  law.smc.boundary_layer = b.number("boundary_layer", 0.0, at_least(0));
}
void read_super_twisting_block(YamlReader& b, int n, double beta, const Vec& w_max,
                               control::LawSpec& law) {
  b.known({"k1", "k2"});
  const control::SuperTwistingSpec gains = control::SuperTwistingSpec::from_w_max(beta, w_max);
  law.super_twisting.beta = beta;
  law.super_twisting.k1 = b.per_joint("k1", n, gains.k1, positive());
  law.super_twisting.k2 = b.per_joint("k2", n, gains.k2, positive());
}
constexpr std::pair<control::LawSpec::Type, LawBlockReader> kLawBlocks[] = {
    {control::LawSpec::Type::kPd, &read_pd_block},
    {control::LawSpec::Type::kSmc, &read_smc_block},
    {control::LawSpec::Type::kSuperTwisting, &read_super_twisting_block},
};

void read_controller(YamlReader r, Scenario& sc) {
  std::vector<std::string> blocks;
  for (const control::LawInfo& l : control::kLaws)
    if (!l.block.empty()) blocks.emplace_back(l.block);
  r.known({"law", "beta", "alpha_star", "w_max", "form", "hysteresis", "sign_smoothing",
           "friction_on_rc", "coulomb_fraction", "friction_velocity", "tuned_for"},
          blocks);
  sc.tuned_for = r.string("tuned_for", "");
  const int n = sc.model->nv();
  sc.law.type = r.option("law", control::LawSpec::Type::kSosm, control::kLawNames);
  const double beta = r.number("beta", 10.0, positive());
  // Table 1's W_max fits the paper's arm only: any other must say its own
  const Vec w_default = is_paper_arm(*sc.model) ? Vec(Vec3(230.0, 1330.0, 10220.0)) : Vec();
  const Vec w_max =
      r.joint_values("w_max", *sc.model, Dim::kJerk, Plain::kSi, w_default, positive());
  if (w_max.size() == 0 && control::law_info(sc.law.type).needs_w_max)
    throw Error(expected_found(
        r.where("w_max"), cat(n, " values of W_max [rad/s^3] (splitloop tune computes them)"),
        cat("nothing (Table 1's values fit only the paper's SMART3-S2, not '", sc.model->name(),
            "')")));
  sc.law.sosm.beta = beta;
  sc.law.sosm.alpha_star = r.number("alpha_star", 0.9, positive(1));
  sc.law.sosm.w_max = w_max;
  sc.law.sosm.form = r.option("form", control::SosmForm::kCompensated, control::kSosmFormNames);
  sc.law.sosm.hysteresis = r.number("hysteresis", 0.0, at_least(0));
  // the compensated Coulomb sign: `auto` (the default) fades the
  // compensation out below 1 % of each joint's velocity limit (industrial
  // drives' friction feed-forward does this), so that at rest, where the
  // estimate's sign is noise, it cannot push the arm; 0: the exact sign
  if (r.holds("sign_smoothing", "auto") || !r.has("sign_smoothing")) {
    r.string("sign_smoothing", "auto");
    sc.sign_smoothing = auto_sign_smoothing(*sc.model);
  } else {
    sc.sign_smoothing =
        r.joint_values("sign_smoothing", *sc.model, Dim::kVelocity, Plain::kSi, Vec(), at_least(0));
  }
  sc.friction_on_rc = r.boolean("friction_on_rc", false);
  sc.coulomb_fraction = r.number("coulomb_fraction", 1.0, between(0.0, 1.0));
  sc.friction_velocity = r.option("friction_velocity", control::FrictionVelocity::kEstimated,
                                  control::kFrictionVelocityNames);
  if (sc.placement == node::Placement::kSplit && !sc.friction_on_rc &&
      sc.friction_velocity == control::FrictionVelocity::kReference)
    throw Error(expected_found(r.where("friction_velocity"),
                               "`estimated` in split unless controller.friction_on_rc is true "
                               "(the MC's H block has no reference)",
                               "`reference`"));
  // every law's block is read (and checked), whichever law runs
  for (const auto& [type, read] : kLawBlocks) {
    YamlReader block = r.child(std::string(control::law_info(type).block));
    read(block, n, beta, w_max, sc.law);
    block.finish();
  }
  r.finish();
}

void read_estimator(YamlReader r, Scenario& sc) {
  r.known({"type", "cutoff_hz", "lipschitz", "substeps"});
  const int n = sc.model->nv();
  sc.estimator.type =
      r.option("type", control::EstimatorType::kFilteredDifference, control::kEstimatorNames);
  sc.estimator.cutoff_hz = r.number("cutoff_hz", 200.0, at_least(0));
  sc.estimator.lipschitz = r.joint_values("lipschitz", *sc.model, Dim::kAcceleration, Plain::kSi,
                                          constant(n, 50.0), positive());
  sc.estimator.substeps = static_cast<int>(r.integer("substeps", 10, between(1, 1000)));
  r.finish();
}

/// The limits of the offset back onto the reference after a resume: a
/// trajectory's own limits; otherwise the URDF's velocity, half the URDF's
/// effort over the joint's inertia B_ii at the reference's start (what the
/// arm can do with torque to spare), and that acceleration reached in 50 ms.
/// Where the URDF gives no effort limit: the full velocity in a quarter of
/// safety.rejoin_s.
void read_rejoin_limits(YamlReader r, Scenario& sc) {
  r.known({"velocity", "acceleration", "jerk"});
  const int n = sc.model->nv();
  const bool trajectory = sc.reference.type == control::ReferenceType::kTrajectory;
  Vec v = trajectory ? sc.reference.limits.velocity : Vec(n);
  if (!trajectory)
    for (int i = 0; i < n; ++i) v[i] = sc.model->joint(i).limits.velocity;
  if (!v.allFinite()) v.resize(0);  // a joint without a URDF velocity limit: the key is needed
  v = r.joint_values("velocity", *sc.model, Dim::kVelocity, Plain::kSi, v, positive());
  if (v.size() == 0)
    throw Error(expected_found(r.where("velocity"),
                               cat(n,
                                   " velocity limits [rad/s or m/s] (the URDF gives none for "
                                   "every joint)"),
                               "nothing"));
  Vec a_default = trajectory ? sc.reference.limits.acceleration : Vec(n);
  if (!trajectory) {
    dynamics::Data data(*sc.model);
    const Mat B = dynamics::crba(*sc.model, data, sc.reference.base);
    for (int i = 0; i < n; ++i) {
      const double effort = sc.model->joint(i).limits.effort;
      a_default[i] = std::isfinite(effort) && B(i, i) > 0 ? 0.5 * effort / B(i, i)
                                                          : 4.0 * v[i] / sc.safety.rejoin_s;
    }
  }
  const Vec a = r.joint_values("acceleration", *sc.model, Dim::kAcceleration, Plain::kSi, a_default,
                               positive());
  const Vec j = r.joint_values("jerk", *sc.model, Dim::kJerk, Plain::kSi,
                               trajectory ? sc.reference.limits.jerk : Vec(a / 0.05), positive());
  sc.rejoin_limits = {v, a, j};
  r.finish();
}

void read_safety(YamlReader r, Scenario& sc) {
  r.known({"enabled", "stale_ms", "sensor_stale_ms", "mode", "hold_kp", "hold_kd", "torque_rate",
           "torque_limit", "velocity_limit", "position_margin", "position_margin_rad",
           "trip_on_limits", "resume_after", "rejoin_s", "rejoin_limits"});
  const int n = sc.model->nv();
  node::SafetyConfig& s = sc.safety;
  s.enabled = r.boolean("enabled", true);
  s.stale_after = ms(r.number("stale_ms", 50.0, positive(kMaxMs)));
  s.sensor_stale_after = ms(r.number("sensor_stale_ms", 10.0, positive(kMaxMs)));
  s.mode = r.option("mode", node::SafeMode::kHold, node::kSafeModeNames);
  s.hold_kp = r.per_joint("hold_kp", n, Vec(), positive());
  s.hold_kd = r.per_joint("hold_kd", n, Vec(), positive());
  s.torque_rate = r.number("torque_rate", 2000.0, positive());
  s.torque_limit =
      r.joint_values("torque_limit", *sc.model, Dim::kEffort, Plain::kSi, Vec(), positive());
  s.velocity_limit =
      r.joint_values("velocity_limit", *sc.model, Dim::kVelocity, Plain::kSi, Vec(), positive());
  // beyond a limit by this much trips: 0.05 rad (2.9 deg) or 5 mm by default
  s.position_margin = r.joint_values(
      r.has("position_margin_rad") ? "position_margin_rad" : "position_margin", *sc.model,
      Dim::kPosition, Plain::kSi, by_kind(*sc.model, 0.05, 0.005), at_least(0));
  if (r.has("position_margin_rad") && r.has("position_margin"))
    throw Error(expected_found(r.where("position_margin_rad"),
                               "one of safety.position_margin and its old name "
                               "position_margin_rad",
                               "both"));
  s.trip_on_limits = r.boolean("trip_on_limits", true);
  s.resume_after = static_cast<int>(r.integer("resume_after", 10, between(1, 100000)));
  s.rejoin_s = r.number("rejoin_s", 1.0, positive());
  read_rejoin_limits(r.child("rejoin_limits"), sc);
  r.finish();
}

void read_rate(YamlReader& r, cosim::Timing& t, const char* rate_key, double default_hz,
               const char* exec_key, double default_exec_ms) {
  const double hz = r.number(rate_key, default_hz, positive());
  t.rc_period = t.mc_period = from_seconds(1.0 / hz);
  t.rc_exec = ms(r.number(exec_key, default_exec_ms, between(0, kMaxMs)));
}

void read_timing(YamlReader r, Scenario& sc) {
  r.known({"control_hz", "rc_exec_ms", "rc_send_ms", "mc_phase_ms", "mc_exec_ms", "local_hz",
           "local_exec_ms"});
  read_rate(r, sc.timing, "control_hz", 1000.0, "rc_exec_ms", 0.1);
  sc.timing.rc_send = ms(r.number("rc_send_ms", 0.02, between(0, kMaxMs)));
  sc.timing.mc_phase = ms(r.number("mc_phase_ms", 0.5, between(0, kMaxMs)));
  sc.timing.mc_exec = ms(r.number("mc_exec_ms", 0.2, between(0, kMaxMs)));
  read_rate(r, sc.local_timing, "local_hz", 500.0, "local_exec_ms", 1.0);
  r.finish();
}

void read_channel_keys(YamlReader& r, net::ChannelSpec& c) {
  c.base_latency_ms = r.number("base_latency_ms", c.base_latency_ms, between(0, kMaxMs));
  c.t_max_ms = r.number("t_max_ms", c.t_max_ms, between(0, kMaxMs));
  c.distribution = r.option("distribution", c.distribution, net::kDelayDistributionNames);
  c.loss = r.number("loss", c.loss, between(0, 1));
  c.reorder_probability = r.number("reorder_probability", c.reorder_probability, between(0, 1));
  c.reorder_extra_ms = r.number("reorder_extra_ms", c.reorder_extra_ms, between(0, kMaxMs));
  c.outage_start_ms = r.number("outage_start_ms", c.outage_start_ms, between(-1, kMaxMs));
  c.outage_end_ms = r.number("outage_end_ms", c.outage_end_ms, between(-1, kMaxMs));
  YamlReader g = r.child("gilbert_elliott");
  g.known({"enabled", "p_good_to_bad", "p_bad_to_good", "loss_good", "loss_bad"});
  if (r.has("gilbert_elliott")) {
    c.burst.enabled = g.boolean("enabled", true);
    c.burst.p_good_to_bad = g.number("p_good_to_bad", c.burst.p_good_to_bad, between(0, 1));
    c.burst.p_bad_to_good = g.number("p_bad_to_good", c.burst.p_bad_to_good, between(0, 1));
    c.burst.loss_good = g.number("loss_good", c.burst.loss_good, between(0, 1));
    c.burst.loss_bad = g.number("loss_bad", c.burst.loss_bad, between(0, 1));
  }
  g.finish();
}

#define SPLITLOOP_CHANNEL_KEYS                                                  \
  "base_latency_ms", "t_max_ms", "distribution", "loss", "reorder_probability", \
      "reorder_extra_ms", "outage_start_ms", "outage_end_ms", "gilbert_elliott"

/// `stream`: the reference sent as setpoints over the commander's link.
void read_stream(YamlReader& top, Scenario& sc) {
  if (!top.has("stream")) return;
  YamlReader r = top.child("stream");
  r.known({"rate_hz", "link"});
  sc.stream.enabled = true;
  sc.stream.rate_hz = r.number("rate_hz", 1000.0, positive(100000.0));
  YamlReader l = r.child("link");
  l.known({SPLITLOOP_CHANNEL_KEYS});
  read_channel_keys(l, sc.stream.link);
  l.finish();
  r.finish();
}

// One spec for both directions, and optional per-direction overrides.
void read_network(YamlReader r, Scenario& sc) {
  r.known({SPLITLOOP_CHANNEL_KEYS, "uplink", "downlink"});
  net::ChannelSpec both;
  read_channel_keys(r, both);
  sc.uplink = sc.downlink = both;
  for (auto [key, spec] : {std::pair{"uplink", &sc.uplink}, std::pair{"downlink", &sc.downlink}}) {
    YamlReader d = r.child(key);
    d.known({SPLITLOOP_CHANNEL_KEYS});
    read_channel_keys(d, *spec);
    d.finish();
  }
  r.finish();
}

/// The reference (and an explicit start) inside the URDF's position and
/// velocity limits over the whole run, checked at 1 kHz before it starts:
/// a reference beyond them would only trip the guard at its first period.
void check_reference_limits(const Scenario& sc, const YamlReader& top) {
  const dynamics::Model& m = *sc.model;
  const int n = m.nv();
  using control::ReferenceType;
  const ReferenceType type = sc.reference.type;
  const std::string amplitude = type == ReferenceType::kFourier  ? "reference.fourier_a / fourier_b"
                                : type == ReferenceType::kSpline ? "reference.amplitude_deg_per_s"
                                                                 : "reference.amplitude_deg";
  const bool trajectory = type == ReferenceType::kTrajectory;
  const std::string position_keys =
      trajectory ? cat("the waypoints in reference.file (", sc.reference.source, ")")
      : type == ReferenceType::kSpline ? amplitude + ", reference.period_s or reference.base_deg"
                                       : amplitude + " or reference.base_deg";
  const std::string velocity_keys =
      trajectory ? "reference.limits.velocity (within the URDF's) or the waypoints' times"
      : type == ReferenceType::kSin || type == ReferenceType::kFourier
          ? amplitude + " or reference.frequency_hz"
          : amplitude;
  // in the joint's unit, to 4 significant digits (the limit is the URDF's, converted)
  const auto in_unit = [&](int i, double x, bool rate) {
    return dynamics::format_value(x, m.joint(i).type, rate ? Dim::kVelocity : Dim::kPosition);
  };
  const auto seconds = [](double t) {
    char text[32];
    std::snprintf(text, sizeof text, "%.4g", t);
    return std::string(text);
  };
  struct Worst {
    int joint = -1;
    double value = 0, beyond = 0;          // the value at the worst, and how far beyond the limit
    TimeNs t = -1, first = -1, last = -1;  // its time, and the span its joint is beyond
  };
  const auto refuse = [&](const Worst& w, const char* what, bool rate, const std::string& where,
                          const std::string& keys) {
    const int i = w.joint;
    const dynamics::JointLimits& l = m.joint(i).limits;
    const std::string range =
        rate ? cat("|", what, "| <= ", in_unit(i, l.velocity, true))
             : cat(in_unit(i, l.lower, false), " <= ", what, " <= ", in_unit(i, l.upper, false));
    const std::string when =
        w.t < 0
            ? ""
            : cat(" at t = ", seconds(to_seconds(w.t)), " s, the worst of the run (beyond from ",
                  seconds(to_seconds(w.first)), " to ", seconds(to_seconds(w.last)), " s)");
    throw Error(expected_found(where,
                               cat(range, " (joint '", m.joint(i).name, "': its URDF limit)"),
                               cat(in_unit(i, w.value, rate), when, ": change ", keys)));
  };
  if (sc.start == Start::kExplicit)
    for (int i = 0; i < n; ++i)
      if (sc.q0[i] < m.joint(i).limits.lower || sc.q0[i] > m.joint(i).limits.upper)
        refuse({i, sc.q0[i], 0, -1, -1, -1}, "q0", false, top.where("robot"), "robot.q0_deg");
  // the worst excursion beyond a limit over the whole run, not the first:
  // the first may be a rounding's 1e-11 where a spline overshoots by mm later
  const control::Reference ref(sc.reference);
  control::ReferenceSample s;
  const TimeNs end = from_seconds(sc.duration_s);
  std::vector<Worst> pos(static_cast<std::size_t>(n)), vel(static_cast<std::size_t>(n));
  const auto note = [](Worst& w, int i, double value, double beyond, TimeNs t) {
    if (beyond <= 0) return;
    if (w.first < 0) w.first = t;
    w.last = t;
    if (w.joint < 0 || beyond > w.beyond) {
      w.joint = i;
      w.value = value;
      w.beyond = beyond;
      w.t = t;
    }
  };
  for (TimeNs t = 0; t <= end; t += kNsPerMs) {
    ref.sample(t, s);
    for (int i = 0; i < n; ++i) {
      const dynamics::JointLimits& l = m.joint(i).limits;
      const auto k = static_cast<std::size_t>(i);
      note(pos[k], i, s.q[i], std::max(l.lower - s.q[i], s.q[i] - l.upper), t);
      note(vel[k], i, std::abs(s.v[i]), std::abs(s.v[i]) - l.velocity, t);
    }
  }
  // the joint that goes furthest beyond, in its own unit's terms: by the share of its range
  const auto worst_of = [&](const std::vector<Worst>& all, bool rate) {
    Worst w;
    double share = 0;
    for (int i = 0; i < n; ++i) {
      const Worst& x = all[static_cast<std::size_t>(i)];
      const dynamics::JointLimits& l = m.joint(i).limits;
      const double scale = rate ? l.velocity : std::max(l.upper - l.lower, 1e-9);
      if (x.joint >= 0 && x.beyond / scale > share) {
        share = x.beyond / scale;
        w = x;
      }
    }
    return w;
  };
  const Worst position = worst_of(pos, false), velocity = worst_of(vel, true);
  if (position.joint >= 0) refuse(position, "q_d", false, top.where("reference"), position_keys);
  if (velocity.joint >= 0) refuse(velocity, "q_d'", true, top.where("reference"), velocity_keys);
}

}  // namespace

std::string tuning_key(const Scenario& sc) {
  // FNV-1a over every value of the reference (and the placement)
  std::uint64_t h = 1469598103934665603ULL;
  const auto mix = [&](const std::string& text) {
    for (const unsigned char c : text) h = (h ^ c) * 1099511628211ULL;
  };
  const control::ReferenceSpec& r = sc.reference;
  const auto values = [&](const auto& xs) {
    for (const double x : xs) mix(shortest(x) + ",");
    mix(";");
  };
  mix(control::to_string(r.type) + node::to_string(sc.placement));
  values(std::vector<double>(r.base.data(), r.base.data() + r.base.size()));
  values(std::vector<double>(r.amplitude.data(), r.amplitude.data() + r.amplitude.size()));
  values(std::vector<double>{r.frequency_hz, r.step_time_s, r.period_s, r.smooth_s,
                             static_cast<double>(r.harmonics)});
  values(r.fourier_a);
  values(r.fourier_b);
  values(r.waypoints);
  values(r.waypoint_times);
  char digest[17];
  std::snprintf(digest, sizeof digest, "%016llx", static_cast<unsigned long long>(h));
  return cat(control::to_string(r.type), " reference, ", node::to_string(sc.placement),
             " placement (digest ", digest, ")");
}

std::string to_string(Start s) { return std::string(name_of(kStartNames, s)); }

std::string to_string(Scenario::Engine e) { return std::string(name_of(kEngineNames, e)); }

bool mujoco_available() noexcept {
#ifdef SPLITLOOP_WITH_MUJOCO
  return true;
#else
  return false;
#endif
}

bool is_paper_arm(const dynamics::Model& m) noexcept {
  return m.nv() == 3 && m.name() == "smart3s2_planar";
}

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw Error(
        expected_found("--set", "key=value (e.g. network.t_max_ms=30)", cat("'", text, "'")));
  return {text.substr(0, eq), text.substr(eq + 1)};
}

/// `goals`: the limits of the motions to goals sent at run time.
void read_goal_limits(YamlReader r, Scenario& sc) {
  r.known({"velocity", "acceleration", "jerk", "stream_timeout_ms"});
  const int n = sc.model->nv();
  const bool trajectory = sc.reference.type == control::ReferenceType::kTrajectory;
  sc.stream_timeout = from_seconds(r.number("stream_timeout_ms", 100.0, positive(10000.0)) * 1e-3);
  Vec v = trajectory ? sc.reference.limits.velocity : Vec(0.5 * sc.rejoin_limits.velocity);
  if (!trajectory)
    for (int i = 0; i < n && i < sc.safety.velocity_limit.size(); ++i)
      if (std::isfinite(sc.safety.velocity_limit[i]))
        v[i] = std::min(v[i], 0.5 * sc.safety.velocity_limit[i]);
  const Vec vel = r.joint_values("velocity", *sc.model, Dim::kVelocity, Plain::kSi, v, positive());
  // a goal is a motion someone asked for, not a recovery: at most the
  // rejoin's acceleration, and its velocity reached in no less than 0.2 s
  // (half the effort over a light wrist's inertia is thousands of rad/s^2)
  Vec a = trajectory ? sc.reference.limits.acceleration : sc.rejoin_limits.acceleration;
  if (!trajectory) a = a.cwiseMin(Vec(vel / 0.2));
  const Vec acc =
      r.joint_values("acceleration", *sc.model, Dim::kAcceleration, Plain::kSi, a, positive());
  const Vec jerk =
      r.joint_values("jerk", *sc.model, Dim::kJerk, Plain::kSi,
                     trajectory ? sc.reference.limits.jerk : Vec(acc / 0.05), positive());
  sc.goal_limits = {vel, acc, jerk};
  r.finish();
}

Scenario parse_scenario(const YAML::Node& root, const std::string& file,
                        std::shared_ptr<const FlagOrigins> flags) {
  YamlReader top(root, file, "", flags);
  top.known({"name", "robot", "plant", "uncertainty", "reference", "controller", "estimator",
             "safety", "placement", "timing", "network", "duration_s", "settling_s", "seed",
             "log_rate_hz", "diagnose_model_term", "goals", "stream"});
  Scenario sc;
  sc.file = file;
  const std::filesystem::path dir = folder_of(file);
  sc.name =
      top.string("name", file.empty() ? "scenario" : std::filesystem::path(file).stem().string());
  sc.placement = top.option("placement", node::Placement::kSplit, node::kPlacementNames);
  read_robot(top.child("robot"), dir, sc);
  read_plant(top.child("plant"), dir, sc);
  read_uncertainty(top.child("uncertainty"), sc);
  read_reference(top.child("reference"), dir, sc);
  read_controller(top.child("controller"), sc);
  read_estimator(top.child("estimator"), sc);
  read_safety(top.child("safety"), sc);
  read_goal_limits(top.child("goals"), sc);
  read_timing(top.child("timing"), sc);
  read_network(top.child("network"), sc);
  read_stream(top, sc);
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
    cosim::validate(cosim_config(sc));
  } catch (const Error& e) {
    throw Error(cat(file, ": ", e.what()));
  }
  check_reference_limits(sc, top);
  if (!sc.tuned_for.empty() && sc.tuned_for != tuning_key(sc))
    sc.warnings.push_back(cat(top.where("controller"), ": controller.w_max was tuned for a ",
                              sc.tuned_for, ", this run is a ", tuning_key(sc),
                              ": the gains may not dominate its uncertainty (tune again: "
                              "splitloop tune, docs/controller.md)"));
  return sc;
}

std::shared_ptr<const FlagOrigins> apply_overrides(YAML::Node& root,
                                                   const std::vector<Override>& overrides) {
  auto flags = std::make_shared<FlagOrigins>();
  const auto& paths = scenario_path_keys();
  for (const auto& [key, value] : overrides) {
    // a path typed on the command line is the shell's: relative to the folder run from
    const bool path = std::find(paths.begin(), paths.end(), key) != paths.end() && !value.empty() &&
                      !std::filesystem::path(value).is_absolute();
    set_path(root, key, path ? yaml_quoted(resolve_path(value, {})) : value);
    (*flags)[key] = cat("--set ", key, "=", value);
  }
  return flags;
}

// `root` is a handle: the overrides are set in the tree it holds
Scenario parse_scenario(YAML::Node root, const std::string& file,
                        const std::vector<Override>& overrides) {
  const auto flags = apply_overrides(root, overrides);
  return parse_scenario(root, file, flags);
}

// Every key of a scenario that holds a path: the one list the writers rebase.
const std::vector<std::string>& scenario_path_keys() {
  static const std::vector<std::string> keys = {"robot.urdf", "plant.urdf", "reference.file"};
  return keys;
}

void rebase_scenario_paths(YAML::Node& root, const std::filesystem::path& from,
                           const std::filesystem::path& to) {
  if (!root.IsMap()) return;
  for (const std::string& dotted : scenario_path_keys()) {
    const auto dot = dotted.find('.');
    YAML::Node section = root[dotted.substr(0, dot)];  // a handle into the tree
    if (!section || !section.IsMap()) continue;
    const std::string key = dotted.substr(dot + 1);
    const YAML::Node value = section[key];
    if (!value || !value.IsScalar() || value.Scalar().empty()) continue;
    section[key] = relative_path(resolve_path(value.Scalar(), from), to);
  }
}

Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides) {
  return parse_scenario(load_yaml(path), path, overrides);
}

Scenario scenario_from_text(const std::string& yaml, const std::string& file,
                            const std::vector<Override>& overrides) {
  return parse_scenario(parse_yaml(yaml, file), file, overrides);
}

}  // namespace splitloop::scenario
