#pragma once
// What the fault tests read from a run: the MC and RC processes they start,
// the safe-state trips and resumes, and the tracking log around them.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "process/realtime_support.hpp"
#include "splitloop/node/run_record.hpp"
#include "splitloop/results/outputs.hpp"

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

/// The RC's log.csv, or an empty log where the run kept none (a fleet
/// logs its first robot only, unless told otherwise).
inline node::RunLog log_of(const std::string& path) {
  return std::filesystem::exists(path) ? results::read_csv(path) : node::RunLog{};
}

/// A safe-state trip and its resume (-1: none), as the RC's summary lists them.
struct Trip {
  double safe = -1, resumed = -1;
  std::string reason;
  double spoiled_from = -1;  // stall_trips: where the stall behind it may have begun
};
inline std::vector<Trip> trips(const nlohmann::json& summary) {
  std::vector<Trip> all;
  for (const auto& ev : summary["safety_events"]) {
    if (ev["event"] == "safe") {
      const double t = ev["t_s"];
      all.push_back({t, -1, ev["reason"].get<std::string>(), t});
    } else if (!all.empty() && all.back().resumed < 0 && ev["event"] == "resumed") {
      all.back().resumed = ev["t_s"];
    }
  }
  return all;
}

/// The longest a loop waited past its period's deadline, from its summary
/// (the RC's summary.json, the MC's mc.json), in ms.
inline double longest_stall_ms(const nlohmann::json& summary) {
  return summary["cycles"]["wakeup_latency"]["max_us"].get<double>() * 1e-3;
}

/// The longest interval between consecutive rows of the RC's log that ends
/// within [from, to]: a loop that did not run skipped those periods.
struct Gap {
  double from = 0;  // the last row before it [s]
  double ms = 0;
};
inline Gap longest_gap(const node::RunLog& log, double from, double to) {
  Gap g;
  for (std::size_t k = 1; k < log.rows(); ++k) {
    const double ms = (log.t[k] - log.t[k - 1]) * 1e3;
    if (log.t[k] >= from && log.t[k] <= to && ms > g.ms) g = {log.t[k - 1], ms};
  }
  return g;
}

/// A kernel without real-time guarantees may not run a loop for tens of
/// milliseconds, and the watchdog then trips, as it must. A process test
/// accepts the trips it did not cause itself (from index `first`) only as
/// that, each checked here: stale commands, resumed within 0.5 s (or the run
/// ended first), and a stall of at least 10 ms that explains it: the RC's log
/// skipping periods within the watchdog's window before the trip, or the
/// MC's loop waking that late (`mc`: its mc.json; null where the test froze
/// the MC itself, whose latency then says nothing). 10 ms, not the whole
/// bound: a stall of the process shows in its loop, a stall of a sender
/// thread or of the other side's socket only as the commands' age. Returns
/// them, to be left out of what the test judges.
inline std::vector<Trip> stall_trips(const std::vector<Trip>& all, std::size_t first,
                                     const node::RunLog& rc_log, const nlohmann::json* mc,
                                     double stale_ms,
                                     const std::vector<std::string>& reasons = {"stale-commands"}) {
  constexpr double kStallMs = 10.0;
  const double end = rc_log.rows() > 0 ? rc_log.t.back() : HUGE_VAL;  // no log: no end known
  std::vector<Trip> later;
  for (std::size_t k = first; k < all.size(); ++k) {
    Trip t = all[k];
    // commands age from the watchdog's window before the trip; a stall of the
    // RC's own loop began at the row before its gap (a row logged as it
    // stalled pairs that period's reference with the state after it)
    const Gap gap = longest_gap(rc_log, t.safe - stale_ms * 1e-3 - 0.01, t.safe);
    const double rc_gap = gap.ms;
    t.spoiled_from = std::min(t.safe - stale_ms * 1e-3 - 0.002, gap.ms > 0 ? gap.from : t.safe);
    const double mc_stall = mc ? longest_stall_ms(*mc) : 0.0;
    const bool ended = t.resumed < 0 && t.safe >= end - 0.5;  // no time left to resume in
    std::cout << "[ noticed  ] a trip the test did not cause at " << t.safe << " s (" << t.reason
              << "), resumed at " << t.resumed << " s" << (ended ? " (the run ended first)" : "")
              << "; the RC's log skipped " << rc_gap << " ms before it";
    if (mc) std::cout << ", the MC's loop woke up to " << mc_stall << " ms late";
    std::cout << "\n";
    EXPECT_NE(std::find(reasons.begin(), reasons.end(), t.reason), reasons.end())
        << t.reason << " at " << t.safe << " s";
    if (ended) t.resumed = end;
    EXPECT_GT(t.resumed, t.safe) << "at " << t.safe << " s";
    EXPECT_LT(t.resumed - t.safe, 0.5) << "at " << t.safe << " s";
    EXPECT_TRUE(rc_gap >= kStallMs || mc_stall >= kStallMs)
        << "a trip at " << t.safe << " s that no stall explains";
    later.push_back(t);
  }
  return later;
}

/// Every trip of a run whose subject is not the watchdog: each a stall's
/// (stall_trips). Asserting "no trip" instead fails whenever the machine
/// stalls, which says nothing of splitloop.
inline std::vector<Trip> machine_trips(const nlohmann::json& rc_summary, const node::RunLog& rc_log,
                                       const nlohmann::json* mc, double stale_ms,
                                       const std::vector<std::string>& reasons = {
                                           "stale-commands"}) {
  return stall_trips(trips(rc_summary), 0, rc_log, mc, stale_ms, reasons);
}

/// A session count that each stall trip may have raised by one: the RC
/// sends HELLO again while safe, and the MC's answer opens a new session
/// unless the old session's commands resumed it first.
inline void expect_sessions(const nlohmann::json& count, std::size_t expected,
                            const std::vector<Trip>& stalls, const std::string& whose) {
  EXPECT_GE(count.get<std::size_t>(), expected) << whose;
  EXPECT_LE(count.get<std::size_t>(), expected + stalls.size())
      << whose << ": more sessions than the stalls explain";
}

/// Whether t falls in a later trip's window: from where its stall may have
/// begun until `settle` seconds after its resume.
inline bool in_trip(const std::vector<Trip>& later, double t, double settle) {
  for (const Trip& e : later)
    if (t >= e.spoiled_from && t <= e.resumed + settle) return true;
  return false;
}

/// The time of the last log row before `t` whose command was fresh (age < ms).
inline double last_fresh_before(const node::RunLog& log, double t, double ms) {
  double last = -1;
  for (std::size_t k = 0; k < log.rows() && log.t[k] < t; ++k)
    if (log.age_ms[k] >= 0 && log.age_ms[k] < ms) last = log.t[k];
  return last;
}

/// The largest tracking error in [from, to], in degrees, outside the windows
/// of `later` trips (each until 1.2 s after its resume).
inline double worst_error_deg(const node::RunLog& log, double from, double to,
                              const std::vector<Trip>& later = {}) {
  double worst = 0;
  for (std::size_t k = 0; k < log.rows(); ++k) {
    if (log.t[k] < from || log.t[k] > to || in_trip(later, log.t[k], 1.2)) continue;
    for (int i = 0; i < log.n; ++i) {
      const std::size_t at = k * static_cast<std::size_t>(log.n) + static_cast<std::size_t>(i);
      worst = std::max(worst, std::abs(log.qd[at] - log.q[at]) * 180.0 / M_PI);
    }
  }
  return worst;
}

/// Each joint's RMS tracking error over the rows from `from` on, in
/// degrees, outside what stalls of the machine spoiled: the windows of
/// `later` trips (each until 1.2 s after its resume), the half second after
/// each gap of 5 ms or more in the RC's log (its loop did not run, and the
/// robot kept the torque of the period before: a real robot's fate too, but
/// the machine's doing, not splitloop's), and the half second after each row
/// whose command is older than `age_stall_ms` (pass the network's worst
/// injected delay plus 10 ms: a command older than the network made it was
/// held up by a stall of the MC or of a sender thread, which the RC's log
/// shows only as that age). The summary's RMS counts it all. Half the rows
/// at least must be judged, or the run says nothing of splitloop.
inline std::vector<double> rms_deg_outside(const node::RunLog& log, double from,
                                           const std::vector<Trip>& later,
                                           double age_stall_ms = HUGE_VAL) {
  std::vector<double> sum(static_cast<std::size_t>(log.n), 0.0);
  std::size_t rows = 0, aged = 0;
  double spoiled_until = -1;
  for (std::size_t k = 0; k < log.rows(); ++k) {
    if (k > 0 && log.t[k] - log.t[k - 1] >= 0.005) spoiled_until = log.t[k] + 0.5;
    if (log.age_ms[k] > age_stall_ms) {
      spoiled_until = log.t[k] + 0.5;
      ++aged;
    }
    if (log.t[k] < from || log.t[k] <= spoiled_until || in_trip(later, log.t[k], 1.2)) continue;
    ++rows;
    for (int i = 0; i < log.n; ++i) {
      const std::size_t at = k * static_cast<std::size_t>(log.n) + static_cast<std::size_t>(i);
      const double e = (log.qd[at] - log.q[at]) * 180.0 / M_PI;
      sum[static_cast<std::size_t>(i)] += e * e;
    }
  }
  for (double& x : sum) x = rows > 1 ? std::sqrt(x / static_cast<double>(rows - 1)) : 0.0;
  std::cout << "[ judged   ] RMS over " << rows << " of " << log.rows()
            << " log rows (the rest a stall's; " << aged << " rows with a command older than "
            << age_stall_ms << " ms)\n";
  EXPECT_GE(2 * rows, log.rows()) << "the machine stalled through most of the run";
  return sum;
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
