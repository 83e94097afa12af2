// `splitloop init ROBOT.urdf --out CELL.yaml`: a first scenario for any arm,
// commented key by key, that runs as written (experiment/init.hpp).

#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/experiment/init.hpp"
#include "splitloop/experiment/outputs.hpp"
#include "splitloop/experiment/paths.hpp"
#include "warnings.hpp"

namespace splitloop::app {
namespace {

struct InitArgs {
  std::string urdf, out;
  bool force = false;
  experiment::InitOptions options;
};

int run(const InitArgs& a) {
  if (std::filesystem::exists(a.out) && !a.force)
    throw Error(cat("init: '", a.out, "' exists: give another --out, or --force to replace it"));
  experiment::prepare_output_file(a.out);
  const experiment::InitResult r = experiment::init_scenario(a.urdf, a.out, a.options);
  report_warnings(r.warnings);
  experiment::write_file(a.out, r.yaml);
  std::cout << "wrote " << a.out << ": a sinusoid inside every joint's limits, the true arm "
            << (a.options.plant_urdf.empty() ? cat("the model off by up to ", r.model_error_pct, " %")
                                             : a.options.plant_urdf)
            << ", split placement, W_max from tune for the model off by up to "
            << r.model_error_pct << " %";
  if (r.model_error_pct < a.options.model_error_pct)
    std::cout << " (not " << a.options.model_error_pct
              << " %: the arm's coupling through B^-1 cannot take it)";
  std::cout << ":";
  for (double w : r.w_max) std::cout << " " << w;
  std::cout << "\nnext: splitloop run " << a.out << "; splitloop excite " << a.urdf
            << " --out ident --base " << a.out << " (docs/identification.md)\n";
  return 0;
}

}  // namespace

Command add_init_command(CLI::App& app) {
  auto a = std::make_shared<InitArgs>();
  CLI::App* cmd =
      app.add_subcommand("init", "Write a first scenario for an arm, commented, that runs as written");
  cmd->add_option("robot", a->urdf, "the arm's URDF (the controller's model)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "the scenario to write (e.g. my_cell.yaml)")->required();
  cmd->add_option("--plant", a->options.plant_urdf,
                  "the true arm's URDF for the simulation (default: the model, off by the error box)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--model-error-pct", a->options.model_error_pct,
                  "how far the true arm's parameters are from the model's (the box W_max is tuned for)")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 99.0));
  cmd->add_option("--duration-s", a->options.duration_s, "the run's length")
      ->capture_default_str()
      ->check(CLI::Range(3.0, 3600.0));
  cmd->add_option("--samples", a->options.tune_samples, "true robots tune draws from the box")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_flag("--force", a->force, "replace --out if it exists");
  return [a] { return run(*a); };
}

}  // namespace splitloop::app
