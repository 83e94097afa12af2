#include "splitloop/study/identification_path.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/regressor.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/scenario/system.hpp"

namespace splitloop::study {
namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <typename V>
nlohmann::json vec_json(const V& v) {
  nlohmann::json j = nlohmann::json::array();
  for (int i = 0; i < static_cast<int>(v.size()); ++i) j.push_back(v[i]);
  return j;
}

nlohmann::json validation_json(const identification::Validation& v) {
  return {{"rms_error_nm", vec_json(v.rms_error)},
          {"rms_torque_nm", vec_json(v.rms_torque)},
          {"relative", vec_json(v.relative())}};
}

/// `xml` with an XML comment `note` after its declaration (or first).
std::string with_note(const std::string& xml, std::string note) {
  for (std::size_t p; (p = note.find("--")) != std::string::npos;) note.replace(p, 2, "- -");
  const std::string comment = "<!-- " + note + " -->\n";
  const std::size_t end = xml.rfind("<?xml", 0) == 0 ? xml.find("?>") : std::string::npos;
  if (end == std::string::npos) return comment + xml;
  return xml.substr(0, end + 2) + "\n" + comment + xml.substr(end + 2);
}

}  // namespace

ExciteOutcome excite(const ExciteRequest& r, std::vector<std::string>* warnings) {
  if (!(r.duration_s > 0.0) || !std::isfinite(r.duration_s))
    throw Error(expected_found("excitation duration (--duration-s)", "> 0 [s]", cat(r.duration_s)));
  if (!r.out.empty()) scenario::prepare_output_folder(r.out);  // before the search, not after it
  const auto t0 = std::chrono::steady_clock::now();
  ExciteOutcome e{dynamics::load_urdf(r.urdf, warnings), r.options, 1, {}, 0, {}, {}};
  // whole periods: the run repeats the period, so its log averages over them
  e.periods = std::max(1.0, std::round(r.duration_s / e.options.period_s));
  e.options.period_s = r.duration_s / e.periods;
  e.excitation = identification::design_excitation(e.model, e.options);
  e.seconds = since(t0);
  const std::string file = r.out.empty()
                               ? std::string("excitation.yaml")
                               : (std::filesystem::path(r.out) / "excitation.yaml").string();
  e.scenario_text = excitation_scenario(e.excitation.reference, r.urdf, r.base, r.duration_s, file);
  if (!r.out.empty()) {
    results::write_file(file, e.scenario_text);
    (void)scenario::load_scenario(file);  // it must run as written
    e.scenario_file = file;
  }
  return e;
}

nlohmann::json excite_json(const ExciteOutcome& e) {
  const identification::Excitation& x = e.excitation;
  nlohmann::json joints = nlohmann::json::array();
  for (int i = 0; i < e.model.nv(); ++i) {
    const dynamics::JointLimits& l = e.model.joint(i).limits;
    joints.push_back({{"name", e.model.joint(i).name},
                      {"position_min", x.position_min[i]},
                      {"position_max", x.position_max[i]},
                      {"lower", l.lower},
                      {"upper", l.upper},
                      {"velocity_peak", x.velocity_peak[i]},
                      {"acceleration_peak", x.acceleration_peak[i]},
                      {"torque_peak", x.torque_peak[i]},
                      {"effort", l.effort}});
  }
  return {{"robot", e.model.name()},          {"harmonics", e.options.harmonics},
          {"period_s", e.options.period_s},   {"periods", e.periods},
          {"condition", x.condition},         {"start_condition", x.start_condition},
          {"evaluations", x.evaluations},     {"seconds", e.seconds},
          {"scenario_file", e.scenario_file}, {"joints", joints}};
}

IdentifyOutcome identify(const IdentifyRequest& r, std::vector<std::string>* warnings) {
  const auto t0 = std::chrono::steady_clock::now();
  IdentifyOutcome o{dynamics::read_urdf_text(r.robot), dynamics::load_urdf(r.robot, warnings)};
  const identification::MotionLog log = read_motion_log(r.log, r.columns, &o.used);
  o.log_rows = log.rows();
  o.data = identification::prepare(log, r.options);
  o.estimate = identification::estimate(o.prior, o.data, r.options);
  const identification::Estimate& est = o.estimate;
  o.realisation = identification::realise(o.prior, est.base, est.value, est.std_dev);
  o.seconds = since(t0);
  if (!r.truth.empty()) {
    // a simulated run's true plant: its base parameters beside the estimates
    const scenario::Scenario sc = scenario::load_scenario(r.truth);
    const auto plant = scenario::make_plant(sc);
    if (plant->model().nv() != o.prior.nv())
      throw Error(expected_found(cat("the true plant of ", r.truth, "'s joints"),
                                 cat(o.prior.nv(), " (the prior's)"), cat(plant->model().nv())));
    o.truth = est.base.of(dynamics::model_parameters(plant->model(), est.base.layout));
  }
  const dynamics::Model identified(o.realisation.spec);
  o.self = identification::validate(identified, o.data, o.realisation.offsets);
  if (!r.validate.empty()) {
    const identification::MotionLog log2 = read_motion_log(r.validate, r.columns);
    const identification::Prepared data2 = identification::prepare(log2, r.options);
    o.validation = identification::validate(identified, data2, o.realisation.offsets);
    o.prior_on_validation = identification::validate(o.prior, data2);
  }
  return o;
}

nlohmann::json identify_json(const IdentifyRequest& r, const IdentifyOutcome& o) {
  const identification::Estimate& est = o.estimate;
  nlohmann::json j;
  j["log"] = r.log;
  j["robot"] = r.robot;
  j["columns"] = o.used;
  j["seconds"] = o.seconds;
  j["samples"] = o.data.rows();
  j["equations"] = est.equations;
  j["condition"] = est.condition;
  j["base_parameters"] = nlohmann::json::array();
  for (int i = 0; i < est.base.rank; ++i)
    j["base_parameters"].push_back({{"combination", est.base.describe(i)},
                                    {"standard", est.base.independent[static_cast<std::size_t>(i)]},
                                    {"estimate", est.value[i]},
                                    {"std_dev", est.std_dev[i]},
                                    {"relative_std_pct", est.relative_std_pct(i)}});
  if (o.truth.size()) j["truth"] = {{"scenario", r.truth}, {"base_parameters", vec_json(o.truth)}};
  j["sigma_nm"] = vec_json(est.sigma);
  // per joint, how certain its parameters are: what tune --model-error-from reads
  const identification::JointUncertainty certainty =
      identification::joint_uncertainty(est, o.prior.nv());
  j["joints"] = nlohmann::json::array();
  for (int i = 0; i < o.prior.nv(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    j["joints"].push_back({{"name", o.prior.joint(i).name},
                           {"relative_std_pct", certainty.relative_std_pct[k]},
                           {"left_out", certainty.left_out[k]}});
  }
  const identification::Realisation& real = o.realisation;
  j["realisation"] = {{"exact", real.exact},
                      {"base_residual", real.base_residual},
                      {"iterations", real.iterations},
                      {"notes", real.notes}};
  j["self_validation"] = validation_json(o.self);
  if (o.validation) {
    j["validation"] = validation_json(*o.validation);
    j["validation"]["log"] = r.validate;
    j["prior_validation"] = validation_json(*o.prior_on_validation);
  }
  return j;
}

std::string identified_urdf(const IdentifyRequest& r, const IdentifyOutcome& o) {
  return with_note(dynamics::update_urdf(o.prior_text, o.realisation.spec, r.robot),
                   cat("Identified by splitloop identify from ", r.log, " (prior: ", r.robot,
                       "): every moving link's inertial and every moving "
                       "joint's dynamics come from the log; the rest, "
                       "comments included, is the prior's."));
}

std::string residuals_csv(const IdentifyOutcome& o) {
  const identification::Prepared& d = o.data;
  std::ostringstream out;
  out << std::setprecision(9) << "t";
  for (const char* c : {"q", "v", "a", "tau", "predicted"})
    for (int i = 0; i < d.n; ++i) out << "," << c << i + 1;
  out << "\n";
  for (std::size_t k = 0; k < d.rows(); ++k) {
    out << d.t[k];
    for (const std::vector<double>* col : {&d.q, &d.v, &d.a, &d.tau, &o.self.predicted})
      for (int i = 0; i < d.n; ++i) out << "," << (*col)[k * static_cast<std::size_t>(d.n) + i];
    out << "\n";
  }
  return out.str();
}

}  // namespace splitloop::study
