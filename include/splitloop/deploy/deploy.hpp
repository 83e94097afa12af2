#pragma once
// The configuration files of `splitloop mc` and `splitloop rc`
// (docs/realtime.md shows both): which robots, which scenario each runs
// (model, controller, reference, placement, network impairment), addresses,
// keys, real-time settings. Parsed strictly like scenarios.

#include <string>
#include <vector>

#include "splitloop/runtime/mc_runtime.hpp"
#include "splitloop/runtime/rc_runtime.hpp"
#include "splitloop/scenario/scenario.hpp"

namespace splitloop::deploy {

struct RcDeployment {
  runtime::RcRuntimeConfig runtime;
  std::vector<scenario::Scenario> scenarios;  // one per robot
  std::string out;                            // output folder
  bool authenticated = true;
};

struct McDeployment {
  runtime::McRuntimeConfig runtime;
  std::string out;
  std::string address_file;  // written with the bound address once listening ("" = none)
  bool authenticated = true;
  int shards = 1;                     // loops (and cores) sharing the port: runtime::McServer
  std::vector<std::string> warnings;  // its scenarios' (scenario::Scenario::warnings)
};

/// The contents of an MC configuration file, for writing one: to_yaml()
/// writes exactly the keys load_mc_config reads (docs/realtime.md).
struct McFile {
  std::string bind = "127.0.0.1:47000";
  std::string address_file;  // written with the bound address once listening ("" = none)
  std::string out = "results/mc";
  double duration_s = 0;  // 0: until SIGINT / SIGTERM
  double session_timeout_s = 5;
  int shards = 1;
  bool busy_poll = false;
  rt::RtSettings realtime;
  std::string mirror;  // "" = none
  /// The command port for goals at run time (docs/motion.md): its address
  /// and the commander key file ("": none). Central robots take goals here.
  std::string command_listen, command_key;
  struct Robot {
    std::uint32_t id = 1;
    int count = 1;
    std::string key;  // a key file, or "none"
    std::string scenario;
    std::vector<scenario::Override> scenario_set;
    bool log = false;
  };
  std::vector<Robot> robots;
};

/// The contents of an RC configuration file, for writing one.
struct RcFile {
  std::string scenario;
  std::vector<scenario::Override> scenario_set;
  std::uint32_t robot_id = 1;
  int robots = 1;
  std::string mc = "127.0.0.1:47000";
  std::string standby;  // a second MC serving the same robots ("": none)
  double handover_after_ms = 20;
  std::string bind = "127.0.0.1:0";
  std::string key;  // a key file, or "none"
  std::string out = "results/rc";
  rt::RtSettings realtime;
  double handshake_timeout_s = 5;
  bool log = true;
  std::string mirror;
  /// The command port (split robots take goals here); "": none.
  std::string command_listen, command_key;
};

std::string to_yaml(const McFile& file);
std::string to_yaml(const RcFile& file);

/// Reads an RC configuration file (and the scenario, model and key it names).
RcDeployment load_rc_config(const std::string& path);
/// The same from YAML text; `path` names it and is where relative paths start.
/// `names` false: addresses must be numeric (no name server is asked; the
/// fuzzers, which must never wait on a network).
RcDeployment rc_config_from_text(const std::string& yaml, const std::string& path,
                                 bool names = true);

/// Reads an MC configuration file (and every scenario, model and key it names).
McDeployment load_mc_config(const std::string& path);
McDeployment mc_config_from_text(const std::string& yaml, const std::string& path,
                                 bool names = true);

}  // namespace splitloop::deploy
