// splitloop: networked robot control with a split sliding-mode controller.
// One program, one subcommand per job; `splitloop --help` lists them. This
// file is the command line (with CLI11; the studies' flags in
// cli_studies.cpp); the work is in the cmd_*.cpp files (commands.hpp).

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>

#include "cli_commands.hpp"
#include "commands.hpp"
#include "splitloop/core/error.hpp"
#include "warnings.hpp"

namespace splitloop::app {
namespace {

Command add_excite_command(CLI::App& app) {
  auto a = std::make_shared<ExciteArgs>();
  CLI::App* cmd = app.add_subcommand(
      "excite", "Design an excitation trajectory for identification and the scenario that runs it");
  cmd->add_option("robot", a->urdf, "the robot's URDF (the prior model)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "folder for excitation.yaml")->required();
  cmd->add_option("--duration-s", a->duration_s,
                  "length of the run (whole periods of about "
                  "--period-s)")
      ->capture_default_str();
  cmd->add_option("--period-s", a->options.period_s, "period of the fundamental")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--harmonics", a->options.harmonics, "harmonics per joint")
      ->capture_default_str()
      ->check(CLI::Range(2, 20));
  cmd->add_option("--seed", a->options.seed, "seed of the search")->capture_default_str();
  cmd->add_option("--evaluations", a->options.evaluations, "candidates the search evaluates")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--position-margin", a->options.position_margin,
                  "fraction of each joint's range kept clear at both ends")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.49));
  cmd->add_option("--velocity-fraction", a->options.velocity_fraction,
                  "fraction of the URDF velocity limits")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 1.0));
  cmd->add_option("--max-acceleration", a->options.acceleration_limit,
                  "acceleration bound per joint [rad/s^2]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--torque-fraction", a->options.torque_fraction,
                  "fraction of the URDF effort limits the prior model's torque may use")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 1.0));
  cmd->add_option("--base", a->base,
                  "a scenario whose plant, sensors, timing and safety the excitation run keeps")
      ->check(CLI::ExistingFile);
  return [a] { return run_excite(*a); };
}

Command add_identify_command(CLI::App& app) {
  auto a = std::make_shared<IdentifyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "identify",
      "Identify a robot's dynamic parameters from a logged run and write them into its URDF");
  cmd->add_option("log", a->log, "the run's log (CSV: t, q_i or qm_i, u_i or tau_i)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--robot", a->robot, "the prior model (the CAD URDF)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "the identified URDF to write")->required();
  cmd->add_option("--validate", a->validate, "a second, different run to validate on")
      ->check(CLI::ExistingFile);
  cmd->add_option("--positions", a->columns.positions,
                  "position columns: qm (sensor), q (true) or auto")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "qm", "q"}));
  cmd->add_option("--torque", a->columns.torque, "torque columns: u (commanded) or tau (applied)")
      ->capture_default_str()
      ->check(CLI::IsMember({"u", "tau"}));
  cmd->add_option("--cutoff-hz", a->options.cutoff_hz, "low-pass of positions and torques")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--reversal-window-s", a->options.reversal_window_s,
                  "samples this close to a velocity reversal are left out (default 3 / cutoff: the "
                  "filtered Coulomb step has settled to 1e-4)");
  cmd->add_option("--truth", a->truth,
                  "for a simulated run: its scenario, whose true plant's base parameters are "
                  "printed beside the estimates")
      ->check(CLI::ExistingFile);
  cmd->add_option("--residuals", a->residuals,
                  "write the samples used and the identified model's prediction (CSV) here");
  cmd->add_option("--min-speed-fraction", a->options.min_speed_fraction,
                  "samples slower than this fraction of the joint's peak speed are left out")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.9));
  cmd->add_flag("--offset", a->options.offset, "identify a constant torque offset per joint");
  cmd->add_option("--json", a->json, "also write the results as JSON here");
  return [a] { return run_identify(*a); };
}

Command add_init_command(CLI::App& app) {
  auto a = std::make_shared<InitArgs>();
  CLI::App* cmd = app.add_subcommand(
      "init", "Write a first scenario for an arm, commented, that runs as written");
  cmd->add_option("robot", a->urdf, "the arm's URDF (the controller's model)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "the scenario to write (e.g. my_cell.yaml)")->required();
  cmd->add_option(
         "--plant", a->options.plant_urdf,
         "the true arm's URDF for the simulation (default: the model, off by the error box)")
      ->check(CLI::ExistingFile);
  cmd->add_option(
         "--model-error-pct", a->options.model_error_pct,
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
  return [a] { return run_init(*a); };
}

Command add_loopback_command(CLI::App& app) {
  auto a = std::make_shared<LoopbackArgs>();
  CLI::App* cmd = app.add_subcommand(
      "loopback", "Run a scenario in real time: MC and RC as separate processes on 127.0.0.1");
  cmd->add_option("scenario", a->scenario, "scenario YAML (placement central or split)")
      ->required();
  cmd->add_option("--out", a->out, "output folder (default results/loopback/<name>)");
  cmd->add_option("--set", a->set, "override a scenario key (repeatable)");
  cmd->add_option("--priority", a->priority,
                  "SCHED_FIFO priority of both loops (0: normal scheduler)")
      ->check(CLI::Range(0, 99));
  cmd->add_flag("--strict", a->strict, "fail if the real-time settings cannot be applied");
  cmd->add_flag("--no-key", a->no_key, "run without authentication (lab only: warned loudly)");
  cmd->add_option("--command-port", a->command_port,
                  "take goals at run time on this address (host:port) at the node that "
                  "generates the reference (split: the RC, central: the MC): splitloop move, "
                  "splitloop stream, docs/motion.md");
  cmd->add_option("--command-key", a->command_key,
                  "the commander key for --command-port (default: a fresh one, "
                  "OUT/commander.key)")
      ->check(CLI::ExistingFile);
  return [a] { return run_loopback(*a); };
}

Command add_model_command(CLI::App& app) {
  auto args = std::make_shared<ModelArgs>();
  CLI::App* cmd =
      app.add_subcommand("model", "Print a robot model (URDF) and B, g, n, tau at a joint state");
  cmd->add_option("file", args->file, "URDF file of a serial arm")->required();
  // one value per joint, as "--q 0.3 -0.7 1.1" or "--q 0.3,-0.7,1.1"
  cmd->add_option("--q", args->q,
                  "joint positions, one per joint [rad or m], or with units: 30deg -80mm "
                  "(default 0)")
      ->expected(1, kMaxJoints)
      ->delimiter(',');
  cmd->add_option("--v", args->v, "joint velocities [rad/s or m/s] (default 0)")
      ->expected(1, kMaxJoints)
      ->delimiter(',');
  cmd->add_option("--a", args->a, "joint accelerations [rad/s^2 or m/s^2] (default 0)")
      ->expected(1, kMaxJoints)
      ->delimiter(',');
  cmd->add_flag("--deg", args->degrees,
                "bare numbers of --q/--v/--a in degrees (a prismatic joint's then needs its "
                "unit: -80mm); the output in deg and mm");
  cmd->add_flag("--json", args->json, "print JSON instead of text");
  return [args] { return run_model(*args); };
}

Command add_plan_command(CLI::App& app) {
  auto a = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plan",
      "Plan the time-optimal jerk-limited motion from a state to a target (docs/motion.md)");
  // one value per joint, as "--from-q 0 0.5 1" or "--from-q 0,0.5,1"
  const auto list = [&](const char* flag, std::vector<double>& v, const char* what) {
    cmd->add_option(flag, v, what)->expected(1, kMaxJoints)->delimiter(',');
  };
  list("--from-q", a->from_q, "start positions, one per joint [rad or m]");
  list("--from-v", a->from_v, "start velocities (default 0)");
  list("--from-a", a->from_a, "start accelerations (default 0)");
  list("--to-q", a->to_q, "target positions");
  list("--to-v", a->to_v, "target velocities (default 0; the target acceleration is 0)");
  list("--vmax", a->vmax, "velocity limits, one per joint or one for all");
  list("--amax", a->amax, "acceleration limits, one per joint or one for all");
  list("--jmax", a->jmax, "jerk limits, one per joint or one for all");
  cmd->add_option("--cases", a->cases,
                  "a CSV of cases, one per row (columns q0_i v0_i a0_i q1_i v1_i vmax_i amax_i "
                  "jmax_i, any order)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out,
                  "one case: the profile CSV (default plan.csv; the PNG beside it); --cases: the "
                  "results CSV (duration_s, status, compute_us; default DIR/results.csv with "
                  "--profiles DIR)");
  cmd->add_option("--profiles", a->profiles, "with --cases: write DIR/case_K.csv for row K");
  cmd->add_option("--dt", a->dt, "sample time of the profiles [s]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--no-plot", a->no_plot, "one case: no PNG");
  return [a] { return run_plan(*a); };
}

Command add_move_command(CLI::App& app) {
  auto a = std::make_shared<MoveArgs>();
  CLI::App* cmd = app.add_subcommand(
      "move", "Send a goal to a running robot and wait until it is there (docs/motion.md)");
  cmd->add_option("--at", a->at,
                  "the command port of the node that generates the robot's reference "
                  "(split: its RC's, central: its MC's `command.listen`)")
      ->required();
  cmd->add_option("--key", a->key, "the commander key file (the node's `command.key`)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--robot", a->robot, "the robot id")
      ->capture_default_str()
      ->check(CLI::Range(1u, 4000000000u));
  cmd->add_option("--to", a->to,
                  "the goal, one position per joint [rad or m], or with units: 30deg -80mm")
      ->expected(1, kMaxJoints)
      ->delimiter(',');
  cmd->add_flag("--deg", a->degrees,
                "bare numbers of --to in degrees (a prismatic joint's then needs its unit: "
                "-80mm); progress in deg and mm");
  cmd->add_option("--urdf", a->urdf,
                  "the robot's URDF (optional): the goal checked against its limits before it is "
                  "sent, and every refusal naming the joint, its value and its limits")
      ->check(CLI::ExistingFile);
  cmd->add_option("--duration", a->duration,
                  "take at least this long [s] (default: as fast as the limits allow)")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_flag("--stop", a->stop, "bring the arm to rest now, as fast as its limits allow");
  cmd->add_option("--tolerance", a->tolerance,
                  "done when every joint is within this of the goal [rad or m] (default: 0.01 "
                  "rad, 1 mm)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--timeout", a->timeout, "give up after this long [s]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--no-wait", a->no_wait, "return once the goal is accepted");
  return [a] { return run_move(*a); };
}

Command add_stream_command(CLI::App& app) {
  auto a = std::make_shared<StreamArgs>();
  CLI::App* cmd = app.add_subcommand(
      "stream",
      "Stream setpoints (a sinusoid about the reference) to a running robot (docs/motion.md)");
  cmd->add_option("--at", a->at,
                  "the command port of the node that generates the robot's reference")
      ->required();
  cmd->add_option("--key", a->key, "the commander key file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--robot", a->robot, "the robot id")
      ->capture_default_str()
      ->check(CLI::Range(1u, 4000000000u));
  cmd->add_option("--sin", a->amplitude, "the amplitude on every joint [rad or m]")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--hz", a->frequency, "its frequency [Hz]")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--seconds", a->seconds, "how long to stream [s]")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 86400.0));
  cmd->add_option("--rate", a->rate, "setpoints per second")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 10000.0));
  cmd->add_option("--jitter-ms", a->jitter_ms, "delay each setpoint by up to this (injected) [ms]")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10000.0));
  cmd->add_option("--loss", a->loss, "drop this share of setpoints (injected)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--seed", a->seed, "the impairment's random seed")->capture_default_str();
  return [a] { return run_stream(*a); };
}

Command add_keygen_command(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd =
      app.add_subcommand("keygen", "Create a pre-shared key file for one robot (mode 0600)");
  cmd->add_option("file", *path, "the key file to create (never overwritten)")->required();
  return [path] { return run_keygen(*path); };
}

void add_realtime_flags(CLI::App* cmd, RealtimeFlags& f) {
  cmd->add_option("--config", f.config, "configuration (YAML; see docs/realtime.md)")->required();
  cmd->add_flag("--strict", f.strict,
                "every warning an error: fail if SCHED_FIFO, locked memory or CPU pinning cannot "
                "be had, or a URDF value looks like another unit");
  cmd->add_option("--metrics", f.metrics,
                  "serve Prometheus metrics on HOST:PORT at /metrics (docs/monitoring.md)");
  cmd->add_option("--dds", f.dds_domain,
                  "publish joint states and health on ROS 2 topics in this DDS domain "
                  "(ROS_DOMAIN_ID; docs/monitoring.md)")
      ->check(CLI::Range(0, 232));
  cmd->add_option("--dds-namespace", f.dds_namespace,
                  "the ROS namespace of the DDS topics (default splitloop)");
  cmd->add_option("--dds-hz", f.dds_hz, "joint states per robot per second (default 50)")
      ->check(CLI::Range(1.0, 1000.0));
}

Command add_mc_command(CLI::App& app) {
  auto f = std::make_shared<RealtimeFlags>();
  CLI::App* cmd =
      app.add_subcommand("mc", "Run the Main Controller: serve robots over UDP until stopped");
  add_realtime_flags(cmd, *f);
  return [f] { return run_mc(*f); };
}

Command add_rc_command(CLI::App& app) {
  auto f = std::make_shared<RealtimeFlags>();
  CLI::App* cmd =
      app.add_subcommand("rc", "Run a Remote Controller: drive a robot with the MC's help");
  add_realtime_flags(cmd, *f);
  cmd->add_option("--plotjuggler", f->plotjuggler,
                  "stream each robot's state to HOST:PORT (PlotJuggler's UDP server, JSON)");
  cmd->add_option("--plotjuggler-hz", f->plotjuggler_hz, "the stream's rate (default 100 Hz)")
      ->check(CLI::Range(1.0, 1000.0));
  return [f] { return run_rc(*f); };
}

}  // namespace
}  // namespace splitloop::app

int main(int argc, char** argv) {
  CLI::App app{
      "splitloop: inverse dynamics + second-order sliding-mode control of robot arms, split "
      "between a Main Controller and a Remote Controller over a delaying, lossy network."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "splitloop " SPLITLOOP_VERSION);
  app.add_flag("--strict", splitloop::app::strict_mode(),
               "treat warnings (a URDF value most likely in another unit) as errors")
      ->configurable(false);
  app.fallthrough();  // --strict after the command too

  std::map<CLI::App*, splitloop::app::Command> commands;
  const auto add = [&](splitloop::app::Command (*make)(CLI::App&)) {
    const std::size_t before = app.get_subcommands({}).size();
    splitloop::app::Command run = make(app);
    commands[app.get_subcommands({})[before]] = std::move(run);
  };
  add(&splitloop::app::add_init_command);
  add(&splitloop::app::add_model_command);
  add(&splitloop::app::add_plan_command);
  add(&splitloop::app::add_run_command);
  add(&splitloop::app::add_table2_command);
  add(&splitloop::app::add_sweep_command);
  add(&splitloop::app::add_networks_command);
  add(&splitloop::app::add_excite_command);
  add(&splitloop::app::add_identify_command);
  add(&splitloop::app::add_tune_command);
  add(&splitloop::app::add_loopback_command);
  add(&splitloop::app::add_mc_command);
  add(&splitloop::app::add_rc_command);
  add(&splitloop::app::add_move_command);
  add(&splitloop::app::add_stream_command);
  add(&splitloop::app::add_keygen_command);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // One form and one exit code (2) for every bad input, flags as much as
    // files: "splitloop <command>: error: ...".
    std::string where = "splitloop";
    for (const CLI::App* sub : app.get_subcommands([](CLI::App* a) { return a->parsed(); }))
      where += " " + sub->get_name();
    std::string what = e.what();
    if (where == "splitloop") {
      std::string names;
      for (const CLI::App* sub : app.get_subcommands({}))
        names += (names.empty() ? "" : ", ") + sub->get_name();
      what = splitloop::expected_found(
          "command", "one of " + names,
          argc > 1 ? "'" + std::string(argv[1]) + "'" : std::string("none"));
    }
    std::cerr << where << ": error: " << what << "\nRun '" << where
              << " --help' for more information.\n";
    return 2;
  }
  try {
    for (auto& [sub, run] : commands)
      if (sub->parsed()) return run();
  } catch (const splitloop::Error& e) {
    std::cerr << "splitloop: error: " << e.what() << "\n";
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // a path the user gave that the file system refused: theirs to fix, not a bug
    std::cerr << "splitloop: error: " << e.code().message() << ": '" << e.path1().string() << "'"
              << (e.path2().empty() ? "" : " and '" + e.path2().string() + "'") << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "splitloop: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
