#pragma once
// What examples 02 and 03 share: their command line and the scenario of a
// short real run. Header-only; each example adds this folder to its includes.

#include <cstdlib>
#include <iostream>
#include <string>

#include <splitloop/scenario/scenario.hpp>

namespace rc_example {

struct Args {
  std::string mc, key, scenario;
  double seconds = 3;
};

/// --mc HOST:PORT --key FILE [--scenario FILE] [--seconds S]; false (the
/// usage printed) when --mc or --key is missing.
inline bool parse(int argc, char** argv, const char* program, const std::string& default_scenario,
                  Args& a) {
  a.scenario = default_scenario;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--mc")
      a.mc = argv[i + 1];
    else if (flag == "--key")
      a.key = argv[i + 1];
    else if (flag == "--scenario")
      a.scenario = argv[i + 1];
    else if (flag == "--seconds")
      a.seconds = std::atof(argv[i + 1]);
  }
  if (a.mc.empty() || a.key.empty()) {
    std::cerr << "usage: " << program
              << " --mc HOST:PORT --key FILE [--scenario FILE] [--seconds S]\n";
    return false;
  }
  return true;
}

/// The scenario, `seconds` long, settled after 0.5 s, without an injected
/// delay: the real network's delays are enough here.
inline splitloop::scenario::Scenario short_run(const Args& a) {
  return splitloop::scenario::load_scenario(a.scenario, {{"duration_s", std::to_string(a.seconds)},
                                                         {"settling_s", "0.5"},
                                                         {"network.t_max_ms", "0"}});
}

}  // namespace rc_example
