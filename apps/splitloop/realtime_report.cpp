#include "realtime_report.hpp"

#include <iomanip>
#include <iostream>
#include <sstream>

namespace splitloop::app {
namespace {

std::function<void()>& stop_function() {
  static std::function<void()> f;
  return f;
}
std::atomic<bool> g_stop_requested{false};

extern "C" void handle_stop(int) {
  g_stop_requested.store(true);
  // only the runtime's atomic store happens here (async-signal-safe)
  if (stop_function()) stop_function()();
}

std::string vec_text(const Vec& v, int precision = 4) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision);
  for (int i = 0; i < v.size(); ++i) os << (i ? " / " : "") << v[i];
  return os.str();
}

}  // namespace

void on_stop_signal(std::function<void()> stop) {
  stop_function() = std::move(stop);
  std::signal(SIGINT, handle_stop);
  std::signal(SIGTERM, handle_stop);
}

void warn_unauthenticated(const char* who) {
  std::cerr << "\n*** WARNING: the " << who << " runs WITHOUT authentication (key: none).\n"
            << "*** Anyone who can send a datagram to it can command the robot.\n"
            << "*** Lab use only: create a key with `splitloop keygen FILE`.\n\n";
}

nlohmann::json rc_summary(const experiment::Scenario& sc, const node::RcRobotResult& r,
                          const node::RcRunResult& run, experiment::Metrics& metrics) {
  experiment::RunOutcome outcome;
  outcome.scenario = sc;
  outcome.result = r.run;
  metrics = experiment::compute_metrics(r.run, sc.settling_s);
  outcome.metrics = metrics;
  nlohmann::json j = experiment::summary_json(outcome);
  j["mode"] = "real time";
  j["robot_id"] = r.robot_id;
  j["received"] = experiment::to_json(r.received);
  j["unrouted"] = experiment::to_json(run.unrouted);  // the RC process's, shared by its robots
  j["round_trip"] = experiment::to_json(r.round_trip);
  j["samples_sent"] = r.samples_sent;
  j["hellos_sent"] = r.hellos_sent;
  j["sessions"] = r.sessions;
  j["injected_losses"] = r.injected_losses;
  j["send_failures"] = r.send_failures + run.send_failures;
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : r.events)
    events.push_back({{"t_s", to_seconds(e.t)},
                      {"event", e.entered ? "safe" : "resumed"},
                      {"reason", node::to_string(e.reason)}});
  j["safety_events"] = events;
  j["cycles"] = experiment::to_json(run.cycles);
  j["realtime"] = experiment::to_json(run.rt);
  if (!r.failure.empty()) j["failure"] = r.failure;
  return j;
}

std::string rc_text(const experiment::Scenario& sc, const node::RcRobotResult& r,
                    const experiment::Metrics& m) {
  std::ostringstream os;
  os << "robot " << r.robot_id << " (" << node::to_string(sc.placement) << ", "
     << control::to_string(sc.reference.type) << "): ";
  if (!r.failure.empty()) os << "FAILED: " << r.failure << "\n";
  os << "  RMS [deg] " << vec_text(m.rms_deg) << ", after " << sc.settling_s << " s "
     << vec_text(m.rms_settled_deg) << ", max |e| " << vec_text(m.max_abs_deg, 3) << "\n";
  os << "  samples sent " << r.samples_sent << "; commands accepted " << r.received.accepted
     << ", refused " << r.received.refused_total() << ", injected losses " << r.injected_losses
     << "; sessions " << r.sessions << "\n";
  os << "  round trip [us] p50 " << r.round_trip.percentile(0.5) / 1000 << ", p99 "
     << r.round_trip.percentile(0.99) / 1000 << ", max " << r.round_trip.max() / 1000
     << "; age of applied command [ms] p99 " << m.command_age_ms.p99 << "\n";
  os << "  safety: trips " << m.safety.trips << ", resumes " << m.safety.resumes
     << ", periods safe " << m.safety.safe_ticks << ", torque clamped " << m.safety.clamped_ticks
     << "\n";
  for (const auto& e : r.events)
    os << "    t = " << to_seconds(e.t) << " s: " << (e.entered ? "SAFE STATE (" : "resumed (")
       << node::to_string(e.reason) << ")\n";
  return os.str();
}

nlohmann::json mc_summary(const node::McRunResult& r) {
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& x : r.robots)
    robots.push_back({{"robot_id", x.robot_id},
                      {"received", experiment::to_json(x.received)},
                      {"samples", x.samples},
                      {"stale_samples", x.stale_samples},
                      {"commands_sent", x.commands_sent},
                      {"sessions", x.sessions},
                      {"welcomes", x.welcomes},
                      {"rejects", x.rejects},
                      {"handshake_answers_limited", x.welcomes_limited},
                      {"injected_losses", x.injected_losses},
                      {"service_time", experiment::to_json(x.service)}});
  return {{"bound", r.bound.text()},
          {"robots", robots},
          {"unrouted", experiment::to_json(r.unrouted)},
          {"cycles", experiment::to_json(r.cycles)},
          {"realtime", experiment::to_json(r.rt)}};
}

}  // namespace splitloop::app
