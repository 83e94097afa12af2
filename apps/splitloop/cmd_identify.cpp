// `splitloop identify LOG.csv --robot PRIOR.urdf --out identified.urdf`:
// the robot's base parameters from a logged run, with their standard
// deviations, written back into the prior's URDF as a physically consistent
// model (docs/identification.md).

#include <chrono>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "warnings.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/regressor.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/study/identification_io.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/system.hpp"
#include "splitloop/identification/identify.hpp"
#include "splitloop/identification/realise.hpp"

namespace splitloop::app {
namespace {

template <typename V>
nlohmann::json vec_json(const V& v) {
  nlohmann::json j = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) j.push_back(v[i]);
  return j;
}

void print_validation(const char* title, const identification::Validation& v) {
  std::cout << title << "\n  joint   RMS error [N m]   torque RMS [N m]   relative\n";
  for (int i = 0; i < v.rms_error.size(); ++i)
    std::cout << "  " << std::setw(5) << i + 1 << std::setw(18) << v.rms_error[i] << std::setw(19)
              << v.rms_torque[i] << std::setw(10) << std::setprecision(3) << 100.0 * v.relative()[i]
              << " %" << std::setprecision(6) << "\n";
}

nlohmann::json validation_json(const identification::Validation& v) {
  return {{"rms_error_nm", vec_json(v.rms_error)},
          {"rms_torque_nm", vec_json(v.rms_torque)},
          {"relative", vec_json(v.relative())}};
}

/// t, q_i, v_i, a_i, tau_i (logged, filtered), predicted_i per sample.
void write_residuals(const std::string& path, const identification::Prepared& d,
                     const identification::Validation& v) {
  std::ostringstream out;
  out << std::setprecision(9) << "t";
  for (const char* c : {"q", "v", "a", "tau", "predicted"})
    for (int i = 0; i < d.n; ++i) out << "," << c << i + 1;
  out << "\n";
  for (std::size_t k = 0; k < d.rows(); ++k) {
    out << d.t[k];
    for (const std::vector<double>* col : {&d.q, &d.v, &d.a, &d.tau, &v.predicted})
      for (int i = 0; i < d.n; ++i) out << "," << (*col)[k * static_cast<std::size_t>(d.n) + i];
    out << "\n";
  }
  results::write_file(path, out.str());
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

int run_identify(const IdentifyArgs& a) {
  // where it writes, before the work
  for (const std::string* file : {&a.out, &a.json, &a.residuals})
    if (!file->empty()) scenario::prepare_output_file(*file);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string prior_text = dynamics::read_urdf_text(a.robot);  // kept for update_urdf
  std::vector<std::string> warnings;
  const dynamics::Model prior = dynamics::load_urdf(a.robot, &warnings);
  report_warnings(warnings);
  std::string used;
  const identification::MotionLog log = study::read_motion_log(a.log, a.columns, &used);
  const identification::Prepared data = identification::prepare(log, a.options);
  const identification::Estimate est = identification::estimate(prior, data, a.options);
  const identification::Realisation real =
      identification::realise(prior, est.base, est.value, est.std_dev);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::cout << "identified '" << prior.name() << "' from " << a.log << " (" << used << ", "
            << log.rows() << " rows; " << data.rows() << " samples at " << data.rate_hz
            << " Hz after a " << a.options.cutoff_hz << " Hz zero-phase Butterworth, "
            << est.equations << " torque equations) in " << seconds << " s\n";
  std::cout << est.base.rank << " base parameters of " << est.base.layout.size()
            << " standard ones; weighted least squares, condition number " << est.condition
            << "\n\n";
  // A simulated run's true plant, when given: its base parameters beside the estimates.
  Eigen::VectorXd truth;
  if (!a.truth.empty()) {
    const scenario::Scenario sc = scenario::load_scenario(a.truth);
    const auto plant = scenario::make_plant(sc);
    if (plant->model().nv() != prior.nv())
      throw Error(expected_found(cat("the true plant of ", a.truth, "'s joints"),
                                 cat(prior.nv(), " (the prior's)"), cat(plant->model().nv())));
    truth = est.base.of(dynamics::model_parameters(plant->model(), est.base.layout));
  }
  std::cout << std::left << std::setw(6) << "#" << std::setw(14) << "estimate" << std::setw(12)
            << "std dev" << std::setw(9) << "%sigma";
  if (truth.size()) std::cout << std::setw(14) << "true" << std::setw(10) << "error %";
  std::cout << "base parameter\n";
  for (int i = 0; i < est.base.rank; ++i) {
    std::cout << std::left << std::setw(6) << i + 1 << std::setw(14) << est.value[i]
              << std::setw(12) << est.std_dev[i] << std::setw(9) << std::setprecision(3)
              << est.relative_std_pct(i);
    if (truth.size()) {
      std::cout << std::setprecision(6) << std::setw(14) << truth[i] << std::setprecision(3)
                << std::setw(10);
      if (truth[i] != 0.0)
        std::cout << 100.0 * (est.value[i] - truth[i]) / std::abs(truth[i]);
      else
        std::cout << "(true 0)";
    }
    std::cout << std::setprecision(6) << est.base.describe(i) << "\n";
  }
  std::cout << "\nresidual sigma per joint [N m]:";
  for (int i = 0; i < est.sigma.size(); ++i) std::cout << " " << est.sigma[i];
  std::cout << "\n\nthe written model: ";
  for (const std::string& note : real.notes) std::cout << note << "\n";
  if (real.offsets.size() > 0)
    std::cout << "torque offsets (not representable in URDF) [N m]: " << real.offsets.transpose()
              << "\n";

  const dynamics::Model identified(real.spec);
  const identification::Validation self = identification::validate(identified, data, real.offsets);
  print_validation("\nthe identified model on this log:", self);

  nlohmann::json j;
  j["log"] = a.log;
  j["robot"] = a.robot;
  j["columns"] = used;
  j["seconds"] = seconds;
  j["samples"] = data.rows();
  j["equations"] = est.equations;
  j["condition"] = est.condition;
  j["base_parameters"] = nlohmann::json::array();
  for (int i = 0; i < est.base.rank; ++i)
    j["base_parameters"].push_back({{"combination", est.base.describe(i)},
                                    {"standard", est.base.independent[static_cast<std::size_t>(i)]},
                                    {"estimate", est.value[i]},
                                    {"std_dev", est.std_dev[i]},
                                    {"relative_std_pct", est.relative_std_pct(i)}});
  if (truth.size()) {
    j["truth"] = {{"scenario", a.truth}, {"base_parameters", vec_json(truth)}};
  }
  j["sigma_nm"] = vec_json(est.sigma);
  // per joint, how certain its parameters are: what tune --model-error-from reads
  const identification::JointUncertainty certainty =
      identification::joint_uncertainty(est, prior.nv());
  j["joints"] = nlohmann::json::array();
  for (int i = 0; i < prior.nv(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    j["joints"].push_back({{"name", prior.joint(i).name},
                           {"relative_std_pct", certainty.relative_std_pct[k]},
                           {"left_out", certainty.left_out[k]}});
  }
  j["realisation"] = {{"exact", real.exact},
                      {"base_residual", real.base_residual},
                      {"iterations", real.iterations},
                      {"notes", real.notes}};
  j["self_validation"] = validation_json(self);

  if (!a.validate.empty()) {
    const identification::MotionLog log2 = study::read_motion_log(a.validate, a.columns);
    const identification::Prepared data2 = identification::prepare(log2, a.options);
    const identification::Validation v = identification::validate(identified, data2, real.offsets);
    print_validation(cat("\nvalidation on ", a.validate, ":").c_str(), v);
    const identification::Validation before = identification::validate(prior, data2);
    print_validation("the prior model on the same log, for comparison:", before);
    j["validation"] = validation_json(v);
    j["validation"]["log"] = a.validate;
    j["prior_validation"] = validation_json(before);
  }

  if (!a.residuals.empty()) write_residuals(a.residuals, data, self);
  results::write_file(
      a.out, with_note(dynamics::update_urdf(prior_text, real.spec, a.robot),
                       cat("Identified by splitloop identify from ", a.log, " (prior: ", a.robot,
                           "): every moving link's inertial and every moving "
                           "joint's dynamics come from the log; the rest, "
                           "comments included, is the prior's.")));
  std::cout << "\nwrote " << a.out << "\n";
  if (!a.json.empty()) results::write_file(a.json, j.dump(1) + "\n");
  return 0;
}

}  // namespace splitloop::app
