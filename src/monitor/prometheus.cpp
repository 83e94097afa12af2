#include "splitloop/monitor/prometheus.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>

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
      std::function<void(const std::string& labels, const runtime::LiveHistogram& h)>;
  void histogram(const char* name, const char* help,
                 const std::function<void(const EmitHistogram&)>& each) {
    head(name, "histogram", help);
    each([&](const std::string& labels, const runtime::LiveHistogram& h) {
      const std::string bucket = std::string(name) + "_bucket";
      const std::string sep = labels.empty() ? "" : ",";
      for (std::size_t i = 0; i < runtime::LiveHistogram::kBounds.size(); ++i)
        line(bucket.c_str(),
             quoted(labels + sep + "le=",
                    number(static_cast<double>(runtime::LiveHistogram::kBounds[i]) * 1e-9)),
             static_cast<double>(h.below(i)));
      line(bucket.c_str(), labels + sep + "le=\"+Inf\"", static_cast<double>(h.count()));
      line((std::string(name) + "_sum").c_str(), labels, h.sum_seconds());
      line((std::string(name) + "_count").c_str(), labels, static_cast<double>(h.count()));
    });
  }
  std::string take() { return std::move(out_); }

  static std::string number(double v) {
    char buf[32];
    // counts exactly (a 1 kHz counter passes 1e9 in 12 days), the rest to 9 digits
    if (v == std::floor(v) && std::abs(v) < 9e15)
      std::snprintf(buf, sizeof buf, "%.0f", v);
    else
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

/// The label of shard k among n: "" when there is one.
std::string shard_label(std::size_t k, std::size_t n) {
  return n == 1 ? std::string() : quoted("shard=", std::to_string(k));
}
std::string joined(const std::string& a, const std::string& b) {
  return a.empty() ? b : b.empty() ? a : a + "," + b;
}

/// Every datagram's fate (one family) and the refusals by reason (another),
/// for each robot and each shard's unrouted ones (robot="none").
template <typename Live>
void receive_families(Exposition& e, const std::vector<const Live*>& shards) {
  const auto each_receive =
      [&](const std::function<void(const std::string&, const runtime::LiveReceive&)>& f) {
        for (const Live* s : shards)
          for (const auto& r : s->robots) f(robot_label(r.robot_id), r.received);
        for (std::size_t k = 0; k < shards.size(); ++k)
          f(joined("robot=\"none\"", shard_label(k, shards.size())), shards[k]->unrouted);
      };
  using RowsOf = CounterTable<link::ReceiveCounters>;
  e.family("datagrams_received_total", "counter",
           "Datagrams received, by fate (refused: see datagrams_refused_total).",
           [&](const Exposition::Emit& emit) {
             each_receive([&](const std::string& l, const runtime::LiveReceive& c) {
               for (std::size_t i = 0; i < RowsOf::rows.size(); ++i)
                 if (RowsOf::rows[i].kind != CounterKind::kRefusal)
                   emit(quoted(l + ",fate=", std::string(RowsOf::rows[i].name)),
                        static_cast<double>(c.counters.get(i)));
               emit(l + ",fate=\"refused\"", static_cast<double>(c.refused_total()));
             });
           });
  e.family("datagrams_refused_total", "counter",
           "Datagrams refused, by reason (the names of docs/wire-protocol.md, Counters).",
           [&](const Exposition::Emit& emit) {
             each_receive([&](const std::string& l, const runtime::LiveReceive& c) {
               for (int k = 1; k < net::kWireErrorCount; ++k)
                 emit(quoted(l + ",reason=", net::to_string(static_cast<net::WireError>(k))),
                      static_cast<double>(c.refused[static_cast<std::size_t>(k)].get()));
               for (std::size_t i = 0; i < RowsOf::rows.size(); ++i)
                 if (RowsOf::rows[i].kind == CounterKind::kRefusal)
                   emit(quoted(l + ",reason=", std::string(RowsOf::rows[i].name)),
                        static_cast<double>(c.counters.get(i)));
             });
           });
}

/// Each shard's loop (shard="k" when there are several).
template <typename Live>
void loop_families(Exposition& e, const std::vector<const Live*>& shards) {
  const auto each = [&](runtime::LiveValue runtime::LiveLoop::*member) {
    return [&shards, member](const Exposition::Emit& emit) {
      for (std::size_t k = 0; k < shards.size(); ++k)
        emit(shard_label(k, shards.size()), static_cast<double>((shards[k]->loop.*member).get()));
    };
  };
  const auto each_histogram = [&](runtime::LiveHistogram runtime::LiveLoop::*member) {
    return [&shards, member](const Exposition::EmitHistogram& emit) {
      for (std::size_t k = 0; k < shards.size(); ++k)
        emit(shard_label(k, shards.size()), shards[k]->loop.*member);
    };
  };
  using L = runtime::LiveLoop;
  e.family("loop_cycles_total", "counter", "Periods the real-time loop ran.", each(&L::cycles));
  e.family("loop_deadline_misses_total", "counter", "Periods that ended after the next deadline.",
           each(&L::overruns));
  e.family("loop_missed_periods_total", "counter", "Deadlines skipped to keep the phase.",
           each(&L::missed_periods));
  e.histogram("loop_wakeup_seconds", "Wake-up latency of the loop: woken - deadline.",
              each_histogram(&L::wakeup));
  e.histogram("loop_compute_seconds", "Time the loop's period took: done - woken.",
              each_histogram(&L::compute));
}

/// `safety_trips_total`: a row's family name (its group's prefix, _total for counters).
template <typename S>
std::string family_name(const CounterRow<S>& row) {
  std::string name;
  if (!CounterTable<S>::group.empty()) name = std::string(CounterTable<S>::group) + "_";
  name += row.name;
  if (row.kind != CounterKind::kGauge) name += "_total";
  return name;
}

/// One family per row of each of the robots' counter tables (Robot::kGroups).
template <typename Live, typename Robot>
void counter_families(Exposition& e, const std::vector<const Live*>& shards) {
  std::apply(
      [&](auto... group) {
        (
            [&] {
              using S = typename std::remove_cvref_t<decltype(std::declval<const Robot&>().*
                                                              group)>::Struct;
              const auto& rows = CounterTable<S>::rows;
              for (std::size_t i = 0; i < rows.size(); ++i) {
                const std::string name = family_name(rows[i]);
                const std::string help(rows[i].help);
                e.family(name.c_str(), rows[i].kind == CounterKind::kGauge ? "gauge" : "counter",
                         help.c_str(), [&](const Exposition::Emit& emit) {
                           for (const Live* s : shards)
                             for (const Robot& r : s->robots)
                               emit(robot_label(r.robot_id),
                                    static_cast<double>((r.*group).get(i)));
                         });
              }
            }(),
            ...);
      },
      Robot::kGroups);
}

/// Everything: the datagrams, the counter tables and the histogram `latency`
/// per robot, then each shard's loop.
template <typename Live, typename Robot>
std::string exposition(const char* prefix, const std::vector<const Live*>& shards,
                       const char* latency, const char* latency_help,
                       runtime::LiveHistogram Robot::*histogram) {
  Exposition e(prefix);
  receive_families(e, shards);
  counter_families<Live, Robot>(e, shards);
  e.histogram(latency, latency_help, [&](const Exposition::EmitHistogram& emit) {
    for (const Live* s : shards)
      for (const Robot& r : s->robots) emit(robot_label(r.robot_id), r.*histogram);
  });
  loop_families(e, shards);
  return e.take();
}

using Mc = runtime::McRobotLive;
using Rc = runtime::RcRobotLive;

}  // namespace

std::string prometheus_text(const std::vector<const runtime::McLive*>& shards) {
  return exposition<runtime::McLive, Mc>("splitloop_mc_", shards, "service_seconds",
                                         "A split sample's kernel arrival to its command sent.",
                                         &Mc::service);
}

std::string prometheus_text(const runtime::McLive& mc) {
  return prometheus_text(std::vector<const runtime::McLive*>{&mc});
}

std::string prometheus_text(const runtime::RcLive& rc) {
  return exposition<runtime::RcLive, Rc>(
      "splitloop_rc_", std::vector<const runtime::RcLive*>{&rc}, "round_trip_seconds",
      "A sample sent to its command's kernel arrival.", &Rc::round_trip);
}

}  // namespace splitloop::monitor
