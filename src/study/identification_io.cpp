#include "splitloop/study/identification_io.hpp"

#include <filesystem>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/scenario_yaml.hpp"
#include "splitloop/scenario/yaml_reader.hpp"

namespace splitloop::study {
namespace {

void check(const LogColumns& c) {
  if (c.positions != "auto" && c.positions != "qm" && c.positions != "q")
    throw Error(expected_found("positions column", "auto, qm or q", cat("'", c.positions, "'")));
  if (c.torque != "u" && c.torque != "tau")
    throw Error(expected_found("torque column", "u or tau", cat("'", c.torque, "'")));
}

}  // namespace

identification::MotionLog read_motion_log(const std::string& path, const LogColumns& c,
                                          std::string* used) {
  check(c);
  const results::Table table = results::read_table(path);
  const int t = table.find("t");
  if (t < 0) throw Error(expected_found(path + ":1", "a column t (time [s])", "none"));
  std::string pos = c.positions;
  if (pos == "auto") pos = table.joints("qm") > 0 ? "qm" : "q";
  identification::MotionLog log;
  log.n = table.joints(pos);
  if (log.n == 0)
    throw Error(
        expected_found(path + ":1", cat("position columns ", pos, "_1, ", pos, "_2, ..."), "none"));
  log.t = table.columns[static_cast<std::size_t>(t)];
  table.block(pos, log.n, log.q);
  if (!table.block(c.torque, log.n, log.tau))
    throw Error(expected_found(
        path + ":1", cat("torque columns ", c.torque, "_1 to ", c.torque, "_", log.n), "none"));
  if (used) *used = cat(pos, " positions, ", c.torque, " torques");
  return log;
}

identification::MotionLog motion_log(const node::RunLog& run, const LogColumns& c) {
  check(c);
  const bool sensor = c.positions == "qm" || (c.positions == "auto" && !run.qm.empty());
  const std::vector<double>& q = sensor ? run.qm : run.q;
  const std::vector<double>& tau = c.torque == "tau" ? run.tau : run.u;
  if (q.empty() || tau.empty())
    throw Error(expected_found("run log", cat(sensor ? "qm" : "q", " and ", c.torque, " signals"),
                               cat(q.empty() ? "no positions" : "no torques")));
  return identification::MotionLog{run.n, run.t, q, tau};
}

namespace {

/// n lists of L numbers, as YAML flow text.
std::string lists(const std::vector<double>& v, int n, int L) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) {
    s += i ? ", [" : "[";
    for (int l = 0; l < L; ++l)
      s += (l ? ", " : "") + scenario::yaml_number(v[static_cast<std::size_t>(i * L + l)]);
    s += "]";
  }
  return s + "]";
}

}  // namespace

std::string excitation_scenario(const control::ReferenceSpec& r, const std::string& urdf,
                                const std::string& base, double duration_s,
                                const std::string& out) {
  if (r.type != control::ReferenceType::kFourier)
    throw Error(
        expected_found("excitation reference", "a Fourier series", control::to_string(r.type)));
  YAML::Node root = base.empty() ? YAML::Node(YAML::NodeType::Map) : scenario::load_yaml(base);
  if (!root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
  // the base's paths, read from its folder, as seen from where this is written
  const std::filesystem::path to = scenario::folder_of(out);
  if (!base.empty()) scenario::rebase_scenario_paths(root, scenario::folder_of(base), to);
  const int n = static_cast<int>(r.base.size());
  // each joint in its own unit (a prismatic joint's base in mm)
  const std::string base_deg = scenario::yaml_deg_list(dynamics::load_urdf(urdf), r.base);
  const std::vector<std::pair<std::string, std::string>> keys = {
      {"name", "excitation"},
      {"robot.urdf", scenario::relative_path(scenario::resolve_path(urdf, {}), to)},
      {"robot.start", "rest"},
      {"reference.type", "fourier"},
      {"reference.frequency_hz", scenario::yaml_number(r.frequency_hz)},
      {"reference.base_deg", base_deg},
      {"reference.fourier_a", lists(r.fourier_a, n, r.harmonics)},
      {"reference.fourier_b", lists(r.fourier_b, n, r.harmonics)},
      {"controller.law", "pd"},
      {"placement", "local"},
      {"timing.local_hz", "1000"},
      {"timing.local_exec_ms", "0.1"},
      {"duration_s", scenario::yaml_number(duration_s)},
      {"settling_s", scenario::yaml_number(std::min(1.0, duration_s / 2))}};
  // a base scenario's reference keys of another type would not apply, nor
  // what its gains were tuned for
  if (root["reference"]) root.remove("reference");
  if (root["controller"] && root["controller"].IsMap() && root["controller"]["tuned_for"])
    root["controller"].remove("tuned_for");
  for (const auto& [k, v] : keys) scenario::set_path(root, k, v);
  YAML::Emitter text;
  text << root;
  return "# An excitation trajectory for identification, written by `splitloop excite`.\n"
         "# Run it (`splitloop run`), then identify from its log (`splitloop identify`).\n"
         "# Every key: docs/scenarios.md; the path: docs/identification.md.\n" +
         std::string(text.c_str()) + "\n";
}

}  // namespace splitloop::study
