#pragma once
// The configuration files of `splitloop mc` and `splitloop rc`
// (docs/realtime.md shows both): which robots, which scenario each runs
// (model, controller, reference, placement, network impairment), addresses,
// keys, real-time settings. Parsed strictly like scenarios.

#include <string>
#include <vector>

#include "splitloop/experiment/scenario.hpp"
#include "splitloop/node/mc_runtime.hpp"
#include "splitloop/node/rc_runtime.hpp"

namespace splitloop::experiment {

struct RcDeployment {
  node::RcRuntimeConfig runtime;
  std::vector<Scenario> scenarios;  // one per robot
  std::string out;                  // output folder
  bool authenticated = true;
};

struct McDeployment {
  node::McRuntimeConfig runtime;
  std::string out;
  std::string address_file;  // written with the bound address once listening ("" = none)
  bool authenticated = true;
};

/// Reads an RC configuration file (and the scenario, model and key it names).
RcDeployment load_rc_config(const std::string& path);
/// The same from YAML text; `path` names it and is where relative paths start.
RcDeployment rc_config_from_text(const std::string& yaml, const std::string& path);

/// Reads an MC configuration file (and every scenario, model and key it names).
McDeployment load_mc_config(const std::string& path);
McDeployment mc_config_from_text(const std::string& yaml, const std::string& path);

}  // namespace splitloop::experiment
