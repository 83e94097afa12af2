// The real system on loopback, as real processes over real sockets: the
// paper's split sinusoid under 30 ms of jitter tracks within 1.5x of the same
// scenario in virtual time; the MC killed mid-run puts the RC in its safe
// state within the bound and a restarted MC brings it back; a run without a
// key is loudly warned. (The handshake's rules: protocol_test.cpp.)

#include <algorithm>
#include <memory>
#include <vector>

#include "process/realtime_support.hpp"
#include "splitloop/net/wire.hpp"

namespace splitloop {
namespace {

using test::kBin;
using ::testing::HasSubstr;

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
  for (int j = 0; j < 3; ++j) {
    const double r = real["metrics"]["rms_deg"][j], v = sim["metrics"]["rms_deg"][j];
    std::cout << "[ measured ] joint " << j + 1 << ": loopback " << r << " deg, virtual " << v
              << " deg, ratio " << r / v << "\n";
    // tracking as well as virtual time is the release build's property: under
    // a sanitizer both loops overrun (3-10x slower), and the MC may stall past
    // the watchdog
    if (!test::kSanitized) {
      EXPECT_LE(r, 1.5 * v) << "joint " << j + 1;
    }
  }
  EXPECT_GT(real["metrics"]["uplink"]["stale"].get<int>(), 0);  // the jitter was injected for real
  if (!test::kSanitized) {
    EXPECT_EQ(real["metrics"]["safety"]["trips"], 0);
    EXPECT_TRUE(real["received"]["refused_total"] == 0);
    return;
  }
  // what must hold at any speed: every trip is the watchdog's and is resumed
  // from, and the only datagrams refused are the old session's late commands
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
}

// SCHED_FIFO is what keeps the loops on time on a busy machine: with four
// processes spinning on two cores, the RC still wakes within a millisecond at
// p99 and the split sinusoid still tracks within 1.5x of virtual time. (On the
// normal scheduler the same load costs ~500 missed periods in 10 s and 4x the
// error: docs/realtime.md.) A machine without real-time guarantees has slow
// phases in which even an idle loop wakes milliseconds late at p99, so the
// same run without the load is the baseline too: the load may not cost more
// than twice what the idle machine does at the same moment.
TEST(Loopback, FifoLoopsHoldUnderBackgroundLoad) {
  if (test::rt_priority() == 0) GTEST_SKIP() << "SCHED_FIFO is not permitted on this machine";
  if (test::kSanitized) GTEST_SKIP() << "timing under load is a property of the release build";
  test::Scratch s("busy");
  const std::string scenario = test::scenario_file("split_sin_30ms.yaml");
  const std::string set = " --set duration_s=6 --set settling_s=1 --set " + test::kWideWatchdog;
  const auto loopback = [&](const std::string& out) {
    const test::ProcessResult lb =
        test::run(kBin + " loopback " + scenario + set + test::rt_flag() + " --out " + s.path(out));
    EXPECT_EQ(lb.exit_code, 0) << lb.out;
    return test::read_json(s.path(out + "/summary.json"));
  };
  const auto idle = loopback("idle");
  nlohmann::json real;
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
  ASSERT_TRUE(real.contains("cycles") && idle.contains("cycles"));
  EXPECT_TRUE(real["realtime"]["sched_fifo"].get<bool>());
  EXPECT_TRUE(real["realtime"]["warnings"].empty()) << real["realtime"].dump();  // senders too
  const auto wake_p99 = [](const nlohmann::json& j) -> double {
    return j["cycles"]["wakeup_latency"]["p99_us"];
  };
  const auto missed = [](const nlohmann::json& j) -> int { return j["cycles"]["missed_periods"]; };
  const int n = real["cycles"]["cycles"];
  std::cout << "[ measured ] RC wake-up p99 " << wake_p99(real) << " us under load, "
            << wake_p99(idle) << " us idle; missed periods " << missed(real) << " of " << n
            << " under load, " << missed(idle) << " idle\n";
  EXPECT_LT(wake_p99(real), std::max(1000.0, 2.0 * wake_p99(idle)));
  EXPECT_LE(missed(real), std::max(n / 100, 2 * missed(idle)));
  for (int j = 0; j < 3; ++j) {
    const double r = real["metrics"]["rms_deg"][j], v = sim["metrics"]["rms_deg"][j],
                 i = idle["metrics"]["rms_deg"][j];
    std::cout << "[ measured ] joint " << j + 1 << ": loaded loopback " << r << " deg, idle " << i
              << " deg, virtual " << v << " deg\n";
    EXPECT_LE(r, 1.5 * std::max(v, i)) << "joint " << j + 1;
  }
  EXPECT_EQ(real["metrics"]["safety"]["trips"], 0);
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
  const auto& events = j["safety_events"];
  ASSERT_GE(events.size(), 2u) << j.dump(2);
  EXPECT_EQ(events[0]["event"], "safe");
  EXPECT_EQ(events[0]["reason"], "stale-commands");
  EXPECT_EQ(events[1]["event"], "resumed");
  EXPECT_EQ(j["sessions"], 2);  // the first MC's, then the restarted one's

  // when did the commands stop? the log's age column starts growing there
  std::ifstream csv(s.path("rc/log.csv"));
  std::string line;
  std::getline(csv, line);
  double last_fresh = -1, t_safe = events[0]["t_s"], t_resume = events[1]["t_s"];
  double hold_lo[3] = {1e9, 1e9, 1e9}, hold_hi[3] = {-1e9, -1e9, -1e9}, worst_after = 0,
         worst_safe = 0;
  while (std::getline(csv, line)) {
    std::vector<double> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(std::stod(x));
    const double t = c[0], age = c.back();
    if (t < t_safe && age >= 0 && age < 10) last_fresh = t;
    for (int i = 0; i < 3; ++i) {
      const double q = c[4 + i], e = std::abs(c[7 + i]);
      if (t > t_safe + 0.05 && t < t_resume) {
        hold_lo[i] = std::min(hold_lo[i], q);
        hold_hi[i] = std::max(hold_hi[i], q);
        worst_safe = std::max(worst_safe, e);
      }
      if (t > t_resume + 1.2) worst_after = std::max(worst_after, e);
    }
  }
  std::cout << "[ measured ] commands stopped at " << last_fresh << " s, safe at " << t_safe
            << " s, resumed at " << t_resume << " s; max |e| while safe " << worst_safe
            << " deg, after the rejoin " << worst_after << " deg\n";
  // the watchdog bound, plus one period, plus the age of the last command (<= 5 ms + 1 ms)
  EXPECT_LE(t_safe - last_fresh, 0.050 + 0.001 + 0.0065);
  for (int i = 0; i < 3; ++i)
    EXPECT_LT(hold_hi[i] - hold_lo[i], 0.02) << "joint " << i + 1 << " drifted";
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
