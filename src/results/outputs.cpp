#include "splitloop/results/outputs.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <unordered_set>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/units.hpp"
#include "splitloop/scenario/paths.hpp"

namespace splitloop::results {

void write_file(const std::string& path, const std::string& text) {
  scenario::prepare_output_file(path);
  std::ofstream f(path, std::ios::binary);
  if (!f) throw Error(cat("cannot write '", path, "': ", std::strerror(errno)));
  f << text;
  if (!f) throw Error(cat("cannot write '", path, "': ", std::strerror(errno)));
}

void make_dirs(const std::string& path) { scenario::prepare_output_folder(path); }

std::vector<LogColumn> log_columns(const node::RunLog& log) {
  const int n = log.n;
  const std::size_t rows = log.rows(), cells = rows * static_cast<std::size_t>(n);
  std::vector<LogColumn> out;
  out.push_back({"t", log.t.data(), 1, {}, true});
  const auto block = [&](const char* name, const std::vector<double>& v) {
    for (int i = 0; i < n; ++i)
      out.push_back({cat(name, "_", i + 1), v.data() + i, static_cast<std::size_t>(n), {}, false});
  };
  block("qd", log.qd);
  block("q", log.q);
  if (log.qm.size() == cells) block("qm", log.qm);  // the optional blocks only when held
  // the error in the joint's display unit, which its name says: e_deg_i, e_mm_i
  const Vec scale = display_scale(log);
  for (int i = 0; i < n; ++i) {
    LogColumn c{cat("e_", dynamics::display_name(joint_type(log, i)), "_", i + 1), nullptr, 1,
                std::vector<double>(rows), false};
    for (std::size_t k = 0; k < rows; ++k)
      c.computed[k] = (log.qd[k * n + i] - log.q[k * n + i]) * scale[i];
    out.push_back(std::move(c));
  }
  block("u", log.u);
  if (log.tau.size() == cells) block("tau", log.tau);
  block("s", log.s);
  block("y", log.y);
  out.push_back({"age_ms", log.age_ms.data(), 1, {}, true});
  return out;
}

void write_csv(const std::string& path, const node::RunLog& log) {
  scenario::prepare_output_file(path);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw Error(cat("cannot write '", path, "': ", std::strerror(errno)));
  const std::vector<LogColumn> columns = log_columns(log);
  std::string header;
  for (const LogColumn& c : columns) header += (header.empty() ? "" : ",") + c.name;
  header += "\n";
  std::fputs(header.c_str(), f);
  char buf[64];
  std::string line;
  for (std::size_t k = 0; k < log.rows(); ++k) {
    line.clear();
    for (std::size_t c = 0; c < columns.size(); ++c) {
      std::snprintf(buf, sizeof buf, columns[c].time_like ? "%s%.4f" : "%s%.9g", c ? "," : "",
                    columns[c].at(k));
      line += buf;
    }
    line += '\n';
    std::fputs(line.c_str(), f);
  }
  if (std::fclose(f) != 0) throw Error(cat("cannot write '", path, "': ", std::strerror(errno)));
}

Table read_table(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(cat("cannot read '", path, "': ", std::strerror(errno)));
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (!ec && bytes > kMaxTableBytes)
    throw Error(expected_found(path, cat("a CSV file of at most ", kMaxTableBytes >> 20, " MiB"),
                               cat(bytes >> 20, " MiB")));
  Table table;
  table.file = path;
  std::string line;
  if (!std::getline(f, line) || line.empty())
    throw Error(expected_found(path + ":1", "a header of column names (t,...)", "nothing"));
  if (!line.empty() && line.back() == '\r') line.pop_back();
  std::unordered_set<std::string> seen;
  for (std::size_t at = 0;;) {
    const std::size_t comma = line.find(',', at);
    std::string name = line.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    if (name.empty()) throw Error(expected_found(path + ":1", "column names", "an empty name"));
    if (table.names.size() == kMaxTableColumns)
      throw Error(
          expected_found(path + ":1", cat("at most ", kMaxTableColumns, " columns"), "more"));
    if (!seen.insert(name).second)
      throw Error(expected_found(path + ":1", "unique column names", cat("'", name, "' twice")));
    table.names.push_back(std::move(name));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  const std::size_t columns = table.names.size();
  table.columns.resize(columns);
  std::vector<double> row;
  for (int number = 2; std::getline(f, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    row.clear();
    const char* p = line.c_str();
    while (true) {
      char* end = nullptr;
      row.push_back(std::strtod(p, &end));
      if (end == p)
        throw Error(
            expected_found(cat(path, ":", number, ": column ", row.size(), " (",
                               row.size() <= columns ? table.names[row.size() - 1] : "extra", ")"),
                           "a number", cat("'", std::string(p).substr(0, 20), "'")));
      if (*end == '\0') break;
      if (*end != ',')
        throw Error(
            expected_found(cat(path, ":", number), "comma-separated numbers", cat("'", *end, "'")));
      p = end + 1;
    }
    if (row.size() != columns)
      throw Error(
          expected_found(cat(path, ":", number), cat(columns, " columns"), cat(row.size())));
    for (std::size_t c = 0; c < columns; ++c) table.columns[c].push_back(row[c]);
  }
  return table;
}

int Table::find(const std::string& name) const noexcept {
  for (std::size_t c = 0; c < names.size(); ++c)
    if (names[c] == name) return static_cast<int>(c);
  return -1;
}

int Table::joints(const std::string& block) const noexcept {
  int n = 0;
  while (n < kMaxJoints && find(cat(block, "_", n + 1)) >= 0) ++n;
  return n;
}

bool Table::block(const std::string& name, int n, std::vector<double>& out) const {
  std::vector<int> cols;
  for (int i = 1; i <= n; ++i) {
    const int c = find(cat(name, "_", i));
    if (c < 0) {
      if (i == 1) return false;
      throw Error(expected_found(file + ":1", cat("columns ", name, "_1 to ", name, "_", n),
                                 cat("no ", name, "_", i)));
    }
    cols.push_back(c);
  }
  const std::size_t rows = this->rows();
  out.resize(rows * static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < rows; ++k)
    for (int i = 0; i < n; ++i)
      out[k * static_cast<std::size_t>(n) + static_cast<std::size_t>(i)] =
          columns[static_cast<std::size_t>(cols[static_cast<std::size_t>(i)])][k];
  return true;
}

node::RunLog read_csv(const std::string& path) {
  const Table table = read_table(path);
  node::RunLog log;
  log.n = table.joints("q");
  if (table.find("t") != 0 || log.n == 0)
    throw Error(
        expected_found(path + ":1", "a splitloop log header (t, qd_i, q_i, u_i, ...)",
                       cat("'", table.names.front(), table.names.size() > 1 ? ",...'" : "'")));
  const std::size_t rows = table.rows();
  const std::size_t cells = rows * static_cast<std::size_t>(log.n);
  log.t = table.columns[0];
  for (auto [name, v] : {std::pair{"qd", &log.qd}, std::pair{"u", &log.u}})
    if (!table.block(name, log.n, *v))
      throw Error(
          expected_found(path + ":1", cat("columns ", name, "_1 to ", name, "_", log.n), "none"));
  table.block("q", log.n, log.q);
  table.block("qm", log.n, log.qm);
  table.block("tau", log.n, log.tau);
  for (auto* v : {&log.s, &log.y})
    if (!table.block(v == &log.s ? "s" : "y", log.n, *v))
      v->assign(cells, std::numeric_limits<double>::quiet_NaN());
  // a prismatic joint's error column is in mm (e_mm_i): its type
  for (int i = 1; i <= log.n; ++i)
    if (table.find(cat("e_mm_", i)) >= 0) {
      log.types.assign(static_cast<std::size_t>(log.n), dynamics::JointType::kRevolute);
      break;
    }
  if (!log.types.empty())
    for (int i = 1; i <= log.n; ++i)
      if (table.find(cat("e_mm_", i)) >= 0)
        log.types[static_cast<std::size_t>(i - 1)] = dynamics::JointType::kPrismatic;
  const int age = table.find("age_ms");
  if (age >= 0)
    log.age_ms = table.columns[static_cast<std::size_t>(age)];
  else
    log.age_ms.assign(rows, -1.0);
  return log;
}

nlohmann::json to_json(const Vec& v) {
  nlohmann::json j = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) j.push_back(v[i]);
  return j;
}

namespace {

nlohmann::json link_json(const node::LinkStats& l) {
  return {{"sent", l.sent},
          {"delivered", l.delivered},
          {"stale", l.stale},
          {"lost", l.lost},
          {"in_flight", l.in_flight}};
}

nlohmann::json dist_json(const Distribution& d) {
  return {{"mean", d.mean}, {"p50", d.p50}, {"p99", d.p99}, {"max", d.max}, {"count", d.count}};
}

}  // namespace

void put_per_kind(nlohmann::json& j, const std::string& revolute_key,
                  const std::string& prismatic_key, const Vec& v,
                  const std::vector<dynamics::JointType>& types) {
  const bool any_prismatic =
      std::find(types.begin(), types.end(), dynamics::JointType::kPrismatic) != types.end();
  if (!any_prismatic) {
    j[revolute_key] = to_json(v);
    return;
  }
  nlohmann::json a = nlohmann::json::array(), b = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) {
    const bool prismatic = types[static_cast<std::size_t>(i)] == dynamics::JointType::kPrismatic;
    (prismatic ? b : a).push_back(v[i]);
    (prismatic ? a : b).push_back(nullptr);
  }
  j[revolute_key] = a;
  j[prismatic_key] = b;
}

Vec get_per_kind(const nlohmann::json& j, const std::string& revolute_key,
                 const std::string& prismatic_key, const std::vector<dynamics::JointType>& types) {
  Vec v(static_cast<int>(types.size()));
  for (std::size_t i = 0; i < types.size(); ++i) {
    const bool prismatic = types[i] == dynamics::JointType::kPrismatic;
    v[static_cast<int>(i)] = j.at(prismatic ? prismatic_key : revolute_key).at(i).get<double>();
  }
  return v;
}

std::string errors_text(const Vec& v, const std::vector<dynamics::JointType>& types,
                        int precision) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision);
  const bool mixed = dynamics::mixed_kinds(types);
  if (!mixed)
    os << "["
       << dynamics::display_name(types.empty() ? dynamics::JointType::kRevolute : types.front())
       << "] ";
  for (int i = 0; i < v.size(); ++i) {
    os << (i ? " / " : "") << v[i];
    if (mixed) os << " " << dynamics::display_name(types[static_cast<std::size_t>(i)]);
  }
  return os.str();
}

nlohmann::json to_json(const Metrics& m) {
  nlohmann::json j = {{"samples", m.samples},
                      {"command_age_ms", dist_json(m.command_age_ms)},
                      {"uplink", link_json(m.uplink)},
                      {"downlink", link_json(m.downlink)},
                      {"saturated_writes", m.saturated_writes},
                      {"end_stop_hits", m.end_stop_hits},
                      {"rejected_writes", m.rejected_writes},
                      {"controller_faults", m.controller_faults},
                      {"rc_ticks_without_command", m.rc_without_command},
                      {"sensor_faults", m.sensor_faults},
                      {"writes_refused", m.writes_refused},
                      {"safety", to_json(m.safety)},
                      {"finite", m.finite}};
  put_per_kind(j, "rms_deg", "rms_mm", m.rms_deg, m.types);
  put_per_kind(j, "rms_settled_deg", "rms_settled_mm", m.rms_settled_deg, m.types);
  put_per_kind(j, "max_abs_deg", "max_abs_mm", m.max_abs_deg, m.types);
  put_per_kind(j, "chattering_nm", "chattering_n", m.chattering_nm, m.types);
  put_per_kind(j, "rms_torque_nm", "rms_force_n", m.rms_torque_nm, m.types);
  if (m.model_term_error_rms_nm.size()) {
    j["model_term_error_rms_nm"] = to_json(m.model_term_error_rms_nm);
    j["model_term_error_p99_nm"] = to_json(m.model_term_error_p99_nm);
  }
  return j;
}

nlohmann::json to_json(const rt::Histogram& h) {
  const auto us = [](TimeNs ns) { return static_cast<double>(ns) * 1e-3; };
  return {{"count", h.count()},
          {"mean_us", h.mean_ns() * 1e-3},
          {"p50_us", us(h.percentile(0.5))},
          {"p99_us", us(h.percentile(0.99))},
          {"p999_us", us(h.percentile(0.999))},
          {"max_us", us(h.max())}};
}

nlohmann::json to_json(const rt::CycleStats& c) {
  return {{"cycles", c.cycles},
          {"overruns", c.overruns},
          {"missed_periods", c.missed_periods},
          {"wakeup_latency", to_json(c.wakeup)},
          {"compute_time", to_json(c.compute)}};
}

nlohmann::json to_json(const rt::RtReport& r) {
  return {{"sched_fifo", r.fifo},
          {"memory_locked", r.locked},
          {"pinned", r.pinned},
          {"warnings", r.warnings}};
}

nlohmann::json to_json(const link::GoalCounters& c) {
  return {{"received", to_json(c.received)},
          {"goals", c.goals},
          {"stale", c.stale},
          {"busy", c.busy},
          {"answers", c.answers},
          {"streamed", c.streamed},
          {"stream_dropped", c.stream_dropped}};
}

nlohmann::json to_json(const runtime::PathCounters& c) {
  nlohmann::json verdicts = nlohmann::json::object();
  for (int i = 0; i < net::kGoalVerdictCount; ++i) {
    const auto v = static_cast<net::GoalVerdict>(i);
    verdicts[std::string(name_of(net::kGoalVerdictNames, v))] =
        c.verdicts[static_cast<std::size_t>(i)];
  }
  return {{"received", c.received},
          {"invalid", c.invalid},
          {"replaced", c.replaced},
          {"followed", c.verdicts[static_cast<std::size_t>(net::GoalVerdict::kAccepted)]},
          {"verdicts", verdicts}};
}

nlohmann::json to_json(const link::ReceiveCounters& c) {
  nlohmann::json refused = nlohmann::json::object();
  for (int i = 1; i < net::kWireErrorCount; ++i)
    refused[net::to_string(static_cast<net::WireError>(i))] =
        c.refused[static_cast<std::size_t>(i)];
  return {{"accepted", c.accepted},
          {"handshakes", c.handshakes},
          {"refused", refused},
          {"truncated", c.truncated},
          {"unknown_robot", c.unknown_robot},
          {"wrong_session", c.wrong_session},
          {"wrong_type", c.wrong_type},
          {"replayed", c.replayed},
          {"too_old", c.too_old},
          {"late", c.late},
          {"total", c.total()},
          {"refused_total", c.refused_total()}};
}

nlohmann::json to_json(const node::SafetyCounters& s) {
  return {{"trips", s.trips},
          {"resumes", s.resumes},
          {"safe_ticks", s.safe_ticks},
          {"clamped_ticks", s.clamped_ticks},
          {"nonfinite", s.nonfinite},
          {"velocity_violations", s.velocity_violations},
          {"position_violations", s.position_violations}};
}

nlohmann::json safety_events_json(const node::RunRecord& r) {
  nlohmann::json events = nlohmann::json::array();
  for (const node::SafetyEvent& e : r.events)
    events.push_back({{"t_s", to_seconds(e.t)},
                      {"event", e.entered ? "safe" : "resumed"},
                      {"reason", node::to_string(e.reason)}});
  return events;
}

namespace {

/// Why the guard tripped, in words.
std::string trip_cause(node::SafeReason r, const node::SafetyConfig& s) {
  using node::SafeReason;
  const auto ms = [](TimeNs t) { return cat(static_cast<double>(t) * 1e-6, " ms"); };
  switch (r) {
    case node::SafeReason::kStale:
      return cat("no fresh command for ", ms(s.stale_after), " (the watchdog)");
    case node::SafeReason::kSensor:
      return cat("no good sensor reading for ", ms(s.sensor_stale_after));
    case node::SafeReason::kVelocity:
      return "a joint velocity beyond its limit (latched)";
    case node::SafeReason::kPosition:
      return "a joint beyond its position limit (latched)";
    case node::SafeReason::kNotFinite:
      return "the controller gave a NaN or Inf torque (latched)";
    case node::SafeReason::kNone:
      break;
  }
  return "?";
}

/// What ended a recoverable trip.
std::string resume_cause(node::SafeReason r, const node::SafetyConfig& s) {
  return r == node::SafeReason::kSensor
             ? cat(s.resume_after, " good readings in a row")
             : cat(s.resume_after, " fresh commands in a row (and good readings)");
}

}  // namespace

std::string safety_text(const node::RunRecord& r, const node::SafetyConfig& s,
                        const std::string& indent) {
  if (r.events.empty() && r.dropped_events == 0) return "";
  std::ostringstream os;
  os << std::fixed << std::setprecision(3);
  os << indent << "the RC's guard tripped " << r.safety.trips << " time"
     << (r.safety.trips == 1 ? "" : "s") << ", resumed " << r.safety.resumes << ":\n";
  bool safe = false;
  for (const node::SafetyEvent& e : r.events) {
    const char* name = node::to_string(e.reason);
    if (e.entered && safe)
      os << indent << "  t = " << to_seconds(e.t) << " s: still safe, now for " << name << ": "
         << trip_cause(e.reason, s) << "\n";
    else if (e.entered)
      os << indent << "  t = " << to_seconds(e.t) << " s: SAFE STATE (" << name
         << "): " << trip_cause(e.reason, s) << "; "
         << (s.mode == node::SafeMode::kHold ? "holding" : "braking") << "\n";
    else
      os << indent << "  t = " << to_seconds(e.t) << " s: resumed after " << name << ": "
         << resume_cause(e.reason, s)
         << "; rejoining the reference (time-optimal, within safety.rejoin_limits)\n";
    safe = e.entered;
  }
  if (safe) os << indent << "  the run ended in the safe state\n";
  if (r.dropped_events > 0)
    os << indent << "  (" << r.dropped_events << " more events not recorded: the first "
       << r.events.size() << " are)\n";
  return os.str();
}

nlohmann::json describe(const scenario::Scenario& s) {
  return {{"name", s.name},
          {"file", s.file},
          {"robot", s.urdf},
          {"plant_robot", s.plant_urdf.empty() ? s.urdf : s.plant_urdf},
          {"engine", to_string(s.engine)},
          {"reference", control::to_string(s.reference.type)},
          {"placement", node::to_string(s.placement)},
          {"t_max_ms", s.downlink.t_max_ms},
          {"uplink_t_max_ms", s.uplink.t_max_ms},
          {"loss", s.downlink.loss},
          {"law", control::to_string(s.law.type)},
          {"beta", s.law.sosm.beta},
          {"form", control::to_string(s.law.sosm.form)},
          {"friction_on_rc", s.friction_on_rc},
          {"friction_velocity", name_of(control::kFrictionVelocityNames, s.friction_velocity)},
          {"coulomb_fraction", s.coulomb_fraction},
          {"integrator", name_of(plant::kIntegratorNames, s.plant.integrator)},
          {"start", to_string(s.start)},
          {"duration_s", s.duration_s},
          {"settling_s", s.settling_s},
          {"seed", s.seed}};
}

nlohmann::json summary_json(const RunOutcome& run) {
  nlohmann::json j = describe(run.scenario);
  if (!run.error.empty()) {
    j["error"] = run.error;
    return j;
  }
  j["metrics"] = to_json(run.metrics);
  j["wall_s"] = run.wall_s;
  j["rc_ticks"] = run.result.rc.ticks;
  j["mc_ticks"] = run.result.mc.ticks;
  j["plant_substeps"] = run.result.plant.substeps;
  j["plant_integrator"] = name_of(plant::kIntegratorNames, run.plant_integrator);
  if (!run.plant_note.empty()) j["plant_note"] = run.plant_note;
  j["safety_events"] = safety_events_json(run.result);
  j["dropped"] = {{"log_rows", run.result.dropped_rows},
                  {"safety_events", run.result.dropped_events}};
  if (run.scenario.stream.enabled) {
    // the commander's stream: followed = delivered, dropped = overtaken or refused
    const node::LinkStats& c = run.result.command;
    j["stream"] = {{"rate_hz", run.scenario.stream.rate_hz},
                   {"link_t_max_ms", run.scenario.stream.link.t_max_ms},
                   {"link_loss", run.scenario.stream.link.loss},
                   {"sent", c.sent},
                   {"lost", c.lost},
                   {"followed", c.delivered},
                   {"dropped", c.stale},
                   {"in_flight", c.in_flight}};
  }
  return j;
}

}  // namespace splitloop::results
