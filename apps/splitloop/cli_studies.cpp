// The command line of the simulated runs and the studies (cli.cpp: the
// program and the other commands).

#include "cli_commands.hpp"
#include "commands.hpp"

namespace splitloop::app {

Command add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "Run one scenario in virtual time (deterministic)");
  cmd->add_option("scenario", args->scenario, "scenario YAML (see config/experiments/)")
      ->required();
  cmd->add_option("--out", args->out, "output folder (default results/<name>)");
  cmd->add_option("--set", args->set,
                  "override a key, e.g. --set network.t_max_ms=12 (repeatable)");
  cmd->add_flag("--no-csv", args->no_csv, "write summary.json only");
  return [args] { return run_run(*args); };
}

Command add_sweep_command(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  CLI::App* cmd =
      app.add_subcommand("sweep", "Sweep scenario keys over values and seeds, on all cores");
  cmd->add_option("scenario", a->scenario, "base scenario YAML")->required();
  cmd->add_option(
      "--set", a->set,
      "key=from:step:to, key=a,b,c or key=value (repeatable; the first is the plot's x)");
  cmd->add_option("--seeds", a->seeds, "seeds per point")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--seed", a->seed, "first seed")->capture_default_str();
  cmd->add_option("--threads", a->threads, "worker threads (0: one per core)")
      ->check(CLI::Range(0, 256));
  cmd->add_option("--out", a->out, "output folder (default results/sweep)");
  cmd->add_flag("--no-plot", a->no_plot, "skip the plot");
  return [a] { return run_sweep(*a); };
}

Command add_networks_command(CLI::App& app) {
  auto a = std::make_shared<NetworksArgs>();
  CLI::App* cmd = app.add_subcommand(
      "networks",
      "The split and central placements on the shipped network profiles, with bursts of loss, "
      "under both watchdogs and with replicated MCs: results.json, report.md, figures");
  cmd->add_option("--scenario", a->options.scenario, "base scenario")->capture_default_str();
  cmd->add_option("--out", a->out, "output folder")->capture_default_str();
  cmd->add_option("--seeds", a->options.seeds, "seeds per case")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--seed", a->options.first_seed, "first seed")->capture_default_str();
  cmd->add_option("--profiles", a->options.profiles,
                  "profiles from config/networks/ (default: all)")
      ->delimiter(',');
  cmd->add_option("--bursts", a->options.bursts_ms,
                  "mean burst lengths [ms] laid over each profile, 0: none")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--burst-share", a->options.burst_share,
                  "share of the time each path spends in a burst")
      ->capture_default_str();
  cmd->add_option("--threads", a->threads, "worker threads (0: one per core)")
      ->check(CLI::Range(0, 256));
  cmd->add_option("--set", a->set, "override a scenario key on every run (repeatable)");
  cmd->add_flag("--no-plots", a->no_plots, "skip the figures");
  return [a] { return run_networks(*a); };
}

Command add_table2_command(CLI::App& app) {
  auto a = std::make_shared<Table2Args>();
  CLI::App* cmd = app.add_subcommand(
      "table2", "Reproduce the paper's Table 2 in simulation, with the report and its figures");
  cmd->add_option("--scenario", a->scenario, "base scenario")->capture_default_str();
  cmd->add_option("--out", a->out, "output folder")->capture_default_str();
  cmd->add_option("--seed", a->seed, "first seed (seeds change delays and sensor offsets)")
      ->capture_default_str();
  cmd->add_option("--seeds", a->seeds, "seeds per case")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--threads", a->threads, "worker threads (0: one per core)")
      ->check(CLI::Range(0, 256));
  cmd->add_option("--set", a->set,
                  "override a scenario key on every run, e.g. --set plant.engine=mujoco "
                  "(repeatable)");
  cmd->add_flag("--no-studies", a->no_studies, "skip the sweeps beyond the paper");
  cmd->add_flag("--no-plots", a->no_plots, "skip the figures");
  return [a] { return run_table2(*a); };
}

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
  cmd->add_option("--model-error-from", a->errors_from,
                  "tune for the model off per joint by what identify found: --sigmas times each "
                  "joint's relative standard deviation in identify --json's file")
      ->check(CLI::ExistingFile);
  cmd->add_option("--sigmas", a->sigmas, "with --model-error-from: the box in standard deviations")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 100.0));
  cmd->add_option("--step-ms", a->step_ms, "grid along the reference [ms]")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 100.0));
  return [a] { return run_tune(*a); };
}

}  // namespace splitloop::app
