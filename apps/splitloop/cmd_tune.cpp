// `splitloop tune SCENARIO.yaml [--out tuned.yaml]`: W_max of the SOSM for
// the scenario's robot, uncertainty, reference and placement, with the margin
// per joint (docs/controller.md, "Choosing W_max").

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "warnings.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/experiment/outputs.hpp"
#include "splitloop/experiment/paths.hpp"
#include "splitloop/experiment/tuning_io.hpp"

namespace splitloop::app {
namespace {

struct TuneArgs {
  std::string scenario, out;
  std::vector<std::string> set;
  tuning::TuningOptions options;
  double step_ms = 1.0;
  double model_error_pct = 0.0;
};

std::string fixed(double x, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

int run(TuneArgs a) {
  std::vector<experiment::Override> overrides;
  for (const auto& s : a.set) overrides.push_back(experiment::parse_override(s));
  const experiment::TuningInput in = experiment::load_for_tuning(a.scenario, overrides);
  report_warnings(in.scenario.warnings);
  const experiment::Scenario& sc = in.scenario;
  a.options.step_s = a.step_ms * 1e-3;
  const tuning::TuningProblem problem = experiment::tuning_problem(sc, a.model_error_pct);
  const auto t0 = std::chrono::steady_clock::now();
  const tuning::TuningResult r = tuning::tune(problem, a.options);
  // the one robot the scenario simulates, for its own margin
  tuning::TuningOptions one = a.options;
  one.samples = 1;
  std::optional<tuning::TuningResult> own;
  std::string own_error;
  try {
    own = tuning::tune(experiment::tuning_problem(sc), one);
  } catch (const Error& e) {  // the box may be certified where the simulated robot is not
    own_error = e.what();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const int n = sc.model->nv();
  std::cout << "tune '" << sc.name << "': " << control::to_string(sc.reference.type)
            << " reference over " << sc.duration_s << " s (" << r.grid_points << " points, "
            << r.excluded_points << " next to a sign reversal or corner left out of F), "
            << node::to_string(sc.placement) << " placement";
  if (sc.placement == node::Placement::kSplit)
    std::cout << ", model term up to " << fixed(problem.model_term_age_s * 1e3, 1) << " ms old";
  if (sc.placement == node::Placement::kCentral)
    std::cout << " (its delay is inside the loop, which no bound on s'' covers: W_max as for a "
                 "fresh model)";
  std::cout << "\n" << r.samples << " true robots: ";
  if (a.model_error_pct > 0)
    std::cout << "the model with every parameter off by up to " << a.model_error_pct << " %";
  else
    std::cout << "the uncertainty profile and " << r.samples - 1 << " corners of its box";
  std::cout << "; alpha* " << problem.alpha_star << ", beta " << problem.beta << " 1/s, "
            << (problem.form == control::SosmForm::kPaper ? "paper" : "compensated")
            << " form, margin " << a.options.margin << "; " << fixed(seconds, 2) << " s\n\n";

  const auto col = [](std::ostream& os, int w) -> std::ostream& { return os << std::setw(w); };
  std::cout << std::left << std::setw(8) << "joint" << std::right;
  for (const char* h :
       {"F fresh", "F", "G1", "G2", "W needed", "W_max", "margin", "eta jump", "age jump"})
    col(std::cout, 11) << h;
  col(std::cout, 13) << "run's plant";
  const bool given = in.given_w_max.size() == n;
  if (given) col(std::cout, 12) << "given W_max" << std::setw(8) << "margin";
  std::cout << "\n" << std::left << std::setw(8) << "" << std::right;
  for (const char* u : {"rad/s3", "rad/s3", "", "", "rad/s3", "rad/s3", "", "rad/s2", "rad/s2"})
    col(std::cout, 11) << u;
  col(std::cout, 13) << "margin";
  if (given) col(std::cout, 12) << "rad/s3";
  std::cout << "\n";
  // written with 4 significant digits, rounded up: the margins stay as chosen
  Vec w_max = r.w_max;
  for (int i = 0; i < n; ++i) {
    const double unit = std::pow(10.0, std::floor(std::log10(w_max[i])) - 3);
    char text[32];
    std::snprintf(text, sizeof text, "%.4g", std::ceil(w_max[i] / unit) * unit);
    w_max[i] = std::strtod(text, nullptr);  // 814.3, not 814.3000000000001
  }
  const Vec chosen = r.margin_of(w_max);
  const Vec theirs = given ? r.margin_of(in.given_w_max) : Vec();
  const Vec on_own = own ? own->margin_of(w_max) : Vec::Zero(n);
  for (int i = 0; i < n; ++i) {
    std::cout << std::left << std::setw(8) << i + 1 << std::right;
    col(std::cout, 11) << fixed(r.f_model[i], 1);
    col(std::cout, 11) << fixed(r.f[i], 1);
    col(std::cout, 11) << fixed(r.g_min[i], 3);
    col(std::cout, 11) << fixed(r.g_max[i], 3);
    col(std::cout, 11) << fixed(r.w_required[i], 0);
    col(std::cout, 11) << fixed(w_max[i], 0);
    col(std::cout, 11) << fixed(chosen[i], 2);
    col(std::cout, 11) << fixed(r.eta_jump[i], 2);
    col(std::cout, 11) << fixed(r.age_jump[i], 2);
    col(std::cout, 13) << (own ? fixed(on_own[i], 2) : std::string("-"));
    if (given) {
      col(std::cout, 12) << fixed(in.given_w_max[i], 0);
      col(std::cout, 8) << fixed(theirs[i], 2);
    }
    std::cout << "\n";
  }
  double worst = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) worst = std::max(worst, r.coupling(i, j));
  std::cout << "\nF: bound of |(G w_eq)_i| along the reference, w_eq = eta' + beta eta; G = B^-1 B^"
               " (G1..G2 its diagonal's range, largest off-diagonal "
            << fixed(worst, 3)
            << ", solved as coupling); margin: W_max over the sufficient bound with the other "
               "joints at their W_max (< 1: not certified); run's plant: the margin on the one "
               "robot the scenario simulates\n";
  if (!own) std::cout << "the run's plant is not certified: " << own_error << "\n";

  if (!a.out.empty()) {
    std::ostringstream cmd;
    cmd << "splitloop tune " << a.scenario;
    for (const auto& s : a.set) cmd << " --set " << s;
    if (a.options.margin != tuning::TuningOptions{}.margin) cmd << " --margin " << a.options.margin;
    if (a.model_error_pct > 0) cmd << " --model-error-pct " << a.model_error_pct;
    std::vector<std::string> comment = {
        cat("W_max written by `", cmd.str(), "` (docs/controller.md, \"Choosing W_max\")."),
        cat("Margin per joint over the sufficient bound:")};
    for (int i = 0; i < n; ++i) comment.back() += cat(i ? ", " : " ", fixed(chosen[i], 2));
    experiment::prepare_output_file(a.out);
    experiment::write_file(
        a.out, experiment::tuned_scenario(sc, a.scenario, overrides, w_max, a.out, comment));
    const experiment::Scenario check = experiment::load_scenario(a.out);  // it must load as written
    std::cout << "wrote " << a.out << " (" << check.name << ", law sosm, W_max for "
              << check.model->nv() << " joints)\n";
  }
  return 0;
}

}  // namespace

Command add_tune_command(CLI::App& app) {
  auto a = std::make_shared<TuneArgs>();
  CLI::App* cmd = app.add_subcommand(
      "tune", "Choose the SOSM's W_max for a scenario's robot, uncertainty, reference and delay");
  cmd->add_option("scenario", a->scenario, "scenario YAML (any law; controller.w_max optional)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "write the scenario with the tuned gains to this file");
  cmd->add_option("--set", a->set, "override a key, e.g. --set network.t_max_ms=12 (repeatable)");
  cmd->add_option("--samples", a->options.samples, "true robots drawn from the uncertainty box")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", a->options.seed, "seed of the draws")->capture_default_str();
  cmd->add_option("--margin", a->options.margin, "W_max over the sufficient bound (>= 1)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 100.0));
  cmd->add_option("--model-error-pct", a->model_error_pct,
                  "tune for the model with every parameter off by up to this much, not for the "
                  "scenario's plant profile (an identified model's error)")
      ->check(CLI::Range(0.0, 99.0));
  cmd->add_option("--step-ms", a->step_ms, "grid along the reference [ms]")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 100.0));
  return [a] { return run(*a); };
}

}  // namespace splitloop::app
