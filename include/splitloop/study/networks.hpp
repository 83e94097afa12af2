#pragma once
// `splitloop networks` (docs/networks.md, "The study"): the paper's split
// and central placements on the networks users meet (the shipped profiles),
// with bursts of loss of several lengths on top, under the age watchdog and
// the model guard, over one MC and two replicas, several seeds each; the
// tracking, the trips by reason, the time in the safe state and the applied
// command's p99 age per case, and the paper's two claims restated per
// profile against central on an ideal network.

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "splitloop/study/runner.hpp"

namespace splitloop::study {

struct NetworksOptions {
  std::string scenario = "config/experiments/networks.yaml";
  std::vector<std::string> profiles;  // empty: every profile in config/networks/
  /// Mean burst lengths [ms] laid over each profile (0: the profile as shipped).
  std::vector<double> bursts_ms = {0, 5, 20, 50, 200};
  double burst_share = 0.02;  // the share of the time each path spends in a burst
  int seeds = 3;
  std::uint64_t first_seed = 1;
  std::vector<scenario::Override> set;  // applied to every run first
  BatchOptions batch;
};

/// One configuration on one network.
struct NetworksCase {
  std::string placement;  // split | central
  std::string profile;
  double burst_ms = 0;
  std::string watchdog;  // age | model (central: age; it holds no model term)
  int replicas = 1;
  std::string label() const;  // "split, model guard, 2 replicas"
};

struct NetworksPoint {
  NetworksCase c;
  Vec rms_deg;                                 // mean over seeds, per joint, each in its unit
  std::map<std::string, std::uint64_t> trips;  // by reason, summed over seeds
  double safe_s = 0;                           // mean time in the safe state [s]
  double age_p99_ms = 0;                       // mean over seeds of the applied command's p99 age
  double uplink_lost = 0;  // mean over seeds of the share of samples lost (every path)
  std::size_t failed = 0;  // runs that could not be built or were not finite
};

struct NetworksResult {
  std::vector<dynamics::JointType> types;
  std::vector<NetworksPoint> points;
  Vec ideal_rms_deg;  // central on an ideal network (no delay, no loss): the paper's reference
  std::vector<std::string> profiles;
  std::vector<double> bursts_ms;
  std::map<std::string, double> stale_ms;  // the age watchdog's bound per profile [ms]
  int seeds = 0;
  std::size_t runs = 0;
  double wall_s = 0;
};

/// Builds and runs every case; throws splitloop::Error on bad options or a
/// scenario that does not load (a case that fails to run is counted).
NetworksResult run_networks(const NetworksOptions& options);

/// results.json: the options, the ideal reference, every point.
nlohmann::json networks_json(const NetworksResult& r);
/// report.md: per profile, a table of the cases against burst length, and
/// the paper's two claims restated for it.
std::string networks_report(const NetworksResult& r, const std::string& figures_note);

}  // namespace splitloop::study
