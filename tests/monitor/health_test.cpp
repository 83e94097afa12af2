// monitor::McHealth and RcHealth: each level says what changed since the
// previous report, and comes back to OK once the fault is over.

#include "splitloop/monitor/health.hpp"

#include <gtest/gtest.h>

#include "splitloop/core/error.hpp"

namespace splitloop {
namespace {

const monitor::Health& named(const std::vector<monitor::Health>& r, const std::string& name) {
  for (const monitor::Health& h : r)
    if (h.name == name) return h;
  throw Error("no status " + name);
}

TEST(Health, McRobotLevelsFollowSessionSamplesAndLawFaults) {
  runtime::McLive mc(1);
  runtime::McRobotLive& r = mc.robots[0];
  r.robot_id = 7;
  monitor::McHealth health({&mc}, "cell", "host a");
  const auto robot = [&] { return named(health.report(), "cell/mc/robot_7"); };
  EXPECT_EQ(robot().level, monitor::Health::kStale);  // no session
  r.session_active.set(1);
  EXPECT_EQ(robot().level, monitor::Health::kWarn);  // in session, no sample
  r.samples.set(100);
  monitor::Health h = robot();
  EXPECT_EQ(h.level, monitor::Health::kOk);
  EXPECT_EQ(h.message, "in session, 100 sample(s) since the last report");
  EXPECT_EQ(h.hardware_id, "host a");
  r.samples.set(200);
  r.law_faults.set(2);
  h = robot();
  EXPECT_EQ(h.level, monitor::Health::kError);
  EXPECT_EQ(h.message, "2 law fault(s) since the last report");
  r.samples.set(300);
  EXPECT_EQ(robot().level, monitor::Health::kOk);  // over: back to OK
}

TEST(Health, LoopWarnsOnOverrunsSinceTheLastReportOnly) {
  runtime::McLive a(1), b(0);
  a.robots[0].robot_id = 1;
  monitor::McHealth health({&a, &b}, "x", "h");
  auto report = health.report();
  ASSERT_EQ(report.size(), 3u);  // two shards, one robot
  EXPECT_EQ(named(report, "x/mc/shard_0").level, monitor::Health::kOk);
  EXPECT_EQ(named(report, "x/mc/shard_0").message, "0 of 1 robot(s) in session; on time");
  a.loop.overruns.set(3);
  report = health.report();
  EXPECT_EQ(named(report, "x/mc/shard_0").level, monitor::Health::kWarn);
  EXPECT_EQ(named(report, "x/mc/shard_0").message,
            "0 of 1 robot(s) in session; 3 overrun(s) since the last report");
  EXPECT_EQ(named(report, "x/mc/shard_1").level, monitor::Health::kOk);
  EXPECT_EQ(named(health.report(), "x/mc/shard_0").level, monitor::Health::kOk);
  // one shard: no shard suffix
  monitor::McHealth single({&a}, "x", "h");
  EXPECT_NO_THROW(named(single.report(), "x/mc"));
}

TEST(Health, RcRobotLevelsFollowSafeStateHandOversAndSessions) {
  runtime::RcLive rc(1);
  runtime::RcRobotLive& r = rc.robots[0];
  r.robot_id = 2;
  monitor::RcHealth health(rc, "cell", "host rc");
  const auto robot = [&] { return named(health.report(), "cell/rc/robot_2"); };
  EXPECT_EQ(robot().level, monitor::Health::kStale);  // never in session
  r.sessions.set(1);
  r.samples_sent.set(50);
  EXPECT_EQ(robot().level, monitor::Health::kOk);
  r.safe.set(1);
  r.safe_entries.set(1);
  monitor::Health h = robot();
  EXPECT_EQ(h.level, monitor::Health::kError);
  EXPECT_EQ(h.message, "in the safe state");
  r.safe.set(0);
  r.safe_entries.set(2);  // left, entered and left again between two reports
  h = robot();
  EXPECT_EQ(h.level, monitor::Health::kWarn);
  EXPECT_EQ(h.message, "1 safe-state entry since the last report, resumed");
  r.handovers.set(1);
  h = robot();
  EXPECT_EQ(h.level, monitor::Health::kWarn);
  EXPECT_EQ(h.message, "1 hand-over(s) to another MC since the last report");
  EXPECT_EQ(robot().level, monitor::Health::kOk);
  bool found = false;
  for (const auto& [k, v] : robot().values)
    if (k == "handovers") found = v == "1";
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace splitloop
