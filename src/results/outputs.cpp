#include "splitloop/results/outputs.hpp"

#include <algorithm>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/units.hpp"
#include "splitloop/scenario/paths.hpp"

namespace splitloop::results {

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
                      {"finite", m.finite}};
  put_counters(j, m.rc);
  put_counters(j, m.safety);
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
  nlohmann::json j = counters_json(c);
  j["received"] = to_json(c.received);
  return j;
}

nlohmann::json to_json(const runtime::PathCounters& c) {
  nlohmann::json verdicts = nlohmann::json::object();
  for (int i = 0; i < net::kGoalVerdictCount; ++i) {
    const auto v = static_cast<net::GoalVerdict>(i);
    verdicts[std::string(name_of(net::kGoalVerdictNames, v))] =
        c.verdicts[static_cast<std::size_t>(i)];
  }
  nlohmann::json j = counters_json(c);
  j["followed"] = c.verdicts[static_cast<std::size_t>(net::GoalVerdict::kAccepted)];
  j["verdicts"] = verdicts;
  return j;
}

nlohmann::json to_json(const link::ReceiveCounters& c) {
  nlohmann::json refused = nlohmann::json::object();
  for (int i = 1; i < net::kWireErrorCount; ++i)
    refused[net::to_string(static_cast<net::WireError>(i))] =
        c.refused[static_cast<std::size_t>(i)];
  nlohmann::json j = counters_json(c);
  j["refused"] = refused;
  j["total"] = c.total();
  j["refused_total"] = c.refused_total();
  return j;
}

nlohmann::json to_json(const node::SafetyCounters& s) { return counters_json(s); }

namespace {

/// The unit of an entry's value: a command's age, a held term's load over
/// its budget, or the joint's position, speed or tracking error in its own unit.
std::string trip_unit(const node::RunRecord& r, const node::SafetyEvent& e) {
  const bool prismatic =
      e.joint >= 0 && static_cast<std::size_t>(e.joint) < r.log.types.size() &&
      r.log.types[static_cast<std::size_t>(e.joint)] == dynamics::JointType::kPrismatic;
  switch (e.reason) {
    case node::SafeReason::kStale:
      return "ms";
    case node::SafeReason::kModel:
      return "of the budget";
    case node::SafeReason::kPosition:
    case node::SafeReason::kTracking:
      return prismatic ? "m" : "rad";
    case node::SafeReason::kVelocity:
      return prismatic ? "m/s" : "rad/s";
    default:
      return "";
  }
}

bool has_value(const node::RunRecord& r, const node::SafetyEvent& e) {
  return e.entered && std::isfinite(e.value) && !trip_unit(r, e).empty();
}

/// ": joint 2 at 0.61 rad", ": the command 51 ms old": which joint tripped,
/// and by how much.
std::string detail(const node::RunRecord& r, const node::SafetyEvent& e) {
  if (!e.entered) return "";
  char value[32] = "";
  if (has_value(r, e)) std::snprintf(value, sizeof value, "%.4g", e.value);
  if (e.reason == node::SafeReason::kStale)
    return value[0] ? cat(", the command ", value, " ms old") : "";
  std::string out;
  if (e.joint >= 0) out = cat("joint ", e.joint + 1);
  if (value[0]) out += cat(out.empty() ? "" : " at ", value, " ", trip_unit(r, e));
  return out.empty() ? out : cat(": ", out);
}

}  // namespace

nlohmann::json safety_events_json(const node::RunRecord& r) {
  nlohmann::json events = nlohmann::json::array();
  for (const node::SafetyEvent& e : r.events) {
    nlohmann::json j = {{"t_s", to_seconds(e.t)},
                        {"event", e.entered ? "safe" : "resumed"},
                        {"reason", node::to_string(e.reason)}};
    if (e.entered && e.joint >= 0) j["joint"] = e.joint + 1;
    if (has_value(r, e)) {
      j["value"] = e.value;
      j["unit"] = trip_unit(r, e);
    }
    events.push_back(j);
  }
  return events;
}

namespace {

/// Why the guard tripped, in words.
std::string trip_cause(node::SafeReason r, const node::SafetyConfig& s) {
  using node::SafeReason;
  const auto ms = [](TimeNs t) { return cat(static_cast<double>(t) * 1e-6, " ms"); };
  switch (r) {
    case node::SafeReason::kStale:
      return s.watchdog == node::Watchdog::kModel
                 ? cat("no command younger than ", ms(s.stale_max), " (the hard age limit)")
                 : cat("no fresh command for ", ms(s.stale_after), " (the watchdog)");
    case node::SafeReason::kSensor:
      return cat("no good sensor reading for ", ms(s.sensor_stale_after));
    case node::SafeReason::kVelocity:
      return "a joint velocity beyond its limit (latched)";
    case node::SafeReason::kPosition:
      return "a joint beyond its position limit (latched)";
    case node::SafeReason::kNotFinite:
      return "the controller gave a NaN or Inf torque (latched)";
    case node::SafeReason::kModel:
      return "the held model term beyond the bound the gains cover (the model guard)";
    case node::SafeReason::kTracking:
      return "a tracking error beyond safety.max_error (latched)";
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
         << trip_cause(e.reason, s) << detail(r, e) << "\n";
    else if (e.entered)
      os << indent << "  t = " << to_seconds(e.t) << " s: SAFE STATE (" << name
         << "): " << trip_cause(e.reason, s) << detail(r, e) << "; "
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
          {"seed", s.seed},
          {"replicas", s.replicas}};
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
  if (!run.result.replicas.empty()) {
    nlohmann::json replicas = nlohmann::json::array();
    for (const node::ReplicaCounters& c : run.result.replicas)
      replicas.push_back({{"applied", c.applied}, {"superseded", c.superseded}, {"late", c.late}});
    j["replicas"] = replicas;
  }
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
