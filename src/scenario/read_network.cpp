// The scenario's network: `network` (each direction's channel) and
// `stream` (docs/scenarios.md).

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "sections.hpp"
#include "splitloop/core/error.hpp"

namespace splitloop::scenario::detail {

namespace {

void read_channel_keys(YamlReader& r, net::ChannelSpec& c) {
  c.base_latency_ms = r.number("base_latency_ms", c.base_latency_ms, between(0, kMaxMs));
  c.t_max_ms = r.number("t_max_ms", c.t_max_ms, between(0, kMaxMs));
  c.distribution = r.option("distribution", c.distribution, net::kDelayDistributionNames);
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

#define SPLITLOOP_CHANNEL_KEYS                                                  \
  "base_latency_ms", "t_max_ms", "distribution", "loss", "reorder_probability", \
      "reorder_extra_ms", "outage_start_ms", "outage_end_ms", "gilbert_elliott"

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
  read_channel_keys(l, sc.stream.link);
  l.finish();
  r.finish();
}

// One spec for both directions, and optional per-direction overrides.
void read_network(YamlReader r, Scenario& sc) {
  r.known({SPLITLOOP_CHANNEL_KEYS, "uplink", "downlink"});
  net::ChannelSpec both;
  read_channel_keys(r, both);
  sc.uplink = sc.downlink = both;
  for (auto [key, spec] : {std::pair{"uplink", &sc.uplink}, std::pair{"downlink", &sc.downlink}}) {
    YamlReader d = r.child(key);
    d.known({SPLITLOOP_CHANNEL_KEYS});
    read_channel_keys(d, *spec);
    d.finish();
  }
  r.finish();
}

}  // namespace splitloop::scenario::detail
