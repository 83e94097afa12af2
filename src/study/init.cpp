#include "splitloop/study/init.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/scenario/yaml_reader.hpp"
#include "splitloop/study/tuning_io.hpp"

namespace splitloop::study {
namespace {

constexpr double kDeg = M_PI / 180.0;

/// "[a, b, c]" of values rounded to `digits` significant digits.
std::string list(const std::vector<double>& xs, int digits = 4) {
  std::string s = "[";
  for (std::size_t i = 0; i < xs.size(); ++i) {
    char text[32];
    std::snprintf(text, sizeof text, "%.*g", digits, xs[i]);
    s += (i ? ", " : "") + std::string(text);
  }
  return s + "]";
}

/// The reference init chooses: per joint base (mid-range), amplitude, and
/// one frequency for all, in SI (rad or m).
struct Motion {
  std::vector<double> base, amplitude;
  double frequency_hz = 0.25;
};

Motion choose_motion(const dynamics::Model& m) {
  Motion out;
  double f = 0.25;
  for (int i = 0; i < m.nv(); ++i) {
    const dynamics::JointLimits& l = m.joint(i).limits;
    const bool revolute = m.joint(i).type == dynamics::JointType::kRevolute;
    const bool bounded = std::isfinite(l.lower) && std::isfinite(l.upper);
    const double mid = bounded ? 0.5 * (l.lower + l.upper) : 0.0;
    const double cap = revolute ? 30.0 * kDeg : 0.1;  // [rad] or [m]
    const double amplitude = bounded ? std::min(cap, 0.25 * 0.5 * (l.upper - l.lower)) : cap;
    out.base.push_back(mid);
    out.amplitude.push_back(amplitude);
    if (std::isfinite(l.velocity) && amplitude > 0)
      f = std::min(f, 0.5 * l.velocity / (2.0 * M_PI * amplitude));
  }
  out.frequency_hz = std::floor(f * 1000.0) / 1000.0;  // rounded down: stays inside
  return out;
}

Vec as_vec(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

/// Per joint: `revolute` for a revolute joint, `prismatic` for a prismatic one.
std::vector<double> by_kind(const dynamics::Model& m, double revolute, double prismatic) {
  std::vector<double> v;
  for (int i = 0; i < m.nv(); ++i)
    v.push_back(m.joint(i).type == dynamics::JointType::kPrismatic ? prismatic : revolute);
  return v;
}

/// The tune command that reproduces init's W_max, exactly as init ran it.
std::string tune_command(const std::string& out, double pct, const InitOptions& o) {
  std::string c = cat("splitloop tune ", std::filesystem::path(out).filename().string(),
                      " --model-error-pct ", scenario::yaml_number(pct));
  if (o.tune_samples != tuning::TuningOptions().samples) c += cat(" --samples ", o.tune_samples);
  return c;
}

std::string scenario_text(const std::string& urdf, const std::string& out, const InitOptions& o,
                          const dynamics::Model& m, const Motion& motion, double pct,
                          const std::vector<double>& w_max, const std::string& tuned_for = "") {
  const std::filesystem::path dir = scenario::folder_of(out);
  const int n = m.nv();
  std::ostringstream y;
  y << "# A first scenario for '" << m.name() << "' (" << n << " joints), written by `splitloop "
    << "init`.\n"
       "# It runs as written (`splitloop run "
    << std::filesystem::path(out).filename().string()
    << "`); every key: docs/scenarios.md.\n"
       "# REQUIRED marks what this arm must state (the paper's defaults fit only its\n"
       "# SMART3-S2); every other value is the default or init's choice, explained.\n"
       "# Next: excite --base this file, run, identify, tune (docs/identification.md).\n"
    << "name: " << std::filesystem::path(out).stem().string() << "\n\n"
    << "robot:\n"
    << "  urdf: "
    << scenario::yaml_quoted(scenario::relative_path(scenario::resolve_path(urdf, {}), dir))
    << "   # the controller's model\n"
    << "  start: on_reference   # the arm placed on its reference at t = 0\n\n"
    << "plant:                  # the simulated \"true\" arm\n";
  if (!o.plant_urdf.empty())
    y << "  urdf: "
      << scenario::yaml_quoted(
             scenario::relative_path(scenario::resolve_path(o.plant_urdf, {}), dir))
      << "   # the true arm (the uncertainty below applies on top)\n";
  y << "  integrator: rk4       # a friction too stiff for it (a light link) is integrated\n"
       "                        # implicitly, and the run says so (docs/plant.md)\n"
       "  substep_ms: 0.1\n"
       "  actuator_lag_ms: 0.5  # the drives' current loop, first order (assumed)\n\n"
       "uncertainty:            # how the true arm differs from the model\n";
  if (o.plant_urdf.empty())
    y << "  random_parameter_pct: " << scenario::yaml_number(pct)
      << "   # every inertial parameter and friction coefficient within +-"
      << scenario::yaml_number(pct)
      << " %\n"
         "  seed: 1               # the same true arm for every run seed\n";
  else
    y << "  random_parameter_pct: 0   # the true arm is plant.urdf as it is\n";
  y << "  sign_smoothing: " << list(by_kind(m, 0.01, 0.001))
    << "  # rad/s or m/s: the true arm's Coulomb sign, tanh(v / v_eps)\n\n"
       "reference:              # REQUIRED for this arm: its amplitudes (and base)\n"
       "  type: sin\n"
    << "  base_deg: " << scenario::yaml_deg_list(m, as_vec(motion.base), 4)
    << "        # the middle of each joint's range (deg; a prismatic joint's in mm)\n"
    << "  amplitude_deg: " << scenario::yaml_deg_list(m, as_vec(motion.amplitude), 4)
    << "   # a quarter of the half-range, at most 30 deg (100 mm)\n"
    << "  frequency_hz: " << scenario::yaml_number(motion.frequency_hz)
    << "   # peak speed at most half of each joint's velocity limit\n\n"
       "controller:\n"
       "  law: sosm\n"
       "  beta: 10\n"
       "  alpha_star: 0.9\n"
    << "  w_max: " << list(w_max, 5) << "   # REQUIRED for this arm [rad/s^3 or m/s^3]: `"
    << tune_command(out, pct, o)
    << "`\n"
       "                        # (the model off by up to that much), margin 2; tune again\n"
       "                        # for the identified model (--model-error-from)\n"
    << (tuned_for.empty() ? std::string()
                          : "  tuned_for: " + scenario::yaml_quoted(tuned_for) +
                                "   # what W_max is for: another reference is warned about\n")
    << "  # The friction compensation is what a real arm's tracking depends on most:\n"
       "  sign_smoothing: auto  # its Coulomb sign fades out below 1 % of each joint's velocity\n"
       "                        # limit: at rest the estimate's sign is noise, and a full\n"
       "                        # compensation of it would push the arm (docs/controller.md)\n"
       "  friction_on_rc: true  # split: the friction terms of n^ from the RC's fresh sample\n"
       "                        # (a stale Coulomb sign is the first thing that hurts split)\n"
       "  friction_velocity: reference  # friction feed-forward on q_d' while the reference\n"
       "                        # moves: no estimator lag or noise at the reversals\n"
       "  coulomb_fraction: 1   # the share of the model's Coulomb friction compensated: an\n"
       "                        # identified one is the arm's, and 1 can overshoot at the\n"
       "                        # reversals; sweep 0.4..1 (docs/controller.md)\n\n"
       "placement: split        # local (all on the RC), central (all on the MC), split\n"
       "network:\n"
       "  t_max_ms: 0           # the random delay's bound each way; the paper's split case: 30\n\n"
       "safety:                 # the RC's guard (docs/safety.md)\n"
       "  stale_ms: 50          # no fresh command for this long: hold, resume on a fresh "
       "stream\n\n"
    << "duration_s: " << scenario::yaml_number(o.duration_s) << "\n"
    << "settling_s: 2\n"
       "seed: 1\n";
  return y.str();
}

}  // namespace

InitResult init_scenario(const std::string& urdf, const std::string& out, const InitOptions& o) {
  if (!(o.model_error_pct > 0.0 && o.model_error_pct < 100.0))
    throw Error(
        expected_found("init: model error", "a percentage in (0, 100)", cat(o.model_error_pct)));
  const dynamics::Model m = dynamics::load_urdf(urdf);
  const Motion motion = choose_motion(m);
  const std::vector<double> placeholder(static_cast<std::size_t>(m.nv()), 1.0);
  tuning::TuningOptions options;
  options.samples = o.tune_samples;
  // the gains for the box; a box the arm's coupling cannot take is shrunk
  // (bisected on its log, to 10 %) until it can, down to a tenth
  const auto attempt = [&](double pct, TuneOutcome& t) {
    TuningInput in;
    in.scenario =
        scenario::scenario_from_text(scenario_text(urdf, out, o, m, motion, pct, placeholder), out);
    try {  // for the model off by the box: the true arm is what a user does not have
      t = tune_scenario(in, std::vector<double>(static_cast<std::size_t>(m.nv()), pct), options);
      return true;
    } catch (const tuning::BoxTooLarge&) {
      return false;
    }
  };
  InitResult r;
  TuneOutcome t;
  double pct = o.model_error_pct;
  if (!attempt(pct, t)) {
    double lo = o.model_error_pct / 10, hi = o.model_error_pct;
    if (!attempt(lo, t))
      throw Error(cat("init: no W_max can be certified for '", m.name(), "' even with its model ",
                      lo,
                      " % off: its joints' coupling through B^-1 is too strong for the SOSM's "
                      "condition (docs/controller.md, \"Choosing W_max\")"));
    while (hi - lo > 0.1 * lo) {
      const double mid = std::sqrt(lo * hi);
      (attempt(mid, t) ? lo : hi) = mid;
    }
    pct = std::floor(lo * 10.0) / 10.0;
    if (!attempt(pct, t)) throw Error("init: the shrunk error box did not tune again");
  }
  r.model_error_pct = pct;
  r.w_max.assign(t.w_max.data(), t.w_max.data() + t.w_max.size());
  const scenario::Scenario tuned =
      scenario::scenario_from_text(scenario_text(urdf, out, o, m, motion, pct, r.w_max), out);
  r.yaml = scenario_text(urdf, out, o, m, motion, pct, r.w_max, scenario::tuning_key(tuned));
  const scenario::Scenario check =
      scenario::scenario_from_text(r.yaml, out);  // it must load as written
  r.warnings = check.warnings;
  return r;
}

}  // namespace splitloop::study
