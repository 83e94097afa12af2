#include "splitloop/results/realtime_results.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "splitloop/core/error.hpp"
#include "splitloop/results/outputs.hpp"

namespace splitloop::results {
namespace {

std::string fixed_text(double x, int precision) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision) << x;
  return os.str();
}

}  // namespace

nlohmann::json rc_summary(const scenario::Scenario& sc, const runtime::RcRobotResult& r,
                          const runtime::RcRunResult& run, Metrics& metrics) {
  RunOutcome outcome;
  outcome.scenario = sc;
  outcome.result = r.run;
  metrics = compute_metrics(r.run, sc.settling_s);
  outcome.metrics = metrics;
  nlohmann::json j = summary_json(outcome);
  j["mode"] = "real time";
  j["wall_s"] = run.wall_s;  // the process's run, handshake included (virtual time: its compute)
  j["robot_id"] = r.robot_id;
  j["received"] = to_json(r.link.received);
  j["unrouted"] = to_json(run.unrouted);  // the RC process's, shared by its robots
  j["round_trip"] = to_json(r.round_trip);
  put_counters(j, r.link);                       // the handshake's (core/counters.hpp: every row)
  put_counters(j, r.counters);                   // the runtime's
  j["batch_send_failures"] = run.send_failures;  // the RC process's socket, shared by its robots
  nlohmann::json handovers = nlohmann::json::array();
  const auto ms_or_null = [](TimeNs t) -> nlohmann::json {
    return t < 0 ? nlohmann::json() : nlohmann::json(static_cast<double>(t) * 1e-6);
  };
  for (const runtime::Handover& h : r.handovers)
    handovers.push_back({{"t_s", to_seconds(h.t)},
                         {"to", h.to_standby ? "standby" : "primary"},
                         {"quiet_ms", static_cast<double>(h.quiet) * 1e-6},
                         {"session_ms", ms_or_null(h.session)},
                         {"first_command_ms", ms_or_null(h.first_command)},
                         {"cancelled", h.cancelled}});
  j["handovers"] = handovers;
  j["cycles"] = to_json(run.cycles);
  j["realtime"] = to_json(run.rt);
  if (run.commands) j["commands"] = to_json(run.goals);       // the RC process's command port
  if (r.paths) j["trajectories"] = to_json(r.path_counters);  // ROS 2 JointTrajectory
  if (!r.failure.empty()) j["failure"] = r.failure;
  if (!r.diagnosis.empty()) j["diagnosis"] = r.diagnosis;
  return j;
}

namespace {

// "joint trajectories: received 3, followed 2, invalid 1, ..." and the loop's refusals
std::string paths_text(const runtime::PathCounters& p) {
  std::ostringstream os;
  os << "joint trajectories: received " << p.received << ", followed "
     << p.verdicts[static_cast<std::size_t>(net::GoalVerdict::kAccepted)] << ", invalid "
     << p.invalid << ", replaced before taken " << p.replaced;
  for (int i = 1; i < net::kGoalVerdictCount; ++i)
    if (const std::uint64_t n = p.verdicts[static_cast<std::size_t>(i)])
      os << ", " << name_of(net::kGoalVerdictNames, static_cast<net::GoalVerdict>(i)) << " " << n;
  os << "\n";
  return os.str();
}

}  // namespace

std::string rc_text(const scenario::Scenario& sc, const runtime::RcRobotResult& r,
                    const Metrics& m) {
  std::ostringstream os;
  os << "robot " << r.robot_id << " (" << node::to_string(sc.placement) << ", "
     << control::to_string(sc.reference.type) << "): ";
  if (!r.failure.empty()) os << "FAILED: " << r.failure << "\n";
  os << "  RMS " << errors_text(m.rms_deg, m.types) << ", after " << sc.settling_s << " s "
     << errors_text(m.rms_settled_deg, m.types) << ", max |e| "
     << errors_text(m.max_abs_deg, m.types, 3) << "\n";
  os << "  round trip [us] p50 " << r.round_trip.percentile(0.5) / 1000 << ", p99 "
     << r.round_trip.percentile(0.99) / 1000 << ", max " << r.round_trip.max() / 1000
     << "; age of applied command [ms] p99 " << m.command_age_ms.p99 << "\n";
  // every counter, by table (core/counters.hpp)
  os << "  commands accepted " << r.link.received.accepted << ", refused "
     << r.link.received.refused_total() << "; " << counters_text(r.link) << "\n";
  os << "  " << counters_text(r.counters) << "\n";
  os << "  " << counters_text(m.rc) << "\n";
  os << "  safety: " << counters_text(m.safety) << "\n";
  os << safety_text(r.run, sc.safety, "    ");
  const auto ms = [](TimeNs t) { return fixed_text(static_cast<double>(t) * 1e-6, 1) + " ms"; };
  for (const runtime::Handover& h : r.handovers) {
    os << "  t = " << fixed_text(to_seconds(h.t), 3) << " s: no command for " << ms(h.quiet)
       << ", handing over to the " << (h.to_standby ? "standby" : "primary") << " MC: ";
    if (h.cancelled && h.session < 0)
      os << "cancelled, the MC answered again\n";
    else if (h.session < 0)
      os << "no WELCOME\n";
    else
      os << "its session after " << ms(h.session) << ", its first command after "
         << (h.first_command < 0 ? std::string("(none)") : ms(h.first_command)) << "\n";
  }
  if (r.paths) os << "  " << paths_text(r.path_counters);
  if (!r.diagnosis.empty() && r.failure.find(r.diagnosis) == std::string::npos)
    os << "  note: " << r.diagnosis << "\n";
  return os.str();
}

nlohmann::json mc_summary(const runtime::McRunResult& r) {
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& x : r.robots) {
    nlohmann::json robot = {{"robot_id", x.robot_id}, {"received", to_json(x.link.received)}};
    put_counters(robot, x.counters);  // every row of each table (core/counters.hpp)
    put_counters(robot, x.link);
    put_counters(robot, x.node);
    robot["service_time"] = to_json(x.service);
    robots.push_back(std::move(robot));
  }
  for (std::size_t i = 0; i < r.robots.size(); ++i)
    if (r.robots[i].paths) robots[i]["trajectories"] = to_json(r.robots[i].path_counters);
  nlohmann::json j = {{"bound", r.bound.text()},         {"robots", robots},
                      {"unrouted", to_json(r.unrouted)}, {"send_failures", r.send_failures},
                      {"cycles", to_json(r.cycles)},     {"realtime", to_json(r.rt)}};
  if (r.commands) j["commands"] = to_json(r.goals);  // the command port's
  return j;
}

std::string mc_text(const runtime::McRunResult& r) {
  std::uint64_t samples = 0, sent = 0, refused = r.unrouted.refused_total(), sessions = 0;
  for (const auto& x : r.robots) {
    samples += x.counters.samples;
    sent += x.counters.commands_sent;
    refused += x.link.received.refused_total();
    sessions += x.link.sessions;
  }
  std::string out = cat("MC stopped: ", samples, " samples accepted, ", sent, " commands sent, ",
                        refused, " datagrams refused, ", sessions, " sessions\n");
  for (const auto& x : r.robots)
    if (x.paths) out += cat("  robot ", x.robot_id, ": ", paths_text(x.path_counters));
  return out;
}

nlohmann::json merge_loopback(nlohmann::json rc, const nlohmann::json& mc) {
  rc["mc"] = mc;
  const auto& robot = mc["robots"][0];
  auto& m = rc["metrics"];
  m["uplink"]["delivered"] =
      robot["samples"].get<std::uint64_t>() - robot["stale_samples"].get<std::uint64_t>();
  m["uplink"]["stale"] = robot["stale_samples"];
  m["uplink"]["refused"] = robot["received"]["refused_total"];
  m["downlink"]["sent"] = robot["commands_sent"];
  m["downlink"]["lost"] = robot["injected_losses"];
  m["controller_faults"] =
      m["controller_faults"].get<std::uint64_t>() + robot["nonfinite_outputs"].get<std::uint64_t>();
  return rc;
}

std::size_t merge_law_log(node::RunLog& log, const runtime::McLawLog& law) {
  const auto n = static_cast<std::size_t>(log.n);
  if (law.n != log.n) return 0;
  std::size_t filled = 0, k = 0;
  // both are in time order: walk them together, matching rows by sample time
  for (std::size_t row = 0; row < log.rows(); ++row) {
    while (k < law.t_sample.size() && law.t_sample[k] < log.t[row] - 1e-5) ++k;
    if (k == law.t_sample.size()) break;
    if (std::abs(law.t_sample[k] - log.t[row]) > 1e-5) continue;
    for (std::size_t i = 0; i < n; ++i) {
      log.s[row * n + i] = law.s[k * n + i];
      log.y[row * n + i] = law.y[k * n + i];
    }
    ++filled;
  }
  return filled;
}

void write_law_csv(const std::string& path, const runtime::McLawLog& law) {
  std::ostringstream os;
  os << "t_sample";
  for (const char* name : {"s", "y"})
    for (int i = 1; i <= law.n; ++i) os << "," << name << "_" << i;
  os << "\n" << std::setprecision(17);
  const auto n = static_cast<std::size_t>(law.n);
  for (std::size_t k = 0; k < law.t_sample.size(); ++k) {
    os << law.t_sample[k];
    for (std::size_t i = 0; i < n; ++i) os << "," << law.s[k * n + i];
    for (std::size_t i = 0; i < n; ++i) os << "," << law.y[k * n + i];
    os << "\n";
  }
  write_file(path, os.str());
}

std::size_t merge_law_csv(node::RunLog& log, const std::string& path) {
  std::ifstream f(path);
  if (!f) return 0;
  runtime::McLawLog law;
  law.n = log.n;
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> row;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    if (row.size() != 1 + 2 * static_cast<std::size_t>(law.n))
      throw Error(expected_found(path, cat(1 + 2 * law.n, " columns"), cat(row.size())));
    law.t_sample.push_back(row[0]);
    law.s.insert(law.s.end(), row.begin() + 1, row.begin() + 1 + law.n);
    law.y.insert(law.y.end(), row.begin() + 1 + law.n, row.end());
  }
  return merge_law_log(log, law);
}

std::string robot_dir(const std::string& out, std::uint32_t robot_id, std::size_t robots) {
  return robots == 1 ? out : out + "/robot_" + std::to_string(robot_id);
}

void write_mc_results(const std::string& out, const runtime::McRunResult& r) {
  make_dirs(out);
  write_file(out + "/mc.json", mc_summary(r).dump(2) + "\n");
  for (const auto& robot : r.robots)
    if (!robot.law.t_sample.empty())
      write_law_csv(robot_dir(out, robot.robot_id, r.robots.size()) + "/law.csv", robot.law);
}

std::vector<Metrics> write_rc_results(const std::string& out,
                                      const std::vector<scenario::Scenario>& scenarios,
                                      const runtime::RcRunResult& r) {
  make_dirs(out);
  nlohmann::json fleet = nlohmann::json::array();
  std::vector<Metrics> metrics(r.robots.size());
  for (std::size_t i = 0; i < r.robots.size(); ++i) {
    const runtime::RcRobotResult& robot = r.robots[i];
    const nlohmann::json j = rc_summary(scenarios.at(i), robot, r, metrics[i]);
    const std::string dir = robot_dir(out, robot.robot_id, r.robots.size());
    make_dirs(dir);
    write_file(dir + "/summary.json", j.dump(2) + "\n");
    if (i == 0 && !robot.run.log.t.empty()) write_csv(dir + "/log.csv", robot.run.log);
    fleet.push_back({{"robot_id", robot.robot_id},
                     {"rms_deg", j["metrics"]["rms_deg"]},
                     {"round_trip", j["round_trip"]},
                     {"failure", robot.failure}});
  }
  if (r.robots.size() > 1) write_file(out + "/fleet.json", fleet.dump(2) + "\n");
  return metrics;
}

}  // namespace splitloop::results
