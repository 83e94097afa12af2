#include "splitloop/monitor/prometheus.hpp"

#include <cstdio>
#include <functional>
#include <string_view>

#include "splitloop/net/wire.hpp"

namespace splitloop::monitor {
namespace {

/// `key` followed by `value` in double quotes (key ends with '=').
std::string quoted(std::string key, const std::string& value) {
  key += '"';
  key += value;
  key += '"';
  return key;
}

/// One exposition: families in order, each with its HELP and TYPE first.
class Exposition {
 public:
  explicit Exposition(std::string prefix) : prefix_(std::move(prefix)) {}

  using Emit = std::function<void(const std::string& labels, double value)>;
  /// A counter or gauge family; `each(emit)` calls emit once per sample.
  void family(const char* name, const char* type, const char* help,
              const std::function<void(const Emit&)>& each) {
    head(name, type, help);
    each([&](const std::string& labels, double value) { line(name, labels, value); });
  }
  /// A histogram family in seconds; `each(emit)` calls emit per labelled histogram.
  using EmitHistogram =
      std::function<void(const std::string& labels, const node::LiveHistogram& h)>;
  void histogram(const char* name, const char* help,
                 const std::function<void(const EmitHistogram&)>& each) {
    head(name, "histogram", help);
    each([&](const std::string& labels, const node::LiveHistogram& h) {
      const std::string bucket = std::string(name) + "_bucket";
      const std::string sep = labels.empty() ? "" : ",";
      for (std::size_t i = 0; i < node::LiveHistogram::kBounds.size(); ++i)
        line(bucket.c_str(),
             quoted(labels + sep + "le=",
                    number(static_cast<double>(node::LiveHistogram::kBounds[i]) * 1e-9)),
             static_cast<double>(h.below(i)));
      line(bucket.c_str(), labels + sep + "le=\"+Inf\"", static_cast<double>(h.count()));
      line((std::string(name) + "_sum").c_str(), labels, h.sum_seconds());
      line((std::string(name) + "_count").c_str(), labels, static_cast<double>(h.count()));
    });
  }
  std::string take() { return std::move(out_); }

  static std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
  }

 private:
  void head(const char* name, const char* type, const char* help) {
    for (const char* part : {"# HELP ", prefix_.c_str(), name, " ", help, "\n# TYPE ",
                             prefix_.c_str(), name, " ", type, "\n"})
      out_ += part;
  }
  void line(const char* name, const std::string& labels, double value) {
    out_ += prefix_;
    out_ += name;
    if (!labels.empty()) {
      out_ += '{';
      out_ += labels;
      out_ += '}';
    }
    out_ += ' ';
    out_ += number(value);
    out_ += '\n';
  }
  std::string prefix_;
  std::string out_;
};

std::string robot_label(std::uint32_t id) { return quoted("robot=", std::to_string(id)); }

/// Every datagram's fate (one family) and the refusals by reason (another),
/// for each robot and for the process's unrouted ones (robot="none").
template <typename Robots>
void receive_families(Exposition& e, const Robots& robots, const node::LiveReceive& unrouted) {
  const auto each_receive =
      [&](const std::function<void(const std::string&, const node::LiveReceive&)>& f) {
        for (const auto& r : robots) f(robot_label(r.robot_id), r.received);
        f("robot=\"none\"", unrouted);
      };
  e.family("datagrams_received_total", "counter",
           "Datagrams received, by fate (refused: see datagrams_refused_total).",
           [&](const Exposition::Emit& emit) {
             each_receive([&](const std::string& l, const node::LiveReceive& c) {
               std::uint64_t refused = c.truncated.get() + c.unknown_robot.get() +
                                       c.wrong_session.get() + c.wrong_type.get() +
                                       c.replayed.get() + c.too_old.get();
               for (const auto& v : c.refused) refused += v.get();
               emit(l + ",fate=\"accepted\"", static_cast<double>(c.accepted.get()));
               emit(l + ",fate=\"handshake\"", static_cast<double>(c.handshakes.get()));
               emit(l + ",fate=\"late\"", static_cast<double>(c.late.get()));
               emit(l + ",fate=\"refused\"", static_cast<double>(refused));
             });
           });
  e.family("datagrams_refused_total", "counter",
           "Datagrams refused, by reason (the names of docs/wire-protocol.md, Counters).",
           [&](const Exposition::Emit& emit) {
             each_receive([&](const std::string& l, const node::LiveReceive& c) {
               for (int k = 1; k < net::kWireErrorCount; ++k)
                 emit(quoted(l + ",reason=", net::to_string(static_cast<net::WireError>(k))),
                      static_cast<double>(c.refused[static_cast<std::size_t>(k)].get()));
               const std::pair<const char*, const node::LiveValue*> others[] = {
                   {"truncated", &c.truncated},         {"unknown_robot", &c.unknown_robot},
                   {"wrong_session", &c.wrong_session}, {"wrong_type", &c.wrong_type},
                   {"replayed", &c.replayed},           {"too_old", &c.too_old}};
               for (const auto& [name, v] : others)
                 emit(quoted(l + ",reason=", name), static_cast<double>(v->get()));
             });
           });
}

void loop_families(Exposition& e, const node::LiveLoop& loop) {
  const auto one = [](const node::LiveValue& v) {
    return [&v](const Exposition::Emit& emit) { emit("", static_cast<double>(v.get())); };
  };
  e.family("loop_cycles_total", "counter", "Periods the real-time loop ran.", one(loop.cycles));
  e.family("loop_deadline_misses_total", "counter", "Periods that ended after the next deadline.",
           one(loop.overruns));
  e.family("loop_missed_periods_total", "counter", "Deadlines skipped to keep the phase.",
           one(loop.missed_periods));
  e.histogram("loop_wakeup_seconds", "Wake-up latency of the loop: woken - deadline.",
              [&](const Exposition::EmitHistogram& emit) { emit("", loop.wakeup); });
  e.histogram("loop_compute_seconds", "Time the loop's period took: done - woken.",
              [&](const Exposition::EmitHistogram& emit) { emit("", loop.compute); });
}

/// A per-robot counter or gauge family: one LiveValue member of each robot.
template <typename Robot>
struct Family {
  const char* name;
  const char* type;
  const char* help;
  node::LiveValue Robot::*member;
};

/// Everything per robot: the datagrams, `families`, the histogram `latency`.
template <typename Robot, std::size_t N>
void robot_families(Exposition& e, const std::vector<Robot>& robots,
                    const node::LiveReceive& unrouted, const Family<Robot> (&families)[N],
                    const char* latency, const char* latency_help,
                    node::LiveHistogram Robot::*histogram) {
  receive_families(e, robots, unrouted);
  for (const Family<Robot>& f : families)
    e.family(f.name, f.type, f.help, [&](const Exposition::Emit& emit) {
      for (const Robot& r : robots)
        emit(robot_label(r.robot_id), static_cast<double>((r.*f.member).get()));
    });
  e.histogram(latency, latency_help, [&](const Exposition::EmitHistogram& emit) {
    for (const Robot& r : robots) emit(robot_label(r.robot_id), r.*histogram);
  });
}

using Mc = node::McRobotLive;
const Family<Mc> kMcFamilies[] = {
    {"samples_total", "counter", "Samples accepted.", &Mc::samples},
    {"stale_samples_total", "counter", "Samples accepted but older than the newest held.",
     &Mc::stale_samples},
    {"commands_sent_total", "counter", "Commands (model terms, torques) sent.", &Mc::commands_sent},
    {"law_faults_total", "counter", "Samples whose command was not finite.", &Mc::law_faults},
    {"sessions_total", "counter", "Sessions activated.", &Mc::sessions},
    {"sessions_expired_total", "counter",
     "Sessions closed after session_timeout_s without a valid sample.", &Mc::sessions_expired},
    {"session_active", "gauge", "1 while the robot has an active session.", &Mc::session_active},
    {"answers_limited_total", "counter",
     "Handshake answers not sent: the source's budget was spent.", &Mc::answers_limited},
};

using Rc = node::RcRobotLive;
const Family<Rc> kRcFamilies[] = {
    {"samples_sent_total", "counter", "Samples sent to the MC.", &Rc::samples_sent},
    {"hellos_sent_total", "counter", "HELLOs sent.", &Rc::hellos_sent},
    {"sessions_total", "counter", "Sessions opened (WELCOMEs accepted).", &Rc::sessions},
    {"handovers_total", "counter", "Hand-overs to the other MC begun.", &Rc::handovers},
    {"safe_state_entries_total", "counter", "Entries into the safe state.", &Rc::safe_entries},
    {"safe_state_resumes_total", "counter", "Resumes from the safe state.", &Rc::resumes},
    {"safe_state", "gauge", "1 while the robot is in its safe state.", &Rc::safe},
    {"sensor_faults_total", "counter", "Periods whose reading failed, was stale or not finite.",
     &Rc::sensor_faults},
};

}  // namespace

std::string prometheus_text(const node::McLive& mc) {
  Exposition e("splitloop_mc_");
  robot_families(e, mc.robots, mc.unrouted, kMcFamilies, "service_seconds",
                 "A split sample's kernel arrival to its command sent.", &Mc::service);
  loop_families(e, mc.loop);
  return e.take();
}

std::string prometheus_text(const node::RcLive& rc) {
  Exposition e("splitloop_rc_");
  robot_families(e, rc.robots, rc.unrouted, kRcFamilies, "round_trip_seconds",
                 "A sample sent to its command's kernel arrival.", &Rc::round_trip);
  loop_families(e, rc.loop);
  return e.take();
}

}  // namespace splitloop::monitor
