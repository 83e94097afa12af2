// Faults injected on purpose, with real processes on loopback, each checked
// against what the user is promised (docs/safety.md): the safe state within
// the watchdog bound, nothing unauthenticated or stale applied, a resume on
// a fresh stream, no crash, and counters on both sides that add up.
//
//   the MC frozen (SIGSTOP) beyond the watchdog, then thawed (SIGCONT)
//   the RC killed (SIGKILL) mid-session and started again
//   a 10 s partition, then healed
//   duplicated, reordered and corrupted datagrams between the two
//   the MC restarted with another key
//   sensor reads that fail, repeat an old reading, or block

#include <memory>

#include "process/fault_support.hpp"
#include "process/proxy.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/scenario/system.hpp"
#include "support/faulty_robot.hpp"

namespace splitloop {
namespace {

using test::in_trip;
using test::kBin;
using test::last_fresh_before;
using test::position_range;
using test::stall_trips;
using test::start_mc;
using test::start_rc;
using test::Trip;
using test::trips;
using test::worst_error_deg;
using ::testing::HasSubstr;
const std::string kScenario = "split_sin_30ms.yaml";

// The MC stops answering for 600 ms and then answers again, from where it
// stopped: first the samples queued in its socket, then fresh ones. The
// commands for the queued samples are long stale when they arrive.
TEST(Faults, McFrozenBeyondTheWatchdogItsStaleCommandsAreNeverApplied) {
  test::Scratch s("fault_sigstop");
  const int port = test::free_port();
  const std::string o = "duration_s=6;settling_s=1;network.t_max_ms=0;safety.stale_ms=50";
  s.write("mc.yaml", test::mc_yaml(s, port, test::scenario_file(kScenario), o));
  s.write("rc.yaml", test::rc_yaml(s, port, 0, test::scenario_file(kScenario), o));
  auto mc = start_mc(s, "mc.yaml", "mc.log");
  auto rc = start_rc(s, "rc.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  mc->signal(SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  mc->signal(SIGCONT);
  ASSERT_EQ(rc->wait(), 0) << test::read_text(s.path("rc.log"));
  mc->signal(SIGTERM);
  mc->wait();
  const auto j = test::read_json(s.path("rc/summary.json"));
  const node::RunLog log = results::read_csv(s.path("rc/log.csv"));
  const std::vector<Trip> all = trips(j);
  ASSERT_FALSE(all.empty()) << j.dump(2);
  const Trip& e = all.front();
  ASSERT_GT(e.resumed, e.safe);
  EXPECT_EQ(e.reason, "stale-commands");
  // the MC's own wake-up latency holds the freeze: only the RC's log can
  // show a stall behind a later trip
  const std::vector<Trip> later = stall_trips(all, 1, log, nullptr, 50.0);
  const double fresh = last_fresh_before(log, e.safe, 10.0);
  // once resumed, every command applied is fresh: none of the thawed MC's
  // answers to samples queued during the freeze (hundreds of ms old) counts
  double oldest_after = 0;
  for (std::size_t k = 0; k < log.rows(); ++k)
    if (log.t[k] >= e.resumed && !in_trip(later, log.t[k], 0.0))
      oldest_after = std::max(oldest_after, log.age_ms[k]);
  std::cout << "[ measured ] frozen MC: last fresh command at " << fresh << " s, safe at " << e.safe
            << " s, resumed at " << e.resumed << " s; oldest command applied after "
            << "the resume " << oldest_after << " ms; arm moved "
            << position_range(log, e.safe + 0.05, e.resumed) << " rad while safe\n";
  EXPECT_LE(e.safe - fresh, 0.050 + 0.002 + 0.001);
  EXPECT_LE(oldest_after, 50.0);
  // held where the hold's PD (15 rad/s, damping 0.9) brought it to rest
  EXPECT_LT(position_range(log, e.safe + 0.3, e.resumed), 0.02);
  EXPECT_LT(worst_error_deg(log, e.resumed + 1.2, 6.0, later), 1.0);
  EXPECT_EQ(j["metrics"]["safety"]["trips"], 1 + later.size());
}

TEST(Faults, RcKilledMidSessionTheMcServesItsSuccessor) {
  test::Scratch s("fault_rckill");
  const int port = test::free_port();
  const std::string o = "duration_s=3;settling_s=1;network.t_max_ms=0;" + test::kWideWatchdog;
  s.write("mc.yaml", test::mc_yaml(s, port, test::scenario_file(kScenario), o));
  s.write("rc.yaml", test::rc_yaml(s, port, 0, test::scenario_file(kScenario), o));
  auto mc = start_mc(s, "mc.yaml", "mc.log");
  auto first = start_rc(s, "rc1.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  first->signal(SIGKILL);  // no goodbye
  first->wait();
  auto second = start_rc(s, "rc2.log");
  ASSERT_EQ(second->wait(), 0) << test::read_text(s.path("rc2.log"));
  mc->signal(SIGTERM);
  mc->wait();
  const auto j = test::read_json(s.path("rc/summary.json"));
  const auto m = test::read_json(s.path("mc/mc.json"))["robots"][0];
  std::cout << "[ measured ] the restarted RC: RMS " << j["metrics"]["rms_deg"].dump()
            << " deg, trips " << j["metrics"]["safety"]["trips"] << "; MC sessions "
            << m["sessions"] << "\n";
  const nlohmann::json mc_run = test::read_json(s.path("mc/mc.json"));
  const node::RunLog log = results::read_csv(s.path("rc/log.csv"));
  const std::vector<Trip> stalls = test::machine_trips(j, log, &mc_run, test::kWideStaleMs);
  // the killed RC's, then its successor's (and one more per stall trip)
  test::expect_sessions(m["sessions"], 2, stalls, "the MC");
  test::expect_sessions(j["sessions"], 1, stalls, "the RC");
  const std::vector<double> rms = test::rms_deg_outside(log, 0.0, stalls);
  for (int i = 0; i < 3; ++i) EXPECT_LT(rms[static_cast<std::size_t>(i)], 0.1);
}

TEST(Faults, TenSecondPartitionSafeWithinTheBoundThenANewSession) {
  test::Scratch s("fault_partition");
  const int port = test::free_port();
  const std::string o = "duration_s=16;settling_s=1;network.t_max_ms=0;safety.stale_ms=50";
  s.write("mc.yaml", test::mc_yaml(s, port, test::scenario_file(kScenario), o));
  auto mc = start_mc(s, "mc.yaml", "mc.log");
  test::ProxySpec spec;
  spec.partition_from = 3 * kNsPerS;
  spec.partition_to = 13 * kNsPerS;
  test::Proxy proxy(net::resolve("127.0.0.1:" + std::to_string(port)), spec);
  const std::string via = proxy.address().text();
  s.write("rc.yaml", test::rc_yaml(s, std::stoi(via.substr(via.rfind(':') + 1)), 0,
                                   test::scenario_file(kScenario), o));
  proxy.start();
  auto rc = start_rc(s, "rc.log");
  ASSERT_EQ(rc->wait(), 0) << test::read_text(s.path("rc.log"));
  mc->signal(SIGTERM);
  mc->wait();
  proxy.stop();
  const auto j = test::read_json(s.path("rc/summary.json"));
  const auto m = test::read_json(s.path("mc/mc.json"))["robots"][0];
  const node::RunLog log = results::read_csv(s.path("rc/log.csv"));
  const std::vector<Trip> all = trips(j);
  ASSERT_FALSE(all.empty()) << j.dump(2);
  const Trip& e = all.front();
  ASSERT_GT(e.resumed, e.safe) << j.dump(2);
  const nlohmann::json mc_run = test::read_json(s.path("mc/mc.json"));
  const std::vector<Trip> later = stall_trips(all, 1, log, &mc_run, 50.0);
  const double fresh = last_fresh_before(log, e.safe, 10.0);
  std::cout << "[ measured ] partition: safe " << (e.safe - fresh) * 1e3
            << " ms after the last fresh command, resumed " << e.resumed - e.safe
            << " s after the safe state; " << proxy.counts().cut[0] << " + "
            << proxy.counts().cut[1] << " datagrams cut; MC sessions " << m["sessions"]
            << ", expired " << m["sessions_expired"] << "; max |e| after the rejoin "
            << worst_error_deg(log, e.resumed + 1.2, 16, later) << " deg\n";
  EXPECT_EQ(e.reason, "stale-commands");
  EXPECT_LE(e.safe - fresh, 0.050 + 0.002 + 0.001);
  // 10 s without the MC, the arm held where it was
  EXPECT_LT(position_range(log, e.safe + 0.3, e.resumed - 0.01), 0.02);
  // the MC ended the silent session; the healed link brought a new one (and
  // each trip a stall made after it, one more)
  EXPECT_EQ(m["sessions_expired"], 1);
  test::expect_sessions(m["sessions"], 2, later, "the MC");
  test::expect_sessions(j["sessions"], 2, later, "the RC");
  EXPECT_GT(e.resumed - e.safe, 9.5);
  EXPECT_LT(e.resumed - e.safe, 11.0);
  EXPECT_LT(worst_error_deg(log, e.resumed + 1.2, 16, later), 1.0);
}

TEST(Faults, DuplicatedReorderedCorruptedDatagramsAllCountedNoneTrusted) {
  test::Scratch s("fault_mangle");
  const int port = test::free_port();
  const std::string o = "duration_s=5;settling_s=1;network.t_max_ms=0;" + test::kWideWatchdog;
  s.write("mc.yaml", test::mc_yaml(s, port, test::scenario_file(kScenario), o));
  auto mc = start_mc(s, "mc.yaml", "mc.log");
  test::ProxySpec spec;
  spec.duplicate = spec.reorder = spec.corrupt = 0.05;
  spec.seed = test::test_seed();
  test::Proxy proxy(net::resolve("127.0.0.1:" + std::to_string(port)), spec);
  const std::string via = proxy.address().text();
  s.write("rc.yaml", test::rc_yaml(s, std::stoi(via.substr(via.rfind(':') + 1)), 0,
                                   test::scenario_file(kScenario), o));
  proxy.start();
  auto rc = start_rc(s, "rc.log");
  ASSERT_EQ(rc->wait(), 0) << test::read_text(s.path("rc.log"));
  const test::ProxyCounts to_rc = proxy.counts();  // what reached the RC while it listened
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  mc->signal(SIGTERM);
  mc->wait();
  proxy.stop();
  const test::ProxyCounts p = proxy.counts();
  const auto j = test::read_json(s.path("rc/summary.json"));
  const auto mj = test::read_json(s.path("mc/mc.json"));
  const auto& m = mj["robots"][0];
  const auto total = [](const nlohmann::json& c, const char* key) {
    return c[key].get<std::uint64_t>();
  };
  std::cout << "[ measured ] RC -> MC: " << p.intact[0] << " intact (" << p.reordered[0]
            << " reordered), " << p.duplicated[0] << " duplicated, " << p.corrupted[0]
            << " corrupted; MC -> RC: " << p.intact[1] << " intact, " << p.duplicated[1]
            << " duplicated, " << p.corrupted[1] << " corrupted; RC trips "
            << j["metrics"]["safety"]["trips"] << ", RMS " << j["metrics"]["rms_deg"].dump()
            << "\n";
  // the MC: every intact datagram taken once, every copy and every corrupted one refused
  EXPECT_EQ(total(m, "samples") + total(m["received"], "handshakes"), p.intact[0]);
  EXPECT_EQ(total(m["received"], "refused_total") + total(mj["unrouted"], "refused_total"),
            p.duplicated[0] + p.corrupted[0]);
  EXPECT_GT(total(m["received"], "replayed"), 0u);
  // the RC likewise: what was taken never exceeds what came intact, what was
  // refused never exceeds the copies and corruptions (datagrams after the
  // robot's run ended are "late", whatever they were), and all of it adds up
  // (but for the answers to its last samples that arrive after it exited)
  const auto& rr = j["received"];
  const std::uint64_t taken = total(rr, "accepted") + total(rr, "handshakes");
  const std::uint64_t refused = total(rr, "refused_total") + total(j["unrouted"], "refused_total");
  const std::uint64_t arrived = to_rc.intact[1] + to_rc.duplicated[1] + to_rc.corrupted[1];
  EXPECT_LE(taken, to_rc.intact[1]);
  EXPECT_LE(refused, to_rc.duplicated[1] + to_rc.corrupted[1]);
  EXPECT_LE(taken + refused + total(rr, "late"), arrived);
  EXPECT_GE(taken + refused + total(rr, "late") + 3, arrived);
  EXPECT_LE(total(rr, "accepted"), total(m, "commands_sent"));  // only the MC's own
  // and control never noticed (but for what a stall of the machine did)
  const node::RunLog log = results::read_csv(s.path("rc/log.csv"));
  const std::vector<Trip> stalls = test::machine_trips(j, log, &mj, test::kWideStaleMs);
  const std::vector<double> rms = test::rms_deg_outside(log, 0.0, stalls);
  for (int i = 0; i < 3; ++i) EXPECT_LT(rms[static_cast<std::size_t>(i)], 0.1);
}

TEST(Faults, McRestartedWithAnotherKeyTheRcRefusesItAndSaysWhy) {
  test::Scratch s("fault_rekey");
  const int port = test::free_port();
  // the subject is the key, not the watchdog: a scheduling stall must not add a trip
  const std::string o = "duration_s=5;settling_s=1;network.t_max_ms=0;" + test::kWideWatchdog;
  s.write("mc.yaml", test::mc_yaml(s, port, test::scenario_file(kScenario), o));
  std::string other = test::read_text(s.path("mc.yaml"));
  const std::string other_key = s.path("other.key");
  net::write_key_file(other_key);
  other.replace(other.find(s.key()), s.key().size(), other_key);
  s.write("mc_other.yaml", other);
  s.write("rc.yaml", test::rc_yaml(s, port, 0, test::scenario_file(kScenario), o));
  auto mc = start_mc(s, "mc.yaml", "mc1.log");
  auto rc = start_rc(s, "rc.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  mc->signal(SIGKILL);
  mc->wait();
  mc = start_mc(s, "mc_other.yaml", "mc2.log");
  ASSERT_EQ(rc->wait(), 0) << test::read_text(s.path("rc.log"));
  mc->signal(SIGTERM);
  mc->wait();
  const auto j = test::read_json(s.path("rc/summary.json"));
  const auto m = test::read_json(s.path("mc/mc.json"))["robots"][0];
  const std::string text = test::read_text(s.path("rc.log"));
  std::cout << "[ measured ] the RC said: "
            << (j.contains("diagnosis") ? std::string(j["diagnosis"]) : std::string("nothing"))
            << "\n";
  // the MC's death trips the RC, and it never resumes: the other key's MC is
  // never trusted (a stall beyond even the wide watchdog would add a trip
  // that does resume, before the kill, and maybe a session with the first MC)
  const std::vector<Trip> all = trips(j);
  ASSERT_GE(all.size(), 1u) << j.dump(2);
  EXPECT_LT(all.back().resumed, 0) << "resumed with the other key's MC";
  const std::vector<Trip> before_kill(all.begin(), all.end() - 1);
  const std::vector<Trip> stalls = stall_trips(
      before_kill, 0, results::read_csv(s.path("rc/log.csv")), nullptr, test::kWideStaleMs);
  test::expect_sessions(j["sessions"], 1, stalls, "the RC");  // never one with the other key
  EXPECT_EQ(j["metrics"]["safety"]["resumes"].get<std::size_t>(), stalls.size());
  EXPECT_GT(j["unverified_rejects"].get<int>(), 0);
  EXPECT_THAT(std::string(j.value("diagnosis", "")),
              HasSubstr("its key for this robot is not this RC's key"));
  EXPECT_THAT(text, HasSubstr("its key for this robot is not this RC's key"));
  EXPECT_EQ(m["sessions"], 0);
  EXPECT_GT(m["received"]["refused"]["unauthenticated"].get<int>(), 0);
}

// The RC's own sensors: an in-process RC (the same runtime `splitloop rc`
// runs) driving a robot whose reads fail, repeat an old reading, or block,
// against a real MC.
TEST(Faults, SensorReadsThatFailRepeatOrBlockTakeTheRcSafeAndBack) {
  test::Scratch s("fault_sensor");
  const int port = test::free_port();
  const std::string o = "duration_s=5;settling_s=1;network.t_max_ms=0;" + test::kWideWatchdog;
  s.write("mc.yaml", test::mc_yaml(s, port, test::scenario_file(kScenario), o));
  auto mc = start_mc(s, "mc.yaml", "mc.log");
  net::crypto_init();
  const scenario::Scenario sc = scenario::load_scenario(
      test::scenario_file(kScenario),
      {{"duration_s", "5"}, {"settling_s", "1"}, {"network.t_max_ms", "0"}});
  runtime::RcRuntimeConfig cfg;
  cfg.duration = from_seconds(sc.duration_s);
  cfg.rt.priority = test::rt_priority();
  runtime::RcRobotSetup setup = scenario::rc_robot_setup(sc, 1);
  // the plant rc_robot_setup built, now behind the faulty sensors
  std::unique_ptr<plant::SimulatedRobot> plant(
      static_cast<plant::SimulatedRobot*>(setup.robot.release()));
  const auto ms = [](double x) { return from_ms(x); };
  auto faulty = std::make_unique<test::FaultyRobot>(
      std::move(plant),
      std::vector<test::SensorFault>{{test::SensorFault::kFail, ms(1000), ms(1050)},
                                     {test::SensorFault::kStale, ms(2000), ms(2050)},
                                     {test::SensorFault::kStall, ms(3000), ms(3050), ms(15)}});
  setup.truth = &faulty->inner();
  setup.robot = std::move(faulty);
  setup.mc = net::resolve("127.0.0.1:" + std::to_string(port));
  setup.psk = net::load_key_file(s.key());
  cfg.robots.push_back(std::move(setup));
  runtime::RcRuntime rc(std::move(cfg));
  const runtime::RcRunResult r = rc.run();
  mc->signal(SIGTERM);
  mc->wait();
  ASSERT_EQ(r.robots.size(), 1u);
  ASSERT_TRUE(r.ok) << r.robots[0].failure;
  const node::RunRecord& run = r.robots[0].run;
  std::vector<std::pair<double, double>> sensor_trips;  // (safe, resumed) [s]
  for (const auto& e : run.events) {
    if (e.entered) {
      EXPECT_EQ(e.reason, node::SafeReason::kSensor);
      sensor_trips.push_back({to_seconds(e.t), -1});
    } else if (!sensor_trips.empty()) {
      sensor_trips.back().second = to_seconds(e.t);
    }
  }
  std::cout << "[ measured ] sensor faults " << run.rc.sensor_faults << ", overruns "
            << r.cycles.overruns << ", trips:";
  for (const auto& [a, b] : sensor_trips) std::cout << " " << a << " -> " << b << " s";
  std::cout << "; max |e| [deg] before " << worst_error_deg(run.log, 0, 0.99) << ", around each "
            << worst_error_deg(run.log, 0.99, 1.99) << ", " << worst_error_deg(run.log, 1.99, 2.99)
            << ", " << worst_error_deg(run.log, 2.99, 5) << "\n";
  ASSERT_EQ(sensor_trips.size(), 3u);
  const double starts[3] = {1.0, 2.0, 3.0};
  for (int k = 0; k < 3; ++k) {
    // safe within the sensor bound (10 ms) of the first bad reading, plus a period
    EXPECT_GE(sensor_trips[static_cast<std::size_t>(k)].first, starts[k]);
    EXPECT_LE(sensor_trips[static_cast<std::size_t>(k)].first,
              starts[k] + 0.011 + 0.016 * (k == 2));
    // back once good readings came again (resume_after = 10 of them)
    EXPECT_GE(sensor_trips[static_cast<std::size_t>(k)].second, starts[k] + 0.050);
    EXPECT_LE(sensor_trips[static_cast<std::size_t>(k)].second, starts[k] + 0.050 + 0.030);
  }
  EXPECT_GE(run.rc.sensor_faults, 50u + 49u + 2u);
  EXPECT_GE(r.cycles.overruns, 2u);
  // each trip costs the hold and the 1 s rejoin (the reference moves on
  // meanwhile, up to 63 deg/s on joint 3); after it, tracking is back
  for (int k = 0; k < 3; ++k)
    EXPECT_LT(worst_error_deg(run.log, sensor_trips[static_cast<std::size_t>(k)].second + 1.1,
                              k < 2 ? starts[k + 1] : 5.0),
              0.5)
        << "after trip " << k;
  EXPECT_LT(worst_error_deg(run.log, 0, 5), 30.0);
}

}  // namespace
}  // namespace splitloop
