// The real system on loopback, as real processes over real sockets: the
// paper's split sinusoid under 30 ms of jitter tracks within 1.5x of the same
// scenario in virtual time; the MC killed mid-run puts the RC in its safe
// state within the bound and a restarted MC brings it back; a run without a
// key is loudly warned. (The handshake's rules: protocol_test.cpp.)

#include <algorithm>
#include <memory>
#include <vector>

#include "process/fault_support.hpp"
#include "splitloop/net/wire.hpp"
#include "splitloop/results/outputs.hpp"

namespace splitloop {
namespace {

using test::kBin;
using ::testing::HasSubstr;

// split_sin_30ms.yaml delays each datagram by at most 30 ms each way, and a
// command's age counts from the state it answers (both ways): one older than
// that by 10 ms more was held up by the machine (rms_deg_outside)
constexpr double kAgeStallMs = 2 * 30.0 + 10.0;

TEST(Loopback, SplitSin30msWithinOneAndAHalfOfVirtualTime) {
  test::Scratch s("loopback");
  const std::string scenario = test::scenario_file("split_sin_30ms.yaml");
  const std::string set = " --set " + test::kWideWatchdog;
  const auto lb =
      test::run(kBin + " loopback " + scenario + set + test::rt_flag() + " --out " + s.path("lb"));
  ASSERT_EQ(lb.exit_code, 0) << lb.out;
  const auto virt =
      test::run(kBin + " run " + scenario + set + " --no-csv --out " + s.path("virtual"));
  ASSERT_EQ(virt.exit_code, 0) << virt.out;
  const auto real = test::read_json(s.path("lb/summary.json"));
  const auto sim = test::read_json(s.path("virtual/summary.json"));
  ASSERT_TRUE(real.contains("metrics")) << lb.out;
  // the same form as `splitloop run`
  for (const char* key : {"reference", "placement", "t_max_ms", "seed"})
    EXPECT_EQ(real[key], sim[key]) << key;
  EXPECT_GT(real["metrics"]["uplink"]["stale"].get<int>(), 0);  // the jitter was injected for real
  if (test::kSanitized) {
    // what must hold at any speed: every trip is the watchdog's and is
    // resumed from, and the only datagrams refused are the old session's
    // late commands (3-10x slower, the loops overrun and the MC may stall
    // past the watchdog: tracking as well as virtual time is the release
    // build's property)
    const auto& events = real["safety_events"];
    int trips = 0, resumes = 0;
    for (const auto& e : events) {
      if (e["event"] == "safe") {
        ++trips;
        EXPECT_EQ(e["reason"], "stale-commands") << events.dump();
      } else {
        ++resumes;
      }
    }
    EXPECT_EQ(trips, real["metrics"]["safety"]["trips"].get<int>());
    EXPECT_EQ(resumes, trips) << events.dump();
    EXPECT_EQ(real["received"]["refused_total"], real["received"]["wrong_session"]);
    return;
  }
  // every trip a stall's; the tracking outside what they spoiled
  const node::RunLog log = results::read_csv(s.path("lb/log.csv"));
  const nlohmann::json mc = test::read_json(s.path("lb/mc/mc.json"));
  const std::vector<test::Trip> stalls =
      test::machine_trips(real, log, mc.is_null() ? nullptr : &mc, test::kWideStaleMs);
  const std::vector<double> rms = test::rms_deg_outside(log, 0.0, stalls, kAgeStallMs);
  for (int j = 0; j < 3; ++j) {
    const double r = rms[static_cast<std::size_t>(j)], v = sim["metrics"]["rms_deg"][j];
    std::cout << "[ measured ] joint " << j + 1 << ": loopback " << r << " deg, virtual " << v
              << " deg, ratio " << r / v << "\n";
    EXPECT_LE(r, 1.5 * v) << "joint " << j + 1;
  }
  EXPECT_EQ(real["received"]["refused_total"], real["received"]["wrong_session"]);
}

// SCHED_FIFO is what keeps the loops on time on a busy machine: with four
// processes spinning on two cores, the split sinusoid still tracks within
// 1.5x of virtual time (on the normal scheduler the same load costs ~500
// missed periods in 10 s and 4x the error: docs/realtime.md). A machine
// without real-time guarantees has slow phases, so the same run without the
// load is a baseline too, and every trip must be one a stall explains. How
// late the loops wake under load is a figure, printed here and measured by
// realtime_bench (its wake-up row); this test asserts none of it.
TEST(Loopback, FifoLoopsHoldUnderBackgroundLoad) {
  if (test::rt_priority() == 0) GTEST_SKIP() << "SCHED_FIFO is not permitted on this machine";
  if (test::kSanitized) GTEST_SKIP() << "tracking under load is a property of the release build";
  test::Scratch s("busy");
  const std::string scenario = test::scenario_file("split_sin_30ms.yaml");
  const std::string set = " --set duration_s=6 --set settling_s=1 --set " + test::kWideWatchdog;
  struct Loaded {
    nlohmann::json summary;
    std::vector<double> rms;  // outside what stalls spoiled [deg]
  };
  const auto loopback = [&](const std::string& out) {
    const test::ProcessResult lb =
        test::run(kBin + " loopback " + scenario + set + test::rt_flag() + " --out " + s.path(out));
    EXPECT_EQ(lb.exit_code, 0) << lb.out;
    Loaded r{test::read_json(s.path(out + "/summary.json")), {}};
    const nlohmann::json mc = test::read_json(s.path(out + "/mc/mc.json"));
    const node::RunLog log = results::read_csv(s.path(out + "/log.csv"));
    const std::vector<test::Trip> stalls =
        test::machine_trips(r.summary, log, mc.is_null() ? nullptr : &mc, test::kWideStaleMs);
    r.rms = test::rms_deg_outside(log, 0.0, stalls, kAgeStallMs);
    return r;
  };
  const Loaded idle = loopback("idle");
  Loaded real;
  {
    std::vector<std::unique_ptr<test::Child>> spinners;
    for (int i = 0; i < 4; ++i)
      spinners.push_back(std::make_unique<test::Child>(
          std::vector<std::string>{"/bin/sh", "-c", "while :; do :; done"}, "/dev/null"));
    real = loopback("lb");
  }  // the spinners are killed here
  const auto virt =
      test::run(kBin + " run " + scenario + set + " --no-csv --out " + s.path("virtual"));
  ASSERT_EQ(virt.exit_code, 0) << virt.out;
  const auto sim = test::read_json(s.path("virtual/summary.json"));
  ASSERT_TRUE(real.summary.contains("cycles") && idle.summary.contains("cycles"));
  EXPECT_TRUE(real.summary["realtime"]["sched_fifo"].get<bool>());
  EXPECT_TRUE(real.summary["realtime"]["warnings"].empty())
      << real.summary["realtime"].dump();  // senders too
  const auto wake_p99 = [](const nlohmann::json& j) -> double {
    return j["cycles"]["wakeup_latency"]["p99_us"];
  };
  const auto missed = [](const nlohmann::json& j) -> int { return j["cycles"]["missed_periods"]; };
  std::cout << "[ measured ] RC wake-up p99 " << wake_p99(real.summary) << " us under load, "
            << wake_p99(idle.summary) << " us idle; missed periods " << missed(real.summary)
            << " of " << real.summary["cycles"]["cycles"] << " under load, " << missed(idle.summary)
            << " idle\n";
  for (std::size_t j = 0; j < 3; ++j) {
    const double r = real.rms[j], v = sim["metrics"]["rms_deg"][j], i = idle.rms[j];
    std::cout << "[ measured ] joint " << j + 1 << ": loaded loopback " << r << " deg, idle " << i
              << " deg, virtual " << v << " deg\n";
    EXPECT_LE(r, 1.5 * std::max(v, i)) << "joint " << j + 1;
  }
}

TEST(Loopback, McKilledThenRestarted) {
  test::Scratch s("mckill");
  const int mc_port = test::free_port(), rc_port = test::free_port();
  const std::string scenario = test::scenario_file("split_sin_30ms.yaml");
  const std::string o = "duration_s=9;network.t_max_ms=5;safety.stale_ms=50";
  s.write("mc.yaml", test::mc_yaml(s, mc_port, scenario, o));
  s.write("rc.yaml", test::rc_yaml(s, mc_port, rc_port, scenario, o));
  auto mc = std::make_unique<test::Child>(
      std::vector<std::string>{kBin, "mc", "--config", s.path("mc.yaml")}, s.path("mc1.log"));
  ASSERT_TRUE(test::wait_for_file(s.path("mc.address"), 5));
  test::Child rc({kBin, "rc", "--config", s.path("rc.yaml")}, s.path("rc.log"));
  std::this_thread::sleep_for(std::chrono::seconds(3));
  mc->signal(SIGKILL);  // no goodbye
  mc->wait();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  mc = std::make_unique<test::Child>(
      std::vector<std::string>{kBin, "mc", "--config", s.path("mc.yaml")}, s.path("mc2.log"));
  ASSERT_EQ(rc.wait(), 0) << test::read_text(s.path("rc.log"));
  mc->signal(SIGTERM);
  mc->wait();

  const auto j = test::read_json(s.path("rc/summary.json"));
  const node::RunLog log = results::read_csv(s.path("rc/log.csv"));
  const std::vector<test::Trip> all = test::trips(j);
  ASSERT_GE(all.size(), 1u) << j.dump(2);
  const test::Trip& e = all.front();
  EXPECT_EQ(e.reason, "stale-commands");
  ASSERT_GT(e.resumed, e.safe) << j.dump(2);
  // the first MC's session, then the restarted one's (and one per stall trip)
  const std::vector<test::Trip> later = test::stall_trips(all, 1, log, nullptr, 50.0);
  test::expect_sessions(j["sessions"], 2, later, "the RC");

  // when did the commands stop? the log's age column starts growing there
  const double last_fresh = test::last_fresh_before(log, e.safe, 10.0);
  const test::Gap stall = test::longest_gap(log, last_fresh, e.safe);
  const double worst_safe = test::worst_error_deg(log, e.safe + 0.05, e.resumed);
  const double worst_after = test::worst_error_deg(log, e.resumed + 1.2, 1e9, later);
  std::cout << "[ measured ] commands stopped at " << last_fresh << " s, safe at " << e.safe
            << " s, resumed at " << e.resumed << " s; max |e| while safe " << worst_safe
            << " deg, after the rejoin " << worst_after << " deg\n";
  // the watchdog bound, plus one period, plus the age of the last command (<=
  // 5 ms + 1 ms), plus any period the RC's own loop did not run in between
  // (the guard runs in that loop)
  EXPECT_LE(e.safe - last_fresh, 0.050 + 0.001 + 0.0065 + stall.ms * 1e-3);
  EXPECT_LT(test::position_range(log, e.safe + 0.05, e.resumed), 0.02) << "drifted while held";
  EXPECT_LT(worst_safe, 90.0);  // bounded: the reference moves on, the arm does not
  EXPECT_LT(worst_after, 1.0);  // tracking again
}

TEST(Handshake, WithoutKeyWarnsLoudly) {
  test::Scratch s("nokey");
  const auto r =
      test::run(kBin + " loopback " + test::scenario_file("split_sin_30ms.yaml") + test::rt_flag() +
                " --no-key --set duration_s=1 --set settling_s=0.5 --out " + s.path("lb"));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(test::read_text(s.path("lb/mc.log")), HasSubstr("WITHOUT authentication"));
  EXPECT_THAT(test::read_text(s.path("lb/rc.log")), HasSubstr("WITHOUT authentication"));
  EXPECT_THAT(r.out, HasSubstr("NOT authenticated"));
}

}  // namespace
}  // namespace splitloop
