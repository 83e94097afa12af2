#include "splitloop/monitor/health.hpp"

#include <tuple>
#include <type_traits>

#include "splitloop/core/error.hpp"

namespace splitloop::monitor {
namespace {

constexpr std::size_t kOneMs = 6;  // runtime::LiveHistogram::kBounds[6] = 1 ms
static_assert(runtime::LiveHistogram::kBounds[kOneMs] == kNsPerMs);

std::uint64_t over_1ms(const runtime::LiveHistogram& h) { return h.count() - h.below(kOneMs); }

void put(Health& h, const char* key, std::uint64_t v) { h.values.emplace_back(key, cat(v)); }

Health loop_health(const runtime::LiveLoop& loop, std::uint64_t& seen_overruns, std::string name,
                   const std::string& hardware_id) {
  Health h;
  h.name = std::move(name);
  h.hardware_id = hardware_id;
  const std::uint64_t overruns = loop.overruns.get();
  const std::uint64_t missed = overruns - seen_overruns;
  seen_overruns = overruns;
  h.level = missed > 0 ? Health::kWarn : Health::kOk;
  h.message = missed > 0 ? cat(missed, " overrun(s) since the last report") : "on time";
  put(h, "cycles", loop.cycles.get());
  put(h, "overruns", overruns);
  put(h, "missed_periods", loop.missed_periods.get());
  put(h, "wakeups_over_1ms", over_1ms(loop.wakeup));
  put(h, "computes_over_1ms", over_1ms(loop.compute));
  return h;
}

void put_received(Health& h, const runtime::LiveReceive& r) {
  put(h, "datagrams_accepted", r.get(&link::ReceiveCounters::accepted));
  put(h, "datagrams_late", r.get(&link::ReceiveCounters::late));
  put(h, "datagrams_refused", r.refused_total());
}

/// Every counter of the robot's tables (Robot::kGroups), named as in the
/// JSON results: `<name>`, or `<group>_<name>` (safety_trips).
template <typename Robot>
void put_counters(Health& h, const Robot& r) {
  std::apply(
      [&](auto... group) {
        (
            [&] {
              const auto& live = r.*group;
              using S = typename std::remove_cvref_t<decltype(live)>::Struct;
              const auto& rows = CounterTable<S>::rows;
              const std::string prefix =
                  CounterTable<S>::group.empty() ? "" : cat(CounterTable<S>::group, "_");
              for (std::size_t i = 0; i < rows.size(); ++i)
                put(h, (prefix + std::string(rows[i].name)).c_str(), live.get(i));
            }(),
            ...);
      },
      Robot::kGroups);
}

}  // namespace

McHealth::McHealth(std::vector<const runtime::McLive*> shards, std::string ns,
                   std::string hardware_id)
    : shards_(std::move(shards)), ns_(std::move(ns)), hardware_id_(std::move(hardware_id)) {
  std::size_t robots = 0;
  for (const runtime::McLive* s : shards_) robots += s->robots.size();
  loops_.resize(shards_.size());
  robots_.resize(robots);
}

std::vector<Health> McHealth::report() {
  std::vector<Health> out;
  const bool sharded = shards_.size() > 1;
  std::size_t k = 0;
  for (std::size_t s = 0; s < shards_.size(); ++s) {
    const runtime::McLive& mc = *shards_[s];
    std::uint64_t in_session = 0;
    for (const runtime::McRobotLive& r : mc.robots)
      in_session += r.robot.get(&runtime::McRobotCounters::session_active);
    Health h =
        loop_health(mc.loop, loops_[s].overruns,
                    ns_ + "/mc" + (sharded ? "/shard_" + std::to_string(s) : ""), hardware_id_);
    h.message = cat(in_session, " of ", mc.robots.size(), " robot(s) in session; ", h.message);
    put(h, "robots", mc.robots.size());
    put(h, "robots_in_session", in_session);
    put(h, "datagrams_refused_unrouted", mc.unrouted.refused_total());
    out.push_back(std::move(h));
    for (const runtime::McRobotLive& r : mc.robots) {
      Seen& seen = robots_[k++];
      Health rh;
      rh.name = ns_ + "/mc/robot_" + std::to_string(r.robot_id);
      rh.hardware_id = hardware_id_;
      const std::uint64_t samples = r.robot.get(&runtime::McRobotCounters::samples),
                          faults = r.node.get(&node::McCounters::law_faults);
      if (r.robot.get(&runtime::McRobotCounters::session_active) == 0) {
        rh.level = Health::kStale;
        rh.message = "no session";
      } else if (faults > seen.law_faults) {
        rh.level = Health::kError;
        rh.message = cat(faults - seen.law_faults, " law fault(s) since the last report");
      } else if (samples == seen.samples) {
        rh.level = Health::kWarn;
        rh.message = "in session, no sample since the last report";
      } else {
        rh.level = Health::kOk;
        rh.message =
            cat("in session, ", samples - seen.samples, " sample(s) since the last report");
      }
      seen.samples = samples;
      seen.law_faults = faults;
      put_counters(rh, r);
      put_received(rh, r.received);
      put(rh, "service_over_1ms", over_1ms(r.service));
      out.push_back(std::move(rh));
    }
  }
  return out;
}

RcHealth::RcHealth(const runtime::RcLive& rc, std::string ns, std::string hardware_id)
    : rc_(rc),
      ns_(std::move(ns)),
      hardware_id_(std::move(hardware_id)),
      robots_(rc.robots.size()) {}

std::vector<Health> RcHealth::report() {
  std::vector<Health> out;
  out.push_back(loop_health(rc_.loop, loop_.overruns, ns_ + "/rc", hardware_id_));
  put(out.back(), "robots", rc_.robots.size());
  put(out.back(), "datagrams_refused_unrouted", rc_.unrouted.refused_total());
  for (std::size_t i = 0; i < rc_.robots.size(); ++i) {
    const runtime::RcRobotLive& r = rc_.robots[i];
    Seen& seen = robots_[i];
    Health h;
    h.name = ns_ + "/rc/robot_" + std::to_string(r.robot_id);
    h.hardware_id = hardware_id_;
    const std::uint64_t samples = r.robot.get(&runtime::RcRobotCounters::samples_sent),
                        entries = r.safety.get(&node::SafetyCounters::trips),
                        handovers = r.robot.get(&runtime::RcRobotCounters::handovers_begun);
    if (r.robot.get(&runtime::RcRobotCounters::safe_state) != 0) {
      h.level = Health::kError;
      h.message = "in the safe state";
    } else if (entries > seen.safe_entries) {
      h.level = Health::kWarn;
      h.message =
          cat(entries - seen.safe_entries, " safe-state entr",
              entries - seen.safe_entries == 1 ? "y" : "ies", " since the last report, resumed");
    } else if (handovers > seen.handovers) {
      h.level = Health::kWarn;
      h.message =
          cat(handovers - seen.handovers, " hand-over(s) to another MC since the last report");
    } else if (r.link.get(&link::RcLinkCounters::sessions) == 0) {
      h.level = Health::kStale;
      h.message = "no session with an MC yet";
    } else {
      h.level = Health::kOk;
      h.message =
          cat("tracking, ", samples - seen.samples, " sample(s) sent since the last report");
    }
    seen.samples = samples;
    seen.safe_entries = entries;
    seen.handovers = handovers;
    put_counters(h, r);
    put_received(h, r.received);
    put(h, "round_trips_over_1ms", over_1ms(r.round_trip));
    out.push_back(std::move(h));
  }
  return out;
}

}  // namespace splitloop::monitor
