#include "splitloop/deploy/deploy.hpp"

#include <filesystem>
#include <optional>

#include "splitloop/core/error.hpp"
#include "splitloop/net/auth.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/system.hpp"
#include "splitloop/scenario/yaml_reader.hpp"

namespace splitloop::deploy {
namespace {

/// A path in the file `file`: read from its folder; "" stays "".
std::string relative_to(const std::string& file, const std::string& path) {
  return path.empty() ? path : scenario::resolve_path(path, scenario::folder_of(file));
}

net::MacKey read_key(scenario::YamlReader& r, const std::string& file, bool& authenticated) {
  const std::string key = r.string("key", "");
  if (key.empty())
    throw Error(expected_found(r.where("key"),
                               "a key file, or `none` to run without authentication", "nothing"));
  if (key == "none") {
    authenticated = false;
    return {};
  }
  return net::load_key_file(relative_to(file, key));
}

/// An address key, resolved now so that a bad one is reported at its line.
net::Endpoint read_endpoint(scenario::YamlReader& r, const char* key, const std::string& fallback,
                            bool names) {
  const std::string text = r.string(key, fallback);
  try {
    return net::resolve(text, names);
  } catch (const Error& e) {
    throw Error(cat(r.where(key), ": ", e.what()));
  }
}

/// The optional `mirror` key (a copy of every datagram, for tests and taps).
std::optional<net::Endpoint> read_mirror(scenario::YamlReader& r, bool names) {
  if (r.string("mirror", "").empty()) return std::nullopt;
  return read_endpoint(r, "mirror", "", names);
}

rt::RtSettings read_rt(scenario::YamlReader r) {
  r.known({"priority", "cpu", "lock_memory", "strict"});
  rt::RtSettings s;
  s.priority = static_cast<int>(r.integer("priority", 0, scenario::between(0, 99)));
  s.cpu = static_cast<int>(r.integer("cpu", -1, scenario::between(-1, 1023)));
  s.lock_memory = r.boolean("lock_memory", true);
  s.strict = r.boolean("strict", false);
  r.finish();
  return s;
}

/// The optional `command` block: the command port for goals at run time
/// (docs/motion.md). Its key is required: goals are never unauthenticated.
runtime::CommandPortConfig read_command(scenario::YamlReader& top, const std::string& file,
                                        bool names) {
  runtime::CommandPortConfig c;
  if (!top.has("command")) return c;
  scenario::YamlReader r = top.child("command");
  r.known({"listen", "key", "freshness_s"});
  if (r.string("listen", "").empty())
    throw Error(
        expected_found(r.where("listen"), "the command port's address, host:port", "nothing"));
  (void)read_endpoint(r, "listen", "", names);
  c.listen = r.string("listen", "");
  const std::string key = r.string("key", "");
  if (key.empty() || key == "none")
    throw Error(expected_found(r.where("key"),
                               "a commander key file (`splitloop keygen FILE`; goals are never "
                               "unauthenticated)",
                               key.empty() ? "nothing" : "none"));
  c.key = net::load_key_file(relative_to(file, key));
  c.freshness = from_seconds(r.number("freshness_s", 2.0, scenario::positive(3600.0)));
  r.finish();
  return c;
}

/// A scenario's `stream` block is the co-simulation's commander: real
/// processes are streamed to by a real one.
void refuse_stream(const scenario::Scenario& sc, const std::string& file) {
  if (sc.stream.enabled)
    throw Error(expected_found(cat(file, ": stream"),
                               "no `stream` block for real processes (it streams in virtual time; "
                               "to a running robot: splitloop stream)",
                               "a stream block"));
}

std::vector<scenario::Override> read_overrides(scenario::YamlReader& r) {
  std::vector<scenario::Override> out;
  const std::string joined = r.string("scenario_set", "");
  std::size_t start = 0;
  while (start < joined.size()) {
    const std::size_t end = joined.find(';', start);
    const std::string item =
        joined.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!item.empty()) out.push_back(scenario::parse_override(item));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

YAML::Node realtime_node(const rt::RtSettings& s) {
  YAML::Node n;
  n["priority"] = s.priority;
  n["cpu"] = s.cpu;
  n["lock_memory"] = s.lock_memory;
  n["strict"] = s.strict;
  return n;
}

std::string joined(const std::vector<scenario::Override>& overrides) {
  std::string out;
  for (const auto& [k, v] : overrides) out += (out.empty() ? "" : ";") + k + "=" + v;
  return out;
}

std::string emit(const YAML::Node& root, const char* who) {
  YAML::Emitter e;
  e << YAML::Comment(cat("an ", who, " configuration (docs/realtime.md)")) << root;
  return std::string(e.c_str()) + "\n";
}

}  // namespace

std::string to_yaml(const McFile& f) {
  YAML::Node root;
  root["bind"] = f.bind;
  if (!f.address_file.empty()) root["address_file"] = f.address_file;
  root["out"] = f.out;
  root["duration_s"] = f.duration_s;
  root["session_timeout_s"] = f.session_timeout_s;
  if (f.shards != 1) root["shards"] = f.shards;
  if (f.busy_poll) root["busy_poll"] = true;
  root["realtime"] = realtime_node(f.realtime);
  if (!f.mirror.empty()) root["mirror"] = f.mirror;
  if (!f.command_listen.empty()) {
    root["command"]["listen"] = f.command_listen;
    root["command"]["key"] = f.command_key;
  }
  for (const McFile::Robot& r : f.robots) {
    YAML::Node n;
    n["id"] = r.id;
    n["count"] = r.count;
    n["key"] = r.key;
    n["scenario"] = r.scenario;
    if (!r.scenario_set.empty()) n["scenario_set"] = joined(r.scenario_set);
    n["log"] = r.log;
    root["robots"].push_back(n);
  }
  return emit(root, "MC");
}

std::string to_yaml(const RcFile& f) {
  YAML::Node root;
  root["scenario"] = f.scenario;
  if (!f.scenario_set.empty()) root["scenario_set"] = joined(f.scenario_set);
  root["robot_id"] = f.robot_id;
  root["robots"] = f.robots;
  root["mc"] = f.mc;
  if (!f.standby.empty()) {
    root["standby"] = f.standby;
    root["handover_after_ms"] = f.handover_after_ms;
  }
  root["bind"] = f.bind;
  root["key"] = f.key;
  root["out"] = f.out;
  root["realtime"] = realtime_node(f.realtime);
  root["handshake_timeout_s"] = f.handshake_timeout_s;
  root["log"] = f.log;
  if (!f.mirror.empty()) root["mirror"] = f.mirror;
  if (!f.command_listen.empty()) {
    root["command"]["listen"] = f.command_listen;
    root["command"]["key"] = f.command_key;
  }
  return emit(root, "RC");
}

namespace {

RcDeployment rc_config(const YAML::Node& root, const std::string& path, bool names);
McDeployment mc_config(const YAML::Node& root, const std::string& path, bool names);

}  // namespace

RcDeployment load_rc_config(const std::string& path) {
  return rc_config(scenario::load_yaml(path), path, true);
}
McDeployment load_mc_config(const std::string& path) {
  return mc_config(scenario::load_yaml(path), path, true);
}
RcDeployment rc_config_from_text(const std::string& yaml, const std::string& path, bool names) {
  return rc_config(scenario::parse_yaml(yaml, path), path, names);
}
McDeployment mc_config_from_text(const std::string& yaml, const std::string& path, bool names) {
  return mc_config(scenario::parse_yaml(yaml, path), path, names);
}

namespace {

RcDeployment rc_config(const YAML::Node& root, const std::string& path, bool names) {
  scenario::YamlReader top(root, path);
  top.known({"scenario", "scenario_set", "robot_id", "robots", "mc", "standby", "handover_after_ms",
             "bind", "key", "realtime", "handshake_timeout_s", "log", "mirror", "out", "command"});
  RcDeployment d;
  const std::string scenario = relative_to(path, top.string("scenario", ""));
  if (scenario.empty())
    throw Error(expected_found(top.where("scenario"), "a scenario file", "nothing"));
  const std::vector<scenario::Override> overrides = read_overrides(top);
  const auto first_id =
      static_cast<std::uint32_t>(top.integer("robot_id", 1, scenario::between(1, 4e9)));
  const int count = static_cast<int>(top.integer("robots", 1, scenario::between(1, 1000)));
  const net::Endpoint mc = read_endpoint(top, "mc", "127.0.0.1:47000", names);
  const net::Endpoint standby = top.string("standby", "").empty()
                                    ? net::Endpoint{}
                                    : read_endpoint(top, "standby", "", names);
  if (standby.valid() && standby == mc)
    throw Error(expected_found(top.where("standby"), "another MC than `mc`", standby.text()));
  d.runtime.handover_after = from_seconds(
      top.number("handover_after_ms", 20.0, scenario::positive(scenario::kMaxMs)) * 1e-3);
  read_endpoint(top, "bind", "127.0.0.1:0", names);
  const std::string bind = top.string("bind", "127.0.0.1:0");
  const net::MacKey psk = read_key(top, path, d.authenticated);
  d.runtime.bind = bind;
  d.runtime.rt = read_rt(top.child("realtime"));
  d.runtime.handshake_timeout = from_seconds(
      top.number("handshake_timeout_s", 5.0, scenario::positive(scenario::kMaxSeconds)));
  d.runtime.log = top.boolean("log", true);
  if (auto m = read_mirror(top, names)) d.runtime.mirror = *m;
  d.runtime.command = read_command(top, path, names);
  d.out = relative_to(path, top.string("out", "results/rc"));
  top.finish();
  for (int k = 0; k < count; ++k) {
    std::vector<scenario::Override> o = overrides;
    o.push_back({"seed", std::to_string(k + 1)});  // fleets: each robot its own seed unless set
    if (k == 0) o.pop_back();
    scenario::Scenario sc = scenario::load_scenario(scenario, o);
    refuse_stream(sc, scenario);
    if (sc.placement == node::Placement::kLocal)
      throw Error(
          expected_found(cat(scenario, ": placement"), "central or split for an RC", "local"));
    runtime::RcRobotSetup s =
        scenario::rc_robot_setup(sc, first_id + static_cast<std::uint32_t>(k));
    if (standby.valid() && d.runtime.handover_after >= sc.safety.stale_after)
      throw Error(expected_found(
          top.where("handover_after_ms"),
          cat("less than the watchdog bound safety.stale_ms = ",
              static_cast<double>(sc.safety.stale_after) * 1e-6, " ms of ", scenario),
          cat(static_cast<double>(d.runtime.handover_after) * 1e-6, " ms")));
    s.mc = mc;
    s.standby = standby;
    s.psk = psk;
    d.runtime.period = sc.timing.rc_period;
    d.runtime.duration = from_seconds(sc.duration_s);
    d.runtime.robots.push_back(std::move(s));
    d.scenarios.push_back(std::move(sc));
  }
  return d;
}

McDeployment mc_config(const YAML::Node& root, const std::string& path, bool names) {
  scenario::YamlReader top(root, path);
  top.known({"bind", "duration_s", "session_timeout_s", "shards", "busy_poll", "realtime", "out",
             "address_file", "mirror", "robots", "command"});
  McDeployment d;
  read_endpoint(top, "bind", "127.0.0.1:47000", names);
  d.runtime.bind = top.string("bind", "127.0.0.1:47000");
  d.runtime.duration =
      from_seconds(top.number("duration_s", 0.0, scenario::between(0, scenario::kMaxSeconds)));
  d.runtime.session_timeout =
      from_seconds(top.number("session_timeout_s", 5.0, scenario::positive(scenario::kMaxSeconds)));
  d.shards = static_cast<int>(top.integer("shards", 1, scenario::between(1, 64)));
  d.runtime.busy_poll = top.boolean("busy_poll", false);
  d.runtime.rt = read_rt(top.child("realtime"));
  d.out = relative_to(path, top.string("out", "results/mc"));
  d.address_file = relative_to(path, top.string("address_file", ""));
  if (auto m = read_mirror(top, names)) d.runtime.mirror = *m;
  d.runtime.command = read_command(top, path, names);
  if (!d.runtime.command.listen.empty() && d.shards > 1)
    throw Error(
        expected_found(top.where("shards"), "1 with a command port (`command`)", cat(d.shards)));
  const YAML::Node robots = root["robots"];
  top.mark_read("robots");  // a list, read below
  if (!robots || !robots.IsSequence() || robots.size() == 0)
    throw Error(
        expected_found(top.where("robots"), "a list of robots (id, key, scenario)", "nothing"));
  for (std::size_t i = 0; i < robots.size(); ++i) {
    scenario::YamlReader r(robots[i], path, cat("robots[", i, "]"));
    r.known({"id", "count", "scenario", "scenario_set", "key", "log"});
    const auto id = static_cast<std::uint32_t>(r.integer("id", 0, scenario::between(1, 4e9)));
    const int count = static_cast<int>(r.integer("count", 1, scenario::between(1, 1000)));
    const std::string scenario = relative_to(path, r.string("scenario", ""));
    if (scenario.empty())
      throw Error(expected_found(r.where("scenario"), "a scenario file", "nothing"));
    const std::vector<scenario::Override> overrides = read_overrides(r);
    const net::MacKey psk = read_key(r, path, d.authenticated);
    const bool log = r.boolean("log", false);
    r.finish();
    const scenario::Scenario sc = scenario::load_scenario(scenario, overrides);
    refuse_stream(sc, scenario);
    d.warnings.insert(d.warnings.end(), sc.warnings.begin(), sc.warnings.end());
    if (sc.placement == node::Placement::kLocal)
      throw Error(
          expected_found(cat(scenario, ": placement"), "central or split for an MC", "local"));
    // one thread, one period: every robot's scenario must agree on it
    if (!d.runtime.robots.empty() && sc.timing.mc_period != d.runtime.period)
      throw Error(expected_found(cat(r.where("scenario"), " (", scenario, ")"),
                                 cat("the MC period of the robots before it, ",
                                     static_cast<double>(d.runtime.period) * 1e-6, " ms"),
                                 cat(static_cast<double>(sc.timing.mc_period) * 1e-6, " ms")));
    d.runtime.period = sc.timing.mc_period;
    for (int k = 0; k < count; ++k) {
      const std::uint32_t robot_id = id + static_cast<std::uint32_t>(k);
      for (const runtime::McRobotSetup& earlier : d.runtime.robots)
        if (earlier.robot_id == robot_id)
          throw Error(expected_found(r.where("id"), "robot ids given once",
                                     cat("robot ", robot_id, " again (count ", count, ")")));
      runtime::McRobotSetup s = scenario::mc_robot_setup(sc, robot_id);
      s.psk = psk;
      // central: the law's s and y, one row per sample of the scenario's run
      if (log && sc.placement == node::Placement::kCentral)
        s.log_rows = static_cast<std::size_t>(sc.duration_s / to_seconds(sc.timing.rc_period)) + 16;
      d.runtime.robots.push_back(std::move(s));
    }
  }
  top.finish();
  return d;
}

}  // namespace

}  // namespace splitloop::deploy
