#pragma once
// A running MC's or RC's live figures (runtime::McLive, runtime::RcLive) in the
// Prometheus text exposition format, version 0.0.4: one family per figure,
// labelled by robot; latencies as histograms in seconds. Metric names and
// what each counts: docs/monitoring.md.

#include <string>
#include <vector>

#include "splitloop/runtime/telemetry.hpp"

namespace splitloop::monitor {

/// The content type of the text this file writes.
inline constexpr const char* kPrometheusContentType = "text/plain; version=0.0.4; charset=utf-8";

std::string prometheus_text(const runtime::McLive& mc);
/// A sharded MC (runtime::McServer): every shard's robots, and each shard's
/// loop and unrouted datagrams labelled shard="k".
std::string prometheus_text(const std::vector<const runtime::McLive*>& shards);
std::string prometheus_text(const runtime::RcLive& rc);

}  // namespace splitloop::monitor
