#include "splitloop/experiment/outputs.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "splitloop/core/error.hpp"

namespace splitloop::experiment {

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw Error(cat("cannot write '", path, "': ", std::strerror(errno)));
  f << text;
  if (!f) throw Error(cat("cannot write '", path, "': ", std::strerror(errno)));
}

void make_dirs(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw Error(cat("cannot create folder '", path, "': ", ec.message()));
}

void write_csv(const std::string& path, const node::RunLog& log) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw Error(cat("cannot write '", path, "': ", std::strerror(errno)));
  const int n = log.n;
  std::string header = "t";
  for (const char* name : {"qd", "q", "e_deg", "u", "s", "y"})
    for (int i = 1; i <= n; ++i) header += cat(",", name, "_", i);
  header += ",age_ms\n";
  std::fputs(header.c_str(), f);
  char buf[64];
  std::string line;
  for (std::size_t k = 0; k < log.rows(); ++k) {
    line.clear();
    std::snprintf(buf, sizeof buf, "%.4f", log.t[k]);
    line += buf;
    const auto col = [&](const std::vector<double>& v, double scale) {
      for (int i = 0; i < n; ++i) {
        std::snprintf(buf, sizeof buf, ",%.9g", v[k * n + i] * scale);
        line += buf;
      }
    };
    col(log.qd, 1.0);
    col(log.q, 1.0);
    for (int i = 0; i < n; ++i) {
      std::snprintf(buf, sizeof buf, ",%.9g",
                    (log.qd[k * n + i] - log.q[k * n + i]) * 180.0 / M_PI);
      line += buf;
    }
    col(log.u, 1.0);
    col(log.s, 1.0);
    col(log.y, 1.0);
    std::snprintf(buf, sizeof buf, ",%.4f\n", log.age_ms[k]);
    line += buf;
    std::fputs(line.c_str(), f);
  }
  if (std::fclose(f) != 0) throw Error(cat("cannot write '", path, "': ", std::strerror(errno)));
}

node::RunLog read_csv(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw Error(cat("cannot read '", path, "': ", std::strerror(errno)));
  std::string line;
  if (!std::getline(f, line) || line.rfind("t,qd_1", 0) != 0)
    throw Error(expected_found(path + ":1", "a splitloop log header (t,qd_1,...)",
                               cat("'", line.substr(0, 40), "'")));
  const auto columns = static_cast<int>(std::count(line.begin(), line.end(), ',')) + 1;
  if ((columns - 2) % 6 != 0 || columns < 8)
    throw Error(
        expected_found(path + ":1", "t, 6 columns per joint and age_ms", cat(columns, " columns")));
  node::RunLog log;
  log.n = (columns - 2) / 6;
  const auto n = static_cast<std::size_t>(log.n);
  std::vector<double> row;
  for (int number = 2; std::getline(f, line); ++number) {
    if (line.empty()) continue;
    row.clear();
    const char* p = line.c_str();
    while (true) {
      char* end = nullptr;
      row.push_back(std::strtod(p, &end));
      if (end == p)
        throw Error(expected_found(cat(path, ":", number, ": column ", row.size()), "a number",
                                   cat("'", std::string(p).substr(0, 20), "'")));
      if (*end == '\0' || *end == '\r') break;
      if (*end != ',')
        throw Error(
            expected_found(cat(path, ":", number), "comma-separated numbers", cat("'", *end, "'")));
      p = end + 1;
    }
    if (row.size() != static_cast<std::size_t>(columns))
      throw Error(
          expected_found(cat(path, ":", number), cat(columns, " columns"), cat(row.size())));
    log.t.push_back(row[0]);
    const auto put = [&](std::vector<double>& v, std::size_t block) {
      v.insert(v.end(), row.begin() + 1 + static_cast<long>(block * n),
               row.begin() + 1 + static_cast<long>((block + 1) * n));
    };
    put(log.qd, 0);
    put(log.q, 1);  // block 2 is e_deg, derived
    put(log.u, 3);
    put(log.s, 4);
    put(log.y, 5);
    log.age_ms.push_back(row.back());
  }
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

nlohmann::json to_json(const Metrics& m) {
  nlohmann::json j = {{"rms_deg", to_json(m.rms_deg)},
                      {"rms_settled_deg", to_json(m.rms_settled_deg)},
                      {"max_abs_deg", to_json(m.max_abs_deg)},
                      {"chattering_nm", to_json(m.chattering_nm)},
                      {"rms_torque_nm", to_json(m.rms_torque_nm)},
                      {"samples", m.samples},
                      {"command_age_ms", dist_json(m.command_age_ms)},
                      {"uplink", link_json(m.uplink)},
                      {"downlink", link_json(m.downlink)},
                      {"saturated_writes", m.saturated_writes},
                      {"rejected_writes", m.rejected_writes},
                      {"controller_faults", m.controller_faults},
                      {"rc_ticks_without_command", m.rc_without_command},
                      {"sensor_faults", m.sensor_faults},
                      {"writes_refused", m.writes_refused},
                      {"safety", to_json(m.safety)},
                      {"finite", m.finite}};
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

nlohmann::json to_json(const node::ReceiveCounters& c) {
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

nlohmann::json describe(const Scenario& s) {
  const char* law = s.law.type == control::LawSpec::Type::kSosm  ? "sosm"
                    : s.law.type == control::LawSpec::Type::kPd  ? "pd"
                    : s.law.type == control::LawSpec::Type::kSmc ? "smc"
                                                                 : "super_twisting";
  return {{"name", s.name},
          {"file", s.file},
          {"robot", s.urdf},
          {"reference", control::to_string(s.reference.type)},
          {"placement", node::to_string(s.placement)},
          {"t_max_ms", s.downlink.t_max_ms},
          {"uplink_t_max_ms", s.uplink.t_max_ms},
          {"loss", s.downlink.loss},
          {"law", law},
          {"beta", s.law.sosm.beta},
          {"form", s.law.sosm.form == control::SosmForm::kPaper ? "paper" : "compensated"},
          {"friction_on_rc", s.friction_on_rc},
          {"integrator", s.plant.integrator == plant::Integrator::kRk4 ? "rk4" : "euler"},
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
  return j;
}

}  // namespace splitloop::experiment
