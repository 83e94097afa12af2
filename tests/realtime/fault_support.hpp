#pragma once
// What the fault tests read from a run: the MC and RC processes they start,
// the first safe-state trip and resume, and the tracking log around them.

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "realtime/realtime_support.hpp"
#include "splitloop/node/run_record.hpp"

namespace splitloop::test {

/// Starts `splitloop mc --config yaml` and waits until it has written its
/// address file.
inline std::unique_ptr<Child> start_mc(const Scratch& s, const std::string& yaml,
                                       const std::string& log,
                                       const std::string& address = "mc.address") {
  std::filesystem::remove(s.path(address));
  auto mc = std::make_unique<Child>(std::vector<std::string>{kBin, "mc", "--config", s.path(yaml)},
                                    s.path(log));
  EXPECT_TRUE(wait_for_file(s.path(address), 5)) << read_text(s.path(log));
  return mc;
}

inline std::unique_ptr<Child> start_rc(const Scratch& s, const std::string& log) {
  return std::make_unique<Child>(
      std::vector<std::string>{kBin, "rc", "--config", s.path("rc.yaml")}, s.path(log));
}

struct Events {
  double safe = -1, resumed = -1;
  std::string reason;
};
inline Events first_trip(const nlohmann::json& summary) {
  Events e;
  for (const auto& ev : summary["safety_events"]) {
    if (e.safe < 0 && ev["event"] == "safe") {
      e.safe = ev["t_s"];
      e.reason = ev["reason"];
    } else if (e.safe >= 0 && e.resumed < 0 && ev["event"] == "resumed") {
      e.resumed = ev["t_s"];
    }
  }
  return e;
}

/// The time of the last log row before `t` whose command was fresh (age < ms).
inline double last_fresh_before(const node::RunLog& log, double t, double ms) {
  double last = -1;
  for (std::size_t k = 0; k < log.rows() && log.t[k] < t; ++k)
    if (log.age_ms[k] >= 0 && log.age_ms[k] < ms) last = log.t[k];
  return last;
}

inline double worst_error_deg(const node::RunLog& log, double from, double to) {
  double worst = 0;
  for (std::size_t k = 0; k < log.rows(); ++k) {
    if (log.t[k] < from || log.t[k] > to) continue;
    for (int i = 0; i < log.n; ++i) {
      const std::size_t at = k * static_cast<std::size_t>(log.n) + static_cast<std::size_t>(i);
      worst = std::max(worst, std::abs(log.qd[at] - log.q[at]) * 180.0 / M_PI);
    }
  }
  return worst;
}

inline double position_range(const node::RunLog& log, double from, double to) {
  double worst = 0;
  for (int i = 0; i < log.n; ++i) {
    double lo = 1e9, hi = -1e9;
    for (std::size_t k = 0; k < log.rows(); ++k) {
      if (log.t[k] < from || log.t[k] > to) continue;
      lo = std::min(lo, log.q[k * static_cast<std::size_t>(log.n) + static_cast<std::size_t>(i)]);
      hi = std::max(hi, log.q[k * static_cast<std::size_t>(log.n) + static_cast<std::size_t>(i)]);
    }
    worst = std::max(worst, hi - lo);
  }
  return worst;
}

}  // namespace splitloop::test
