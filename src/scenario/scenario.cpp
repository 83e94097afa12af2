#include "splitloop/scenario/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "sections.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/scenario_yaml.hpp"
#include "splitloop/scenario/system.hpp"
#include "splitloop/scenario/tuning_problem.hpp"
#include "splitloop/scenario/yaml_reader.hpp"

namespace splitloop::scenario {

using namespace detail;

std::string tuning_key(const Scenario& sc) {
  // FNV-1a over every value of the reference (and the placement)
  std::uint64_t h = 1469598103934665603ULL;
  const auto mix = [&](const std::string& text) {
    for (const unsigned char c : text) h = (h ^ c) * 1099511628211ULL;
  };
  const control::ReferenceSpec& r = sc.reference;
  const auto values = [&](const auto& xs) {
    for (const double x : xs) mix(shortest(x) + ",");
    mix(";");
  };
  mix(control::to_string(r.type) + node::to_string(sc.placement));
  values(std::vector<double>(r.base.data(), r.base.data() + r.base.size()));
  values(std::vector<double>(r.amplitude.data(), r.amplitude.data() + r.amplitude.size()));
  values(std::vector<double>{r.frequency_hz, r.step_time_s, r.period_s, r.smooth_s,
                             static_cast<double>(r.harmonics)});
  values(r.fourier_a);
  values(r.fourier_b);
  values(r.waypoints);
  values(r.waypoint_times);
  char digest[17];
  std::snprintf(digest, sizeof digest, "%016llx", static_cast<unsigned long long>(h));
  return cat(control::to_string(r.type), " reference, ", node::to_string(sc.placement),
             " placement (digest ", digest, ")");
}

std::string to_string(Start s) { return std::string(name_of(kStartNames, s)); }

std::string to_string(Scenario::Engine e) { return std::string(name_of(kEngineNames, e)); }

bool mujoco_available() noexcept {
#ifdef SPLITLOOP_WITH_MUJOCO
  return true;
#else
  return false;
#endif
}

bool is_paper_arm(const dynamics::Model& m) noexcept {
  return m.nv() == 3 && m.name() == "smart3s2_planar";
}

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw Error(
        expected_found("--set", "key=value (e.g. network.t_max_ms=30)", cat("'", text, "'")));
  return {text.substr(0, eq), text.substr(eq + 1)};
}

Scenario parse_scenario(const YAML::Node& root, const std::string& file,
                        std::shared_ptr<const FlagOrigins> flags) {
  YamlReader top(root, file, "", flags);
  top.known({"name", "robot", "plant", "uncertainty", "reference", "controller", "estimator",
             "safety", "placement", "timing", "network", "duration_s", "settling_s", "seed",
             "log_rate_hz", "diagnose_model_term", "goals", "stream", "replicas"});
  Scenario sc;
  sc.file = file;
  const std::filesystem::path dir = folder_of(file);
  sc.name =
      top.string("name", file.empty() ? "scenario" : std::filesystem::path(file).stem().string());
  sc.placement = top.option("placement", node::Placement::kSplit, node::kPlacementNames);
  read_robot(top.child("robot"), dir, sc);
  read_plant(top.child("plant"), dir, sc);
  read_uncertainty(top.child("uncertainty"), sc);
  read_reference(top.child("reference"), dir, sc);
  read_controller(top.child("controller"), sc);
  read_estimator(top.child("estimator"), sc);
  read_safety(top.child("safety"), sc);
  read_goal_limits(top.child("goals"), sc);
  read_timing(top.child("timing"), sc);
  read_network(
      top.child("network", network_with_profile(root["network"], file.empty() ? "" : file + ": ",
                                                sc.warnings)),
      dir, sc);
  read_stream(top, sc);
  sc.duration_s = top.number("duration_s", 12.0, positive(3600));
  sc.settling_s = top.number("settling_s", 2.0, at_least(0));
  if (sc.settling_s >= sc.duration_s)
    throw Error(expected_found(top.where("settling_s"),
                               cat("less than duration_s = ", sc.duration_s), cat(sc.settling_s)));
  sc.seed = static_cast<std::uint64_t>(top.integer("seed", 1, at_least(0)));
  sc.log_rate_hz = top.number("log_rate_hz", 1000.0, positive(100000));
  sc.diagnose_model_term = top.boolean("diagnose_model_term", false);
  sc.replicas = static_cast<int>(top.integer("replicas", 1, between(1, node::kMaxReplicas)));
  if (sc.replicas > 1 && sc.placement == node::Placement::kLocal)
    throw Error(expected_found(top.where("replicas"),
                               "1 in the local placement (no MC to replicate)", cat(sc.replicas)));
  top.finish();

  // cross-checks that need several sections
  try {
    cosim::validate(cosim_config(sc));
  } catch (const Error& e) {
    throw Error(cat(file, ": ", e.what()));
  }
  check_reference_limits(sc, top);
  set_model_guard(sc);
  if (!sc.tuned_for.empty() && sc.tuned_for != tuning_key(sc))
    sc.warnings.push_back(cat(top.where("controller"), ": controller.w_max was tuned for a ",
                              sc.tuned_for, ", this run is a ", tuning_key(sc),
                              ": the gains may not dominate its uncertainty (tune again: "
                              "splitloop tune, docs/controller.md)"));
  return sc;
}

std::shared_ptr<const FlagOrigins> apply_overrides(YAML::Node& root,
                                                   const std::vector<Override>& overrides) {
  auto flags = std::make_shared<FlagOrigins>();
  const auto& paths = scenario_path_keys();
  for (const auto& [key, value] : overrides) {
    // a path typed on the command line is the shell's: relative to the folder run from
    const bool path = std::find(paths.begin(), paths.end(), key) != paths.end() && !value.empty() &&
                      !std::filesystem::path(value).is_absolute();
    set_path(root, key, path ? yaml_quoted(resolve_path(value, {})) : value);
    (*flags)[key] = cat("--set ", key, "=", value);
  }
  return flags;
}

// `root` is a handle: the overrides are set in the tree it holds
Scenario parse_scenario(YAML::Node root, const std::string& file,
                        const std::vector<Override>& overrides) {
  const auto flags = apply_overrides(root, overrides);
  return parse_scenario(root, file, flags);
}

// Every key of a scenario that holds a path: the one list the writers rebase.
const std::vector<std::string>& scenario_path_keys() {
  static const std::vector<std::string> keys = {"robot.urdf",           "plant.urdf",
                                                "reference.file",       "network.trace",
                                                "network.uplink.trace", "network.downlink.trace"};
  return keys;
}

void rebase_scenario_paths(YAML::Node& root, const std::filesystem::path& from,
                           const std::filesystem::path& to) {
  if (!root.IsMap()) return;
  for (const std::string& dotted : scenario_path_keys()) {
    // the map holding the key (network.uplink.trace: two levels down)
    const auto dot = dotted.rfind('.');
    YAML::Node section = root;  // a handle into the tree
    for (std::size_t at = 0; section && section.IsMap() && at < dot;) {
      const std::size_t next = std::min(dotted.find('.', at), dot);
      section.reset(section[dotted.substr(at, next - at)]);
      at = next + 1;
    }
    if (!section || !section.IsMap()) continue;
    const std::string key = dotted.substr(dot + 1);
    const YAML::Node value = section[key];
    if (!value || !value.IsScalar() || value.Scalar().empty()) continue;
    section[key] = relative_path(resolve_path(value.Scalar(), from), to);
  }
}

Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides) {
  return parse_scenario(load_yaml(path), path, overrides);
}

Scenario scenario_from_text(const std::string& yaml, const std::string& file,
                            const std::vector<Override>& overrides) {
  return parse_scenario(parse_yaml(yaml, file), file, overrides);
}

}  // namespace splitloop::scenario
