// Replicated MCs in virtual time (docs/networks.md, "Replicated MCs"): each
// sample goes to every MC over a path of its own, the RC applies the
// freshest command, and on bursty paths the applied command's age falls; the
// per-replica counters account for every command delivered; what cannot be
// replicated is refused by name.

#include "splitloop/results/outputs.hpp"
#include "splitloop/scenario/system.hpp"
#include "splitloop/study/runner.hpp"
#include "support/test_support.hpp"

namespace splitloop {
namespace {

using Overrides = std::vector<scenario::Override>;

scenario::Scenario bursty(int replicas, const Overrides& extra = {}) {
  Overrides o = {{"replicas", cat(replicas)},
                 {"safety.watchdog", "model"},
                 {"network.gilbert_elliott.p_good_to_bad", "0.005"},  // 50 ms bursts, 20 % of
                 {"network.gilbert_elliott.p_bad_to_good", "0.02"},   // the time, each path
                 {"network.gilbert_elliott.loss_good", "0"},
                 {"network.gilbert_elliott.loss_bad", "1"}};
  o.insert(o.end(), extra.begin(), extra.end());
  return scenario::load_scenario(test::source_path("config/experiments/split_sin_30ms.yaml"), o);
}

TEST(Replicas, TwoIndependentBurstyPathsCutTheAppliedCommandsTailAge) {
  for (const char* placement : {"split", "central"}) {
    SCOPED_TRACE(placement);
    const Overrides p = {{"placement", placement}};
    const auto one = study::run_scenario(bursty(1, p), false);
    const auto two = study::run_scenario(bursty(2, p), false);
    const double p99_one = one.metrics.command_age_ms.p99, p99_two = two.metrics.command_age_ms.p99;
    std::cout << "[ measured ] " << placement << ": p99 age of the applied command " << p99_one
              << " ms over one path, " << p99_two << " ms over two; trips "
              << one.result.safety.trips << " and " << two.result.safety.trips << "\n";
    EXPECT_GE(p99_one, 3 * p99_two);
    if (std::string(placement) == "split") {
      EXPECT_EQ(two.result.safety.trips, 0u);
    }
  }
}

TEST(Replicas, EveryCommandDeliveredIsCountedOnce) {
  // short, and under the age watchdog: the accounting, not the claim above
  const Overrides o = {{"safety.watchdog", "age"}, {"duration_s", "2"}, {"settling_s", "1"}};
  const auto one = study::run_scenario(bursty(1, o), false);
  const auto two = study::run_scenario(bursty(2, o), false);
  // applied (fresher than the held one) or late; a superseded one was applied first
  ASSERT_EQ(two.result.replicas.size(), 2u);
  std::uint64_t applied = 0, late = 0;
  for (const node::ReplicaCounters& c : two.result.replicas) {
    EXPECT_GT(c.applied, 0u);  // both paths served
    EXPECT_LE(c.superseded, c.applied);
    applied += c.applied;
    late += c.late;
  }
  EXPECT_EQ(applied, two.result.downlink.delivered);
  EXPECT_EQ(late, two.result.downlink.stale);
  EXPECT_EQ(two.result.uplink.sent, 2 * one.result.uplink.sent);  // every sample to both
  EXPECT_TRUE(one.result.replicas.empty());
  const nlohmann::json j = results::summary_json(two);
  EXPECT_EQ(j["replicas"].size(), 2u);
  EXPECT_EQ(j["replicas"][1]["applied"], two.result.replicas[1].applied);
}

TEST(Replicas, WhatCannotBeReplicatedIsRefusedByName) {
  EXPECT_THAT(test::error_of([] {
                bursty(2, {{"placement", "local"}});
              }),
              ::testing::HasSubstr("replicas"));
  EXPECT_THAT(test::error_of([] { bursty(9); }), ::testing::HasSubstr("replicas"));
  EXPECT_THAT(test::error_of([] { bursty(0); }), ::testing::HasSubstr("replicas"));
  // a real RC serves one MC (and a cold standby)
  EXPECT_THAT(test::error_of([] {
                (void)scenario::rc_robot_setup(bursty(2, {{"safety.watchdog", "age"}}), 1);
              }),
              ::testing::HasSubstr("replicas"));
}

}  // namespace
}  // namespace splitloop
