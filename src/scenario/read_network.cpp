// The scenario's network: `network` (each direction's channel) and
// `stream` (docs/scenarios.md).

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "sections.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/scenario/paths.hpp"

namespace splitloop::scenario::detail {

namespace {

void read_channel_keys(YamlReader& r, const std::filesystem::path& dir, net::ChannelSpec& c,
                       std::vector<std::string>& notes) {
  c.base_latency_ms = r.number("base_latency_ms", c.base_latency_ms, between(0, kMaxMs));
  c.t_max_ms = r.number("t_max_ms", c.t_max_ms, between(0, kMaxMs));
  c.distribution = r.option("distribution", c.distribution, net::kDelayDistributionNames);
  // netem's model: delay_ms names it; jitter and correlation refine it
  if (r.has("delay_ms")) {
    c.netem = true;
    c.t_max_ms = r.number("t_max_ms", 0.0, between(0, kMaxMs));
  }
  for (const char* k : {"jitter_ms", "correlation"})
    if (r.has(k) && !c.netem)
      throw Error(expected_found(r.where(k), "delay_ms beside it (netem's model)", "none"));
  c.delay_ms = r.number("delay_ms", c.delay_ms, between(0, kMaxMs));
  c.jitter_ms = r.number("jitter_ms", c.jitter_ms, between(0, kMaxMs));
  c.correlation = r.number("correlation", c.correlation, between(0, 1));
  const bool tabled = net::uses_table(c.distribution);
  if (tabled && !c.netem)
    throw Error(expected_found(r.where("distribution"),
                               "uniform or constant (the paper's model, with t_max_ms); normal, "
                               "pareto and paretonormal are netem's, with delay_ms and jitter_ms",
                               std::string(name_of(net::kDelayDistributionNames, c.distribution))));
  if (tabled && (!c.table || c.table->name != std::string(name_of(net::kDelayDistributionNames,
                                                                  c.distribution)))) {
    try {
      c.table = net::load_delay_table(c.distribution);
    } catch (const Error& e) {
      throw Error(cat(r.where("distribution"), ": ", e.what()));
    }
  }
  if (!tabled) c.table = nullptr;
  if (r.has("trace")) {
    const std::string file = resolve_path(r.string("trace", ""), dir);
    try {
      c.trace = net::load_delay_trace(file);
    } catch (const Error& e) {
      throw Error(cat(r.where("trace"), ": ", e.what()));
    }
    notes.push_back(cat(r.where("trace"), ": ", c.trace->summary()));
  }
  c.loss = r.number("loss", c.loss, between(0, 1));
  c.reorder_probability = r.number("reorder_probability", c.reorder_probability, between(0, 1));
  c.reorder_extra_ms = r.number("reorder_extra_ms", c.reorder_extra_ms, between(0, kMaxMs));
  c.outage_start_ms = r.number("outage_start_ms", c.outage_start_ms, between(-1, kMaxMs));
  c.outage_end_ms = r.number("outage_end_ms", c.outage_end_ms, between(-1, kMaxMs));
  YamlReader g = r.child("gilbert_elliott");
  g.known({"enabled", "p_good_to_bad", "p_bad_to_good", "loss_good", "loss_bad"});
  if (r.has("gilbert_elliott")) {
    c.burst.enabled = g.boolean("enabled", true);
    c.burst.p_good_to_bad = g.number("p_good_to_bad", c.burst.p_good_to_bad, between(0, 1));
    c.burst.p_bad_to_good = g.number("p_bad_to_good", c.burst.p_bad_to_good, between(0, 1));
    c.burst.loss_good = g.number("loss_good", c.burst.loss_good, between(0, 1));
    c.burst.loss_bad = g.number("loss_bad", c.burst.loss_bad, between(0, 1));
  }
  g.finish();
}

#define SPLITLOOP_CHANNEL_KEYS                                                                    \
  "base_latency_ms", "t_max_ms", "distribution", "delay_ms", "jitter_ms", "correlation", "trace", \
      "loss", "reorder_probability", "reorder_extra_ms", "outage_start_ms", "outage_end_ms",      \
      "gilbert_elliott"

/// Copies into `into` every key of `from` it does not set, maps merged key by key.
void merge_under(YAML::Node into, const YAML::Node& from) {
  for (const auto& kv : from) {
    const std::string key = kv.first.as<std::string>();
    if (!into[key])
      into[key] = YAML::Clone(kv.second);
    else if (into[key].IsMap() && kv.second.IsMap())
      merge_under(into[key], kv.second);
  }
}

}  // namespace

/// `stream`: the reference sent as setpoints over the commander's link.
void read_stream(YamlReader& top, Scenario& sc) {
  if (!top.has("stream")) return;
  YamlReader r = top.child("stream");
  r.known({"rate_hz", "link"});
  sc.stream.enabled = true;
  sc.stream.rate_hz = r.number("rate_hz", 1000.0, positive(100000.0));
  YamlReader l = r.child("link");
  l.known({SPLITLOOP_CHANNEL_KEYS});
  read_channel_keys(l, folder_of(sc.file), sc.stream.link, sc.notes);
  l.finish();
  r.finish();
}

// One spec for both directions, and optional per-direction overrides.
void read_network(YamlReader r, const std::filesystem::path& dir, Scenario& sc) {
  r.known({SPLITLOOP_CHANNEL_KEYS, "uplink", "downlink", "profile"});
  sc.network_profile = r.string("profile", "");
  net::ChannelSpec both;
  read_channel_keys(r, dir, both, sc.notes);
  sc.uplink = sc.downlink = both;
  for (auto [key, spec] : {std::pair{"uplink", &sc.uplink}, std::pair{"downlink", &sc.downlink}}) {
    YamlReader d = r.child(key);
    d.known({SPLITLOOP_CHANNEL_KEYS});
    read_channel_keys(d, dir, *spec, sc.notes);
    d.finish();
  }
  r.finish();
}

}  // namespace splitloop::scenario::detail

namespace splitloop::scenario {

std::vector<std::string> network_profiles() {
  std::vector<std::string> names;
  std::error_code ec;
  const std::filesystem::path dir = data_path("config/networks");
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace splitloop::scenario

namespace splitloop::scenario::detail {

YAML::Node network_with_profile(const YAML::Node& network, const std::string& where,
                                std::vector<std::string>& warnings) {
  if (!network || !network.IsMap() || !network["profile"]) return network;
  YAML::Node merged = YAML::Clone(network);
  const std::string name = network["profile"].as<std::string>("");
  const std::vector<std::string> known = network_profiles();
  if (std::find(known.begin(), known.end(), name) == known.end()) {
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
    throw Error(expected_found(cat(where, "network.profile"),
                               cat("one of the profiles in config/networks/: ", list),
                               cat("'", name, "'")));
  }
  const std::string file = data_path(cat("config/networks/", name, ".yaml"));
  YAML::Node profile;
  try {
    profile = YAML::LoadFile(file)["network"];
  } catch (const YAML::Exception& e) {
    throw Error(cat(file, ": ", e.what()));
  }
  if (!profile || !profile.IsMap()) throw Error(expected_found(file, "a network: block", "none"));
  // a profile's delay model replaces the paper's: t_max_ms and distribution
  // written beside it would contradict it
  if (profile["delay_ms"] || profile["trace"])
    for (const char* k : {"t_max_ms", "distribution"})
      if (merged[k]) {
        warnings.push_back(cat(where, "network.", k, ": replaced by profile ", name,
                               "'s delay model (", file, ")"));
        merged.remove(k);
      }
  merge_under(merged, profile);
  // the profile's own relative paths (a trace) are the profile's folder's
  if (profile["trace"] && !network["trace"])
    merged["trace"] = resolve_path(profile["trace"].as<std::string>(), folder_of(file));
  return merged;
}

}  // namespace splitloop::scenario::detail
