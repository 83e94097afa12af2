#pragma once
// A running MC's or RC's live figures (node::McLive, node::RcLive) in the
// Prometheus text exposition format, version 0.0.4: one family per figure,
// labelled by robot; latencies as histograms in seconds. Metric names and
// what each counts: docs/monitoring.md.

#include <string>
#include <vector>

#include "splitloop/node/telemetry.hpp"

namespace splitloop::monitor {

/// The content type of the text this file writes.
inline constexpr const char* kPrometheusContentType = "text/plain; version=0.0.4; charset=utf-8";

std::string prometheus_text(const node::McLive& mc);
/// A sharded MC (node::McServer): every shard's robots, and each shard's
/// loop and unrouted datagrams labelled shard="k".
std::string prometheus_text(const std::vector<const node::McLive*>& shards);
std::string prometheus_text(const node::RcLive& rc);

}  // namespace splitloop::monitor
