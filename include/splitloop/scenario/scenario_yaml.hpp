#pragma once
// Scenarios from YAML trees, for the experiment module's own use (sweeps
// edit the tree before parsing it); the public API takes files and text.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

#include "splitloop/scenario/scenario.hpp"
#include "splitloop/scenario/yaml_reader.hpp"

namespace splitloop::scenario {

/// A scenario from an already loaded YAML tree (`file` names it in messages
/// and is the folder relative paths are taken from); `flags`: the keys a
/// --set gave, which messages name by their flag.
Scenario parse_scenario(const YAML::Node& root, const std::string& file,
                        std::shared_ptr<const FlagOrigins> flags);
/// The same after setting `overrides` in the tree (which it changes).
Scenario parse_scenario(YAML::Node root, const std::string& file,
                        const std::vector<Override>& overrides);

/// Sets each override in the tree (a path key given relative is made
/// absolute from the current folder: the shell's, where it was typed) and
/// returns where each came from, for messages.
std::shared_ptr<const FlagOrigins> apply_overrides(YAML::Node& root,
                                                   const std::vector<Override>& overrides);
/// Every key of a scenario that holds a path (robot.urdf, plant.urdf, ...).
const std::vector<std::string>& scenario_path_keys();
/// Rewrites each of them, read as relative to the folder `from`, so that it
/// names the same file from the folder `to` (where the tree will be written).
void rebase_scenario_paths(YAML::Node& root, const std::filesystem::path& from,
                           const std::filesystem::path& to);

}  // namespace splitloop::scenario
