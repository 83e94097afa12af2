#pragma once
// The readers of a scenario's sections, one per section of the file
// (docs/scenarios.md lists every key), each in the read_<part>.cpp that
// names it; scenario.cpp calls them in order. Each declares its keys first,
// so that a misspelt key is refused before a default it failed to replace
// is; defaults that depend on other values are computed by the parts that
// own them. Private to src/scenario.

#include <filesystem>

#include "splitloop/core/time.hpp"
#include "splitloop/core/types.hpp"
#include "splitloop/dynamics/model.hpp"
#include "splitloop/dynamics/units.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/scenario/yaml_reader.hpp"

namespace splitloop::scenario::detail {

using dynamics::Dim;
using dynamics::Plain;

inline TimeNs ms(double x) { return from_ms(x); }

inline Vec constant(int n, double x) { return Vec::Constant(n, x); }

/// A default per joint by its kind: `revolute` [rad, rad/s, ...] or `prismatic` [m, m/s, ...].
inline Vec by_kind(const dynamics::Model& m, double revolute, double prismatic) {
  Vec v(m.nv());
  for (int i = 0; i < m.nv(); ++i)
    v[i] = m.joint(i).type == dynamics::JointType::kPrismatic ? prismatic : revolute;
  return v;
}

// read_arm.cpp
void read_robot(YamlReader r, const std::filesystem::path& dir, Scenario& sc);
void read_plant(YamlReader r, const std::filesystem::path& dir, Scenario& sc);
void read_uncertainty(YamlReader r, Scenario& sc);
// read_reference.cpp
void read_reference(YamlReader r, const std::filesystem::path& dir, Scenario& sc);
void read_goal_limits(YamlReader r, Scenario& sc);
void check_reference_limits(const Scenario& sc, const YamlReader& top);
// read_control.cpp
void read_controller(YamlReader r, Scenario& sc);
void read_estimator(YamlReader r, Scenario& sc);
void read_timing(YamlReader r, Scenario& sc);
// read_safety.cpp
void read_safety(YamlReader r, Scenario& sc);
// read_network.cpp
void read_network(YamlReader r, const std::filesystem::path& dir, Scenario& sc);
/// `network` with the keys of its `profile` (config/networks/NAME.yaml)
/// beneath the ones it sets itself; `network` unchanged without a profile.
YAML::Node network_with_profile(const YAML::Node& network, const std::string& where,
                                std::vector<std::string>& warnings);
void read_stream(YamlReader& top, Scenario& sc);

}  // namespace splitloop::scenario::detail
