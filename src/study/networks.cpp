#include "splitloop/study/networks.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/units.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/scenario_yaml.hpp"
#include "splitloop/study/sweep.hpp"

namespace splitloop::study {
namespace {

/// The cases of one profile and burst length, in the report's column order.
std::vector<NetworksCase> cases_on(const std::string& profile, double burst_ms) {
  std::vector<NetworksCase> out;
  for (const char* watchdog : {"age", "model"})
    for (int replicas : {1, 2}) out.push_back({"split", profile, burst_ms, watchdog, replicas});
  for (int replicas : {1, 2}) out.push_back({"central", profile, burst_ms, "age", replicas});
  return out;
}

/// Gilbert-Elliott bursts of mean length `ms` (one datagram per period),
/// `share` of the time: p_bad_to_good = 1 / length, p_good_to_bad from the
/// chain's stationary share.
std::vector<scenario::Override> burst_keys(double ms, double share, double period_ms) {
  if (ms <= 0) return {};
  const double p_bg = std::min(1.0, period_ms / ms);
  const double p_gb = p_bg * share / (1.0 - share);
  return {{"network.gilbert_elliott.p_good_to_bad", cat(p_gb)},
          {"network.gilbert_elliott.p_bad_to_good", cat(p_bg)},
          {"network.gilbert_elliott.loss_good", "0"},
          {"network.gilbert_elliott.loss_bad", "1"}};
}

void check(const NetworksOptions& o, const std::vector<std::string>& known) {
  if (o.seeds < 1 || o.seeds > 1000)
    throw Error(expected_found("--seeds", "1 to 1000", cat(o.seeds)));
  if (!(o.burst_share > 0 && o.burst_share < 0.5))
    throw Error(expected_found("--burst-share", "in (0, 0.5)", cat(o.burst_share)));
  for (double b : o.bursts_ms)
    if (!(b >= 0 && b <= 10000))
      throw Error(expected_found("--bursts", "mean lengths in [0, 10000] ms (0: none)", cat(b)));
  for (const std::string& p : o.profiles)
    if (std::find(known.begin(), known.end(), p) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw Error(expected_found("--profiles", cat("names from config/networks/: ", list),
                                 cat("'", p, "'")));
    }
}

std::string fixed(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

}  // namespace

std::string NetworksCase::label() const {
  std::string s = placement;
  if (placement == "split") s += watchdog == "model" ? ", model guard" : ", age watchdog";
  return s + (replicas > 1 ? cat(", ", replicas, " replicas") : std::string());
}

NetworksResult run_networks(const NetworksOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<std::string> known = scenario::network_profiles();
  check(o, known);
  NetworksResult r;
  r.profiles = o.profiles.empty() ? known : o.profiles;
  r.bursts_ms = o.bursts_ms;
  r.seeds = o.seeds;
  const YAML::Node base = scenario::load_yaml(o.scenario);
  const auto load = [&](std::vector<scenario::Override> sets, std::uint64_t seed) {
    std::vector<scenario::Override> all = o.set;
    all.insert(all.end(), sets.begin(), sets.end());
    all.emplace_back("seed", cat(seed));
    return scenario::parse_scenario(YAML::Clone(base), o.scenario, all);
  };
  // The model guard's bound depends on the arm, the box, the reference and
  // the gains, not on the network: computed once per seed (its plant), and
  // given to every model-guarded case of that seed.
  std::map<std::uint64_t, control::HeldTermBound> bounds;
  std::vector<scenario::Scenario> scenarios;
  std::vector<NetworksCase> cases;
  for (int s = 0; s < o.seeds; ++s) {  // the reference: central on an ideal network
    scenarios.push_back(load({{"placement", "central"}}, o.first_seed + s));
    const std::uint64_t seed = o.first_seed + static_cast<std::uint64_t>(s);
    scenario::Scenario guarded = load({{"safety.watchdog", "model"}, {"placement", "split"}}, seed);
    bounds[seed] = guarded.safety.held_term;
  }
  // the age watchdog as a user sizes it for the network: 50 ms (the paper's),
  // or the profile's worst round trip and two periods, plus 10 ms, where that
  // is longer (a session's first command must be able to arrive in time)
  std::map<std::string, double> period_ms;
  for (const std::string& profile : r.profiles) {
    const scenario::Scenario probe = load({{"network.profile", profile}}, o.first_seed);
    const double round_trip = net::worst_delay_ms(probe.uplink) +
                              net::worst_delay_ms(probe.downlink) +
                              2 * to_seconds(probe.timing.rc_period) * 1e3;
    r.stale_ms[profile] = std::max(50.0, std::ceil(round_trip + 10.0));
    // one datagram per control period each way: a burst's length in datagrams
    period_ms[profile] = to_seconds(probe.timing.rc_period) * 1e3;
  }
  for (const std::string& profile : r.profiles)
    for (double burst : o.bursts_ms)
      for (const NetworksCase& c : cases_on(profile, burst)) {
        cases.push_back(c);
        for (int s = 0; s < o.seeds; ++s) {
          const std::uint64_t seed = o.first_seed + static_cast<std::uint64_t>(s);
          std::vector<scenario::Override> sets = {{"placement", c.placement},
                                                  {"network.profile", profile},
                                                  {"replicas", cat(c.replicas)},
                                                  {"safety.stale_ms", cat(r.stale_ms[profile])}};
          for (auto& k : burst_keys(burst, o.burst_share, period_ms[profile])) sets.push_back(k);
          scenario::Scenario sc = load(sets, seed);
          if (c.watchdog == "model") {
            sc.safety.watchdog = node::Watchdog::kModel;
            sc.safety.held_term = bounds[seed];
          }
          scenarios.push_back(std::move(sc));
        }
      }
  if (!scenarios.empty()) r.types = dynamics::joint_types(*scenarios.front().model);
  const std::vector<results::RunOutcome> runs = run_batch(scenarios, o.batch);
  r.runs = runs.size();
  const auto seeds = static_cast<std::size_t>(o.seeds);
  const std::vector<results::RunOutcome> ideal(runs.begin(), runs.begin() + o.seeds);
  r.ideal_rms_deg = mean_of(ideal, &results::Metrics::rms_deg);
  for (std::size_t k = 0; k < cases.size(); ++k) {
    NetworksPoint p;
    p.c = cases[k];
    const auto first = runs.begin() + static_cast<std::ptrdiff_t>(seeds * (k + 1));
    const std::vector<results::RunOutcome> mine(first, first + o.seeds);
    p.rms_deg = mean_of(mine, &results::Metrics::rms_deg);
    for (const results::RunOutcome& run : mine) {
      if (!run.error.empty() || !all_finite(run.metrics.rms_deg)) {
        ++p.failed;
        continue;
      }
      for (const node::SafetyEvent& e : run.result.events)
        if (e.entered) ++p.trips[node::to_string(e.reason)];
      p.safe_s += static_cast<double>(run.result.safety.safe_ticks) *
                  to_seconds(run.scenario.active_timing().rc_period) / o.seeds;
      p.age_p99_ms += run.metrics.command_age_ms.p99 / o.seeds;
      const node::LinkStats& up = run.result.uplink;
      if (up.sent > 0)
        p.uplink_lost += static_cast<double>(up.lost) / static_cast<double>(up.sent) / o.seeds;
    }
    r.points.push_back(std::move(p));
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

nlohmann::json networks_json(const NetworksResult& r) {
  const auto list = [](const Vec& v) {
    nlohmann::json j = nlohmann::json::array();
    for (int i = 0; i < v.size(); ++i) j.push_back(v[i]);
    return j;
  };
  nlohmann::json points = nlohmann::json::array();
  for (const NetworksPoint& p : r.points) {
    std::uint64_t trips = 0;
    for (const auto& [reason, count] : p.trips) trips += count;
    points.push_back({{"placement", p.c.placement},
                      {"profile", p.c.profile},
                      {"burst_ms", p.c.burst_ms},
                      {"watchdog", p.c.watchdog},
                      {"replicas", p.c.replicas},
                      {"label", p.c.label()},
                      {"rms_deg", list(p.rms_deg)},
                      {"trips", trips},
                      {"trips_by_reason", p.trips},
                      {"safe_s", p.safe_s},
                      {"command_age_p99_ms", p.age_p99_ms},
                      {"uplink_lost_share", p.uplink_lost},
                      {"failed", p.failed}});
  }
  return {{"profiles", r.profiles},
          {"bursts_ms", r.bursts_ms},
          {"stale_ms", r.stale_ms},
          {"seeds", r.seeds},
          {"runs", r.runs},
          {"wall_s", r.wall_s},
          {"ideal_central_rms_deg", list(r.ideal_rms_deg)},
          {"points", points}};
}

std::string networks_report(const NetworksResult& r, const std::string& figures_note) {
  std::ostringstream md;
  const int n = static_cast<int>(r.ideal_rms_deg.size());
  const auto worst = [&](const Vec& v) { return v.size() ? v.maxCoeff() : NAN; };
  const auto find = [&](const std::string& profile, double burst, const NetworksCase& c) {
    for (const NetworksPoint& p : r.points)
      if (p.c.profile == profile && p.c.burst_ms == burst && p.c.label() == c.label()) return &p;
    return static_cast<const NetworksPoint*>(nullptr);
  };
  const auto trips_of = [](const NetworksPoint& p) {
    std::uint64_t t = 0;
    for (const auto& [reason, count] : p.trips) t += count;
    return t;
  };
  md << "# Networks as users meet them\n\n"
     << "The paper's split sinusoid (`splitloop networks`, " << r.seeds << " seeds per case, "
     << r.runs << " runs in " << fixed(r.wall_s, 1) << " s) on each shipped network profile, "
     << "with bursts of loss of a mean length laid over it (own: the profile as shipped). "
     << "Each cell: the worst joint's RMS error [deg or mm] (mean over seeds), the trips in all "
     << "seeds, and the applied command's p99 age [ms]. Central on an ideal network, the "
     << "paper's reference: RMS ";
  for (int i = 0; i < n; ++i) md << (i ? " / " : "") << fixed(r.ideal_rms_deg[i], 4);
  md << ".\n\n";
  for (const std::string& profile : r.profiles) {
    md << "## " << profile << "\n\nThe age watchdog at " << fixed(r.stale_ms.at(profile), 0)
       << " ms (the paper's 50, or the profile's worst round trip, two periods and 10 ms, where "
          "longer).\n\n"
       << "| burst |";
    const std::vector<NetworksCase> columns = cases_on(profile, 0);
    for (const NetworksCase& c : columns) md << " " << c.label() << " |";
    md << "\n| --- |";
    for (std::size_t k = 0; k < columns.size(); ++k) md << " --- |";
    md << "\n";
    for (double burst : r.bursts_ms) {
      md << "| " << (burst > 0 ? cat(fixed(burst, 0), " ms") : std::string("own")) << " |";
      for (NetworksCase c : columns) {
        c.burst_ms = burst;
        const NetworksPoint* p = find(profile, burst, c);
        if (!p) {
          md << " - |";
          continue;
        }
        md << " " << fixed(worst(p->rms_deg), 4) << ", " << trips_of(*p) << " trips, "
           << fixed(p->age_p99_ms, 0) << " ms"
           << (p->failed ? cat(" (", p->failed, " failed)") : "") << " |";
      }
      md << "\n";
    }
    // the paper's two claims on this profile as shipped
    md << "\nThe paper's claims on " << profile << " as shipped:\n\n";
    for (const char* watchdog : {"age", "model"}) {
      const NetworksPoint* split =
          find(profile, r.bursts_ms.front(), {"split", profile, 0, watchdog, 1});
      const NetworksPoint* central =
          find(profile, r.bursts_ms.front(), {"central", profile, 0, "age", 1});
      if (!split || !central || r.bursts_ms.front() != 0) continue;
      double ratio = 0;
      for (int i = 0; i < n; ++i) ratio = std::max(ratio, split->rms_deg[i] / r.ideal_rms_deg[i]);
      bool worse = trips_of(*central) > trips_of(*split);
      for (int i = 0; i < n && !worse; ++i) worse = central->rms_deg[i] > split->rms_deg[i];
      md << "- with the " << (std::string(watchdog) == "model" ? "model guard" : "age watchdog")
         << ": split within 1.5x of central on an ideal network: "
         << (ratio <= 1.5 ? "holds" : "does not hold") << " (worst joint " << fixed(ratio, 2)
         << "x, " << trips_of(*split) << " trips); central on the profile worse than split: "
         << (worse ? "holds" : "does not hold") << "\n";
    }
    md << "\n";
  }
  md << "## Figures\n\n" << figures_note << "\n";
  return md.str();
}

}  // namespace splitloop::study
