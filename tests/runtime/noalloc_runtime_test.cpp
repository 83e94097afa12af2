// The real-time loops allocate nothing after construction: the RC's and the
// MC's cycles over real sockets (with a session lost and opened again), the
// command ports, timed paths, a hand-over to the standby
// (support/alloc_counter.hpp counts; noalloc_test.cpp: the parts they call).

#include <memory>
#include <thread>
#include <vector>

#include "splitloop/control/controller.hpp"
#include "splitloop/control/velocity_estimator.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/link/commander.hpp"
#include "splitloop/net/auth.hpp"
#include "splitloop/net/channel.hpp"
#include "splitloop/net/udp.hpp"
#include "splitloop/net/wire.hpp"
#include "splitloop/node/nodes.hpp"
#include "splitloop/plant/simulated_robot.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/scenario/system.hpp"
#include "support/alloc_counter.hpp"
#include "support/test_support.hpp"

namespace splitloop {
namespace {

// The real-time loops themselves: an MC thread and an RC in this process,
// over real sockets, with jitter injected and a downlink outage, so that
// the safe state, the new session and the resume all happen while counted.
TEST(NoAllocRuntime, RcAndMcCyclesAllocateNothing) {
  net::crypto_init();
  scenario::Scenario sc =
      scenario::load_scenario(test::source_path("config/experiments/split_sin_30ms.yaml"),
                              {{"duration_s", "2.5"},
                               {"settling_s", "1"},
                               {"network.t_max_ms", "5"},
                               {"network.downlink.outage_start_ms", "800"},
                               {"network.downlink.outage_end_ms", "1100"},
                               {"plant.integrator", "euler"}});
  net::MacKey psk;
  for (std::size_t i = 0; i < psk.bytes.size(); ++i)
    psk.bytes[i] = static_cast<std::uint8_t>(3 * i + 1);
  psk.present = true;

  runtime::McRuntimeConfig mcc;
  mcc.bind = "127.0.0.1:0";
  mcc.robots.push_back(scenario::mc_robot_setup(sc, 1));
  mcc.robots.back().psk = psk;
  runtime::McRuntime mc(mcc);

  runtime::RcRuntimeConfig rcc;
  rcc.robots.push_back(scenario::rc_robot_setup(sc, 1));
  rcc.robots.back().psk = psk;
  rcc.robots.back().mc = mc.local();
  rcc.duration = from_seconds(sc.duration_s);
  runtime::RcRuntime rc(std::move(rcc));

  std::size_t mc_allocs = 0, mc_cycles = 0;
  std::thread mc_thread([&] {
    mc.begin();
    test::AllocCounter c;
    while (mc.cycle()) ++mc_cycles;
    mc_allocs = c.count();
  });
  rc.begin();
  std::size_t rc_allocs = 0, rc_cycles = 0;
  {
    test::AllocCounter c;
    while (rc.cycle()) ++rc_cycles;
    rc_allocs = c.count();
  }
  mc.stop();
  mc_thread.join();
  const runtime::RcRunResult r = rc.finish();
  const runtime::McRunResult m = mc.finish();
  ASSERT_EQ(r.robots.size(), 1u);
  std::cout << "[ measured ] RC " << rc_cycles << " cycles, " << r.robots[0].link.sessions
            << " sessions, " << r.robots[0].link.hellos_sent << " hellos, "
            << r.robots[0].run.safety.trips << " trips, " << r.robots[0].run.safety.resumes
            << " resumes; MC " << mc_cycles << " cycles, " << m.robots[0].counters.commands_sent
            << " commands\n";
  // while safe the RC said HELLO again (the MC's WELCOMEs were lost in the
  // same outage, so it resumed in its first session once commands came back).
  // The outage's trip at least: a scheduling stall beyond the watchdog adds
  // one, and its resume is counted too.
  EXPECT_GE(r.robots[0].link.hellos_sent, 2u);
  EXPECT_GE(r.robots[0].run.safety.trips, 1u);
  EXPECT_EQ(r.robots[0].run.safety.resumes, r.robots[0].run.safety.trips);
  EXPECT_GT(m.robots[0].counters.commands_sent, 1000u);
  EXPECT_EQ(rc_allocs, 0u);
  EXPECT_EQ(mc_allocs, 0u);
}

/// Runs `mc` on a thread of its own and `rc` on this one to their end,
/// counting each loop's allocations; `after_rc` runs once the RC is done,
/// before the MC is stopped. Returns {the RC's, the MC's}.
std::pair<std::size_t, std::size_t> run_counting(runtime::McRuntime& mc, runtime::RcRuntime& rc,
                                                 const std::function<void()>& after_rc) {
  std::size_t mc_allocs = 0, rc_allocs = 0;
  std::thread mc_thread([&] {
    mc.begin();
    test::AllocCounter c;
    while (mc.cycle()) {
    }
    mc_allocs = c.count();
  });
  rc.begin();
  {
    test::AllocCounter c;
    while (rc.cycle()) {
    }
    rc_allocs = c.count();
  }
  after_rc();
  mc.stop();
  mc_thread.join();
  return {rc_allocs, mc_allocs};
}

// Goals on both command ports while the loops run: the RC's for its split
// robot, the MC's for its central one; moves, preemptions, stops, queries,
// refusals (outside the limits, another robot, a replay) from a commander
// thread. Neither loop allocates.
TEST(NoAllocRuntime, GoalsOnTheCommandPortsAllocateNothing) {
  net::crypto_init();
  const std::vector<scenario::Override> o = {{"duration_s", "2.5"},
                                             {"settling_s", "1"},
                                             {"network.t_max_ms", "5"},
                                             {"safety.stale_ms", "200"}};
  const scenario::Scenario split =
      scenario::load_scenario(test::source_path("config/experiments/split_sin_30ms.yaml"), o);
  const scenario::Scenario central =
      scenario::load_scenario(test::source_path("config/experiments/central_step_12ms.yaml"), o);
  ASSERT_EQ(split.timing.mc_period, central.timing.mc_period);
  net::MacKey psk, commander_key;
  psk.bytes.fill(3);
  commander_key.bytes.fill(9);
  psk.present = commander_key.present = true;

  runtime::McRuntimeConfig mcc;
  mcc.bind = "127.0.0.1:0";
  mcc.command = {"127.0.0.1:0", commander_key, 2 * kNsPerS};
  mcc.robots.push_back(scenario::mc_robot_setup(split, 1));
  mcc.robots.push_back(scenario::mc_robot_setup(central, 2));
  for (auto& r : mcc.robots) r.psk = psk;
  mcc.period = split.timing.mc_period;
  runtime::McRuntime mc(mcc);

  runtime::RcRuntimeConfig rcc;
  rcc.robots.push_back(scenario::rc_robot_setup(split, 1));
  rcc.robots.push_back(scenario::rc_robot_setup(central, 2));
  for (auto& r : rcc.robots) {
    r.psk = psk;
    r.mc = mc.local();
  }
  rcc.duration = from_seconds(split.duration_s);
  rcc.period = split.timing.rc_period;
  rcc.command = {"127.0.0.1:0", commander_key, 2 * kNsPerS};
  runtime::RcRuntime rc(std::move(rcc));

  std::atomic<bool> done{false};
  int accepted = 0, refused = 0;
  std::thread commander([&] {
    const auto make = [&](net::Endpoint at, std::uint32_t robot) {
      return link::Commander({at, commander_key, robot, 100 * kNsPerMs, 3});
    };
    link::Commander rc1 = make(rc.command_address(), 1), mc2 = make(mc.command_address(), 2),
                    rc2 = make(rc.command_address(), 2);
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    for (int k = 0; k < 6 && !done.load(); ++k) {
      for (link::Commander* c : {&rc1, &mc2}) {
        try {
          const double x = 0.05 * (k % 3);
          for (const net::GoalStatus& s : {c->move(Vec3(x, -x, x)), c->query(),
                                           c->move(Vec3(50, 0, 0)), k % 2 ? c->stop() : c->query()})
            (s.verdict == net::GoalVerdict::kAccepted ? accepted : refused)++;
          if (rc2.query().verdict == net::GoalVerdict::kUnknownRobot) ++refused;
        } catch (const Error&) {
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(150));
    }
  });
  const auto [rc_allocs, mc_allocs] = run_counting(mc, rc, [&] {
    done = true;
    commander.join();
  });
  const runtime::RcRunResult r = rc.finish();
  const runtime::McRunResult m = mc.finish();
  std::cout << "[ measured ] goals accepted " << accepted << ", refused " << refused << "; RC port "
            << r.goals.goals << " goals, MC port " << m.goals.goals << "\n";
  EXPECT_GT(r.goals.goals, 10u);
  EXPECT_GT(m.goals.goals, 10u);
  EXPECT_GT(accepted, 20);
  EXPECT_GT(refused, 10);
  EXPECT_EQ(rc_allocs, 0u);
  EXPECT_EQ(mc_allocs, 0u);
}

// Timed paths (ROS 2 JointTrajectory, as the DDS bridge posts them) into a
// running split RC from another thread: taken, followed segment by segment,
// replaced mid-motion, one refused (outside the limits). The loop allocates
// nothing.
TEST(NoAllocRuntime, TimedPathsTakenAndFollowedAllocateNothing) {
  net::crypto_init();
  const scenario::Scenario sc = scenario::load_scenario(
      test::source_path("config/experiments/split_sin_30ms.yaml"), {{"duration_s", "3"},
                                                                    {"settling_s", "1"},
                                                                    {"network.t_max_ms", "5"},
                                                                    {"safety.stale_ms", "200"}});
  net::MacKey psk;
  psk.bytes.fill(4);
  psk.present = true;
  runtime::McRuntimeConfig mcc;
  mcc.bind = "127.0.0.1:0";
  mcc.robots.push_back(scenario::mc_robot_setup(sc, 1));
  mcc.robots[0].psk = psk;
  mcc.period = sc.timing.mc_period;
  runtime::McRuntime mc(mcc);
  runtime::RcRuntimeConfig rcc;
  rcc.robots.push_back(scenario::rc_robot_setup(sc, 1));
  rcc.robots[0].psk = psk;
  rcc.robots[0].mc = mc.local();
  rcc.duration = from_seconds(sc.duration_s);
  rcc.period = sc.timing.rc_period;
  runtime::RcRuntime rc(std::move(rcc));
  runtime::PathInbox& inbox = rc.paths(0);

  std::thread planner([&] {
    const auto path = [](double x, double t0) {
      motion::TimedPath p;
      p.reset(3);
      for (int k = 0; k < 4; ++k) {
        motion::TimedPath::Point pt;
        pt.t = t0 + 0.3 * k;
        pt.q = {x + 0.02 * k, -x, 0.5 * x - 0.01 * k};
        (void)p.append(pt);
      }
      motion::fill_velocities(p, Vec3(1, 1, 1));
      return p;
    };
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    for (int k = 0; k < 6; ++k) {
      inbox.post(path(0.04 * (k % 3), 0.4), 0);
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    inbox.post(path(40.0, 0.4), 0);  // outside the limits
  });
  const auto [rc_allocs, mc_allocs] = run_counting(mc, rc, [&] { planner.join(); });
  const runtime::RcRunResult r = rc.finish();
  (void)mc.finish();
  const runtime::PathCounters& pc = r.robots[0].path_counters;
  const auto verdict = [&](net::GoalVerdict v) { return pc.verdicts[static_cast<std::size_t>(v)]; };
  std::cout << "[ measured ] paths followed " << verdict(net::GoalVerdict::kAccepted)
            << ", outside the limits " << verdict(net::GoalVerdict::kOutsideLimits) << "\n";
  EXPECT_TRUE(r.robots[0].paths);
  EXPECT_GE(verdict(net::GoalVerdict::kAccepted), 5u);
  EXPECT_EQ(verdict(net::GoalVerdict::kOutsideLimits), 1u);
  EXPECT_EQ(rc_allocs, 0u);
  EXPECT_EQ(mc_allocs, 0u);
}

// A hand-over to a standby MC: the primary stops answering mid-run and the
// RC opens a session with the standby, in its real-time loop.
TEST(NoAllocRuntime, AHandOverToTheStandbyAllocatesNothing) {
  net::crypto_init();
  const scenario::Scenario sc = scenario::load_scenario(
      test::source_path("config/experiments/split_sin_30ms.yaml"), {{"duration_s", "2"},
                                                                    {"settling_s", "1"},
                                                                    {"network.t_max_ms", "0"},
                                                                    {"plant.integrator", "euler"}});
  net::MacKey psk;
  for (std::size_t i = 0; i < psk.bytes.size(); ++i)
    psk.bytes[i] = static_cast<std::uint8_t>(5 * i + 2);
  psk.present = true;
  std::array<std::unique_ptr<runtime::McRuntime>, 2> mcs;
  for (auto& m : mcs) {
    runtime::McRuntimeConfig c;
    c.bind = "127.0.0.1:0";
    c.robots.push_back(scenario::mc_robot_setup(sc, 1));
    c.robots.back().psk = psk;
    m = std::make_unique<runtime::McRuntime>(c);
  }
  runtime::RcRuntimeConfig rcc;
  rcc.robots.push_back(scenario::rc_robot_setup(sc, 1));
  rcc.robots.back().psk = psk;
  rcc.robots.back().mc = mcs[0]->local();
  rcc.robots.back().standby = mcs[1]->local();
  rcc.duration = from_seconds(sc.duration_s);
  runtime::RcRuntime rc(std::move(rcc));

  std::array<std::size_t, 2> mc_allocs{};
  std::vector<std::thread> threads;
  for (int k = 0; k < 2; ++k)
    threads.emplace_back([&, k] {
      runtime::McRuntime& m = *mcs[static_cast<std::size_t>(k)];
      m.begin();
      test::AllocCounter c;
      while (m.cycle()) {
      }
      mc_allocs[static_cast<std::size_t>(k)] = c.count();
    });
  rc.begin();
  std::size_t rc_allocs = 0;
  {
    test::AllocCounter c;
    for (int k = 0; rc.cycle(); ++k)
      if (k == 1000) mcs[0]->stop();  // the primary goes quiet
    rc_allocs = c.count();
  }
  mcs[1]->stop();
  for (auto& t : threads) t.join();
  const runtime::RcRunResult r = rc.finish();
  ASSERT_EQ(r.robots[0].handovers.size(), 1u);
  EXPECT_TRUE(r.robots[0].handovers[0].to_standby);
  EXPECT_GE(r.robots[0].handovers[0].first_command, 0);
  EXPECT_EQ(r.robots[0].link.sessions, 2u);
  EXPECT_EQ(rc_allocs, 0u);
  EXPECT_EQ(mc_allocs[1], 0u);
}

}  // namespace
}  // namespace splitloop
