// `splitloop keygen`, `splitloop mc`, `splitloop rc`: the real-time system.

#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "process.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/experiment/deploy.hpp"
#include "splitloop/experiment/outputs.hpp"
#include "splitloop/experiment/realtime_results.hpp"
#include "splitloop/net/auth.hpp"

namespace splitloop::app {
namespace {

int run_keygen(const std::string& path) {
  net::write_key_file(path);
  std::cout << "wrote a new 32-byte key to " << path
            << " (mode 0600); give the same file to the RC "
            << "and to the MC entry of that robot\n";
  return 0;
}

int run_mc(const std::string& config, bool strict) {
  experiment::McDeployment d = experiment::load_mc_config(config);
  if (strict) d.runtime.rt.strict = true;
  if (!d.authenticated) warn_unauthenticated("MC");
  node::McRuntime mc(d.runtime);
  on_stop_signal([&mc] { mc.stop(); });
  if (!d.address_file.empty()) {
    std::ofstream(d.address_file + ".tmp") << mc.local().text() << "\n";
    std::rename((d.address_file + ".tmp").c_str(), d.address_file.c_str());
  }
  std::cout << "MC listening on " << mc.local().text() << " for " << d.runtime.robots.size()
            << " robot(s)" << std::endl;
  const node::McRunResult r = mc.run();
  for (const auto& w : r.rt.warnings) std::cerr << "warning: " << w << "\n";
  experiment::make_dirs(d.out);
  experiment::write_file(d.out + "/mc.json", experiment::mc_summary(r).dump(2) + "\n");
  for (const auto& robot : r.robots)
    if (!robot.law.t_sample.empty())
      experiment::write_law_csv(
          d.out + (r.robots.size() == 1 ? "" : "/robot_" + std::to_string(robot.robot_id)) +
              "/law.csv",
          robot.law);
  std::cout << experiment::mc_text(r) << "wrote " << d.out << "/mc.json\n";
  return 0;
}

int run_rc(const std::string& config, bool strict) {
  experiment::RcDeployment d = experiment::load_rc_config(config);
  if (strict) d.runtime.rt.strict = true;
  if (!d.authenticated) warn_unauthenticated("RC");
  node::RcRuntime rc(std::move(d.runtime));
  on_stop_signal([&rc] { rc.stop(); });
  const node::RcRunResult r = rc.run();
  for (const auto& w : r.rt.warnings) std::cerr << "warning: " << w << "\n";
  experiment::make_dirs(d.out);
  nlohmann::json fleet = nlohmann::json::array();
  bool finite = true;
  for (std::size_t i = 0; i < r.robots.size(); ++i) {
    experiment::Metrics m;
    const nlohmann::json j = experiment::rc_summary(d.scenarios[i], r.robots[i], r, m);
    finite = finite && m.finite;
    const std::string dir =
        r.robots.size() == 1 ? d.out : d.out + "/robot_" + std::to_string(r.robots[i].robot_id);
    experiment::make_dirs(dir);
    experiment::write_file(dir + "/summary.json", j.dump(2) + "\n");
    if (i == 0 && !r.robots[i].run.log.t.empty())
      experiment::write_csv(dir + "/log.csv", r.robots[i].run.log);
    if (r.robots.size() <= 4) std::cout << experiment::rc_text(d.scenarios[i], r.robots[i], m);
    fleet.push_back({{"robot_id", r.robots[i].robot_id},
                     {"rms_deg", j["metrics"]["rms_deg"]},
                     {"round_trip", j["round_trip"]},
                     {"failure", r.robots[i].failure}});
  }
  if (r.robots.size() > 1) experiment::write_file(d.out + "/fleet.json", fleet.dump(2) + "\n");
  std::cout << "RC loop: " << r.cycles.cycles << " cycles, wake-up latency [us] p50 "
            << r.cycles.wakeup.percentile(0.5) / 1000 << " p99 "
            << r.cycles.wakeup.percentile(0.99) / 1000 << " max " << r.cycles.wakeup.max() / 1000
            << ", compute p99 " << r.cycles.compute.percentile(0.99) / 1000 << " us, overruns "
            << r.cycles.overruns << "\nwrote " << d.out << "/summary.json\n";
  return r.ok && finite ? 0 : 1;
}

}  // namespace

Command add_keygen_command(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd =
      app.add_subcommand("keygen", "Create a pre-shared key file for one robot (mode 0600)");
  cmd->add_option("file", *path, "the key file to create (never overwritten)")->required();
  return [path] { return run_keygen(*path); };
}

Command add_mc_command(CLI::App& app) {
  auto config = std::make_shared<std::string>();
  auto strict = std::make_shared<bool>(false);
  CLI::App* cmd =
      app.add_subcommand("mc", "Run the Main Controller: serve robots over UDP until stopped");
  cmd->add_option("--config", *config, "MC configuration (YAML; see docs/realtime.md)")->required();
  cmd->add_flag("--strict", *strict,
                "fail if SCHED_FIFO, locked memory or CPU pinning cannot be had");
  return [config, strict] { return run_mc(*config, *strict); };
}

Command add_rc_command(CLI::App& app) {
  auto config = std::make_shared<std::string>();
  auto strict = std::make_shared<bool>(false);
  CLI::App* cmd =
      app.add_subcommand("rc", "Run a Remote Controller: drive a robot with the MC's help");
  cmd->add_option("--config", *config, "RC configuration (YAML; see docs/realtime.md)")->required();
  cmd->add_flag("--strict", *strict,
                "fail if SCHED_FIFO, locked memory or CPU pinning cannot be had");
  return [config, strict] { return run_rc(*config, *strict); };
}

}  // namespace splitloop::app
