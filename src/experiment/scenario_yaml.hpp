#pragma once
// Scenarios from YAML trees, for the experiment module's own use (sweeps
// edit the tree before parsing it); the public API takes files and text.

#include <yaml-cpp/yaml.h>

#include <string>

#include "splitloop/experiment/scenario.hpp"

namespace splitloop::experiment {

/// A scenario from an already loaded YAML tree (`file` names it in messages
/// and is the folder relative paths are taken from).
Scenario parse_scenario(const YAML::Node& root, const std::string& file);

}  // namespace splitloop::experiment
