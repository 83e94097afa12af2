// monitor::McHealth and RcHealth: each level says what changed since the
// previous report, and comes back to OK once the fault is over.

#include "splitloop/monitor/health.hpp"

#include <gtest/gtest.h>

#include <map>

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
  // the runtime publishes whole counters structs; so does the test
  runtime::McRobotCounters counters;
  node::McCounters node;
  const auto publish = [&] {
    r.robot.publish(counters);
    r.node.publish(node);
  };
  EXPECT_EQ(robot().level, monitor::Health::kStale);  // no session
  counters.session_active = 1;
  publish();
  EXPECT_EQ(robot().level, monitor::Health::kWarn);  // in session, no sample
  counters.samples = 100;
  publish();
  monitor::Health h = robot();
  EXPECT_EQ(h.level, monitor::Health::kOk);
  EXPECT_EQ(h.message, "in session, 100 sample(s) since the last report");
  EXPECT_EQ(h.hardware_id, "host a");
  counters.samples = 200;
  node.law_faults = 2;
  publish();
  h = robot();
  EXPECT_EQ(h.level, monitor::Health::kError);
  EXPECT_EQ(h.message, "2 law fault(s) since the last report");
  counters.samples = 300;
  publish();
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
  runtime::RcRobotCounters counters;
  link::RcLinkCounters link;
  node::SafetyCounters safety;
  const auto publish = [&] {
    r.robot.publish(counters);
    r.link.publish(link);
    r.safety.publish(safety);
  };
  EXPECT_EQ(robot().level, monitor::Health::kStale);  // never in session
  link.sessions = 1;
  counters.samples_sent = 50;
  publish();
  EXPECT_EQ(robot().level, monitor::Health::kOk);
  counters.safe_state = 1;
  safety.trips = 1;
  publish();
  monitor::Health h = robot();
  EXPECT_EQ(h.level, monitor::Health::kError);
  EXPECT_EQ(h.message, "in the safe state");
  counters.safe_state = 0;
  safety.trips = 2;  // left, entered and left again between two reports
  publish();
  h = robot();
  EXPECT_EQ(h.level, monitor::Health::kWarn);
  EXPECT_EQ(h.message, "1 safe-state entry since the last report, resumed");
  counters.handovers_begun = 1;
  publish();
  h = robot();
  EXPECT_EQ(h.level, monitor::Health::kWarn);
  EXPECT_EQ(h.message, "1 hand-over(s) to another MC since the last report");
  EXPECT_EQ(robot().level, monitor::Health::kOk);
  // every counter of the robot's tables is among the values, named as in
  // summary.json (a group's with its prefix)
  std::map<std::string, std::string> values;
  for (const auto& [k, v] : robot().values) values[k] = v;
  EXPECT_EQ(values.at("handovers_begun"), "1");
  EXPECT_EQ(values.at("safety_trips"), "2");
  EXPECT_EQ(values.at("sessions"), "1");
  for (const auto& row : CounterTable<node::RcCounters>::rows)
    EXPECT_TRUE(values.count(std::string(row.name))) << row.name;
  for (const auto& row : CounterTable<node::SafetyCounters>::rows)
    EXPECT_TRUE(values.count("safety_" + std::string(row.name))) << row.name;
}

}  // namespace
}  // namespace splitloop
