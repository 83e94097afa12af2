// Hostile traffic and load, with real processes on loopback:
// - 10^5 random, truncated, forged, oversized, mis-addressed and replayed
//   datagrams sent at the RC and the MC during a run: none accepted, every
//   one counted, control unaffected;
// - one MC serving 50 robots at 1 kHz on these 2 cores, per-robot p99 round
//   trip reported, every datagram accounted for. Under sanitizers, 10: the RC
//   process that simulates every robot's plant runs ~3x slower there and
//   could not keep 50 at 1 kHz (the MC's capacity is measured by
//   bench/realtime_bench, not here).

#include <atomic>
#include <deque>

#include "process/fault_support.hpp"
#include "splitloop/core/random.hpp"
#include "splitloop/net/wire.hpp"
#include "splitloop/results/outputs.hpp"

namespace splitloop {
namespace {

using test::kBin;

constexpr int kFleet = test::kSanitized ? 10 : 50;

/// Sends `count` hostile datagrams to each target over `seconds`, replaying
/// and mangling what it hears on the tap (where both processes mirror).
struct Fuzzer {
  net::UdpSocket tap = net::UdpSocket::bind("127.0.0.1:0");
  net::UdpSocket out = net::UdpSocket::bind("127.0.0.1:0");
  std::deque<std::vector<std::uint8_t>> to_mc_pool, to_rc_pool;  // legit datagrams heard
  std::array<std::uint64_t, 8> kinds{};
  std::uint64_t sent_to_mc = 0, sent_to_rc = 0;

  void listen() {
    std::array<std::uint8_t, net::kMaxDatagram> buf;
    net::Endpoint from;
    for (long n; (n = tap.receive(buf, from)) > 0;) {
      net::Header h;
      if (net::decode_header({buf.data(), static_cast<std::size_t>(n)}, h) != net::WireError::kNone)
        continue;
      auto& pool = h.type == net::MsgType::kSample || h.type == net::MsgType::kHello ? to_mc_pool
                                                                                     : to_rc_pool;
      pool.emplace_back(buf.begin(), buf.begin() + n);
      if (pool.size() > 2000) pool.pop_front();
    }
  }

  std::vector<std::uint8_t> make(Rng& rng, const std::deque<std::vector<std::uint8_t>>& pool) {
    const int kind = static_cast<int>(rng.next() % 8);
    ++kinds[static_cast<std::size_t>(kind)];
    std::vector<std::uint8_t> d;
    const bool have = !pool.empty();
    const auto pick = [&] { return pool[rng.next() % pool.size()]; };
    switch (have ? kind : 0) {
      case 0:  // random bytes
        d.resize(rng.next() % 600);
        for (auto& b : d) b = static_cast<std::uint8_t>(rng.next());
        break;
      case 1:  // truncated
        d = pick();
        d.resize(rng.next() % d.size());
        break;
      case 2:  // one flipped bit: forged
        d = pick();
        d[rng.next() % d.size()] ^= static_cast<std::uint8_t>(1u << (rng.next() % 8));
        break;
      case 3:  // replayed as is
        d = pick();
        break;
      case 4: {  // well formed, tagged with a key we made up
        d = pick();
        net::MacKey k;
        for (auto& b : k.bytes) b = static_cast<std::uint8_t>(rng.next());
        k.present = true;
        std::array<std::uint8_t, net::kTagSize> tag;
        net::mac(k, {d.data(), d.size() - net::kTagSize}, tag);
        std::copy(tag.begin(), tag.end(), d.end() - net::kTagSize);
        break;
      }
      case 5:  // someone else's robot id
        d = pick();
        d[8] = static_cast<std::uint8_t>(d[8] + 1 + rng.next() % 200);
        break;
      case 6:  // oversized
        d = pick();
        d.resize(net::kMaxDatagram + 1 + rng.next() % 400, 0xAB);
        break;
      default:  // a header lie: magic, version, type or joint count
        d = pick();
        d[4 + rng.next() % 4] ^= 0x40;
        break;
    }
    return d;
  }

  void run(int mc_port, int rc_port, std::uint64_t count, double seconds, std::uint64_t seed) {
    Rng rng(seed);
    const net::Endpoint mc = net::resolve("127.0.0.1:" + std::to_string(mc_port));
    const net::Endpoint rc = net::resolve("127.0.0.1:" + std::to_string(rc_port));
    const auto start = std::chrono::steady_clock::now();
    for (std::uint64_t i = 0; i < 2 * count; ++i) {
      listen();
      const bool at_mc = (i % 2) == 0;
      const std::vector<std::uint8_t> d = make(rng, at_mc ? to_mc_pool : to_rc_pool);
      // pace: count datagrams per target over `seconds`
      const auto due =
          start + std::chrono::duration<double>(seconds * static_cast<double>(i) / (2.0 * count));
      std::this_thread::sleep_until(due);
      if (out.send_to(d, at_mc ? mc : rc)) (at_mc ? sent_to_mc : sent_to_rc)++;
    }
  }
};

TEST(Hostile, TenToTheFiveDatagramsNoneAcceptedAllCounted) {
  test::Scratch s("hostile");
  Fuzzer fuzz;
  const std::string tap = fuzz.tap.local().text();
  const int mc_port = test::free_port(), rc_port = test::free_port();
  const std::string scenario = test::scenario_file("split_sin_30ms.yaml");
  const std::string o = "duration_s=7;network.t_max_ms=0;" + test::kWideWatchdog;
  s.write("mc.yaml", test::mc_yaml(s, mc_port, scenario, o, 1, "mirror: " + tap + "\n"));
  s.write("rc.yaml", test::rc_yaml(s, mc_port, rc_port, scenario, o, 1, "mirror: " + tap + "\n"));
  test::Child mc({kBin, "mc", "--config", s.path("mc.yaml")}, s.path("mc.log"));
  ASSERT_TRUE(test::wait_for_file(s.path("mc.address"), 5));
  test::Child rc({kBin, "rc", "--config", s.path("rc.yaml")}, s.path("rc.log"));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  fuzz.run(mc_port, rc_port, 50'000, 5.0, test::test_seed());
  ASSERT_EQ(rc.wait(), 0) << test::read_text(s.path("rc.log"));
  mc.signal(SIGTERM);
  mc.wait();

  const auto r = test::read_json(s.path("rc/summary.json"));
  const auto m = test::read_json(s.path("mc/mc.json"));
  ASSERT_TRUE(r.contains("received") && m.contains("robots")) << test::read_text(s.path("rc.log"));
  const auto& mr = m["robots"][0];
  std::cout << "[ measured ] sent " << fuzz.sent_to_mc << " at the MC, " << fuzz.sent_to_rc
            << " at the RC; RC refused " << r["received"]["refused_total"] << " + unrouted "
            << r["unrouted"]["refused_total"] << " (of which oversized "
            << r["unrouted"]["truncated"] << ")"
            << "; RC send failures " << r["send_failures"] << "\n[ measured ] MC refused "
            << mr["received"]["refused_total"] << " + unrouted " << m["unrouted"]["refused_total"]
            << ", handshakes " << mr["received"]["handshakes"] << "\n";
  EXPECT_EQ(fuzz.sent_to_mc + fuzz.sent_to_rc, 100'000u);
  std::cout << "[ measured ] MC received "
            << mr["received"]["total"].get<std::uint64_t>() +
                   m["unrouted"]["total"].get<std::uint64_t>()
            << " datagrams; the RC sent it "
            << r["samples_sent"].get<std::uint64_t>() + r["hellos_sent"].get<std::uint64_t>()
            << ", the fuzzer " << fuzz.sent_to_mc << "\n";
  // none accepted: what each side accepted is exactly what the other sent
  EXPECT_EQ(mr["samples"], r["samples_sent"]);
  // (the command answering the last sample arrives after the RC's run ended: "late")
  EXPECT_EQ(
      r["received"]["accepted"].get<std::uint64_t>() + r["received"]["late"].get<std::uint64_t>(),
      mr["commands_sent"].get<std::uint64_t>());
  // all counted: every hostile datagram is refused at the RC (by its robot,
  // or before a robot is known)...
  EXPECT_EQ(r["received"]["refused_total"].get<std::uint64_t>() +
                r["unrouted"]["refused_total"].get<std::uint64_t>(),
            fuzz.sent_to_rc);
  // ...and at the MC, where replayed HELLOs are handshakes (answered, rate limited, never trusted)
  const std::uint64_t mc_counted = mr["received"]["refused_total"].get<std::uint64_t>() +
                                   m["unrouted"]["refused_total"].get<std::uint64_t>() +
                                   mr["received"]["handshakes"].get<std::uint64_t>() -
                                   r["hellos_sent"].get<std::uint64_t>();
  EXPECT_EQ(mc_counted, fuzz.sent_to_mc);
  // control unaffected (but for what a stall of the machine did)
  const node::RunLog log = results::read_csv(s.path("rc/log.csv"));
  const std::vector<test::Trip> stalls = test::machine_trips(r, log, &m, test::kWideStaleMs);
  test::expect_sessions(r["sessions"], 1, stalls, "the RC");
  const std::vector<double> rms = test::rms_deg_outside(log, 0.0, stalls);
  for (std::size_t j = 0; j < 3; ++j) EXPECT_LT(rms[j], 0.1);
}

/// A fleet of `fleet` robots in one RC process against one MC (mc.yaml with
/// `mc_extra` at its top level); returns the MC's results.
nlohmann::json run_fleet(const std::string& name, int fleet, const std::string& mc_extra) {
  test::Scratch s(name);
  const int mc_port = test::free_port();
  const std::string scenario = test::scenario_file("split_sin_30ms.yaml");
  const std::string o =
      "duration_s=5;settling_s=1;network.t_max_ms=0;plant.integrator=euler;" + test::kWideWatchdog;
  s.write("mc.yaml", test::mc_yaml(s, mc_port, scenario, o, fleet, mc_extra));
  s.write("rc.yaml", test::rc_yaml(s, mc_port, 0, scenario, o, fleet, "log: true\n"));
  test::Child mc({kBin, "mc", "--config", s.path("mc.yaml")}, s.path("mc.log"));
  EXPECT_TRUE(test::wait_for_file(s.path("mc.address"), 5)) << test::read_text(s.path("mc.log"));
  const int rc_exit =
      test::Child({kBin, "rc", "--config", s.path("rc.yaml")}, s.path("rc.log")).wait();
  mc.signal(SIGTERM);
  mc.wait();
  EXPECT_EQ(rc_exit, 0) << test::read_text(s.path("rc.log"));
  const auto robots = test::read_json(s.path("rc/fleet.json"));
  EXPECT_EQ(robots.size(), static_cast<std::size_t>(fleet));
  if (robots.size() != static_cast<std::size_t>(fleet)) return {};
  std::vector<double> p99, rms;  // rms: each robot's worst joint [deg]
  for (const auto& robot : robots) {
    EXPECT_EQ(robot["failure"], "") << robot["robot_id"];
    p99.push_back(robot["round_trip"]["p99_us"].get<double>());
    double worst = 0;
    for (int j = 0; j < 3; ++j) worst = std::max(worst, robot["rms_deg"][j].get<double>());
    rms.push_back(worst);
  }
  std::sort(p99.begin(), p99.end());
  std::sort(rms.begin(), rms.end());
  const double median_rms = rms[rms.size() / 2];
  std::cout << "[ measured ] " << fleet << " robots: worst joint's RMS [deg] min " << rms.front()
            << ", median " << median_rms << ", max " << rms.back() << "\n";
  // Tracking is the release build's property: under a sanitizer the RC that
  // simulates every plant overruns its periods. Judged as statistics: one RC
  // thread simulating 50 plants may be at the edge of a core (its compute
  // above the period in slow phases), and the robots it serves last see the
  // oldest commands. So the
  // fleet's median must track, and no robot be served much worse than its
  // fleet (4x its median; 2.2x measured): one the MC neglects stands out.
  if (!test::kSanitized) {
    EXPECT_LT(median_rms, 0.2);
    EXPECT_LT(rms.back(), 4.0 * median_rms);
  }
  auto m = test::read_json(s.path("mc/mc.json"));
  std::cout
      << "[ measured ] " << fleet << " robots: per-robot round-trip p99 [us] min " << p99.front()
      << ", median " << p99[fleet / 2] << ", max " << p99.back() << "; RC loop "
      << test::read_text(s.path("rc.log")).substr(test::read_text(s.path("rc.log")).find("RC loop"))
      << "[ measured ] MC service time " << m["robots"][0]["service_time"].dump() << "\n";
  // What must hold, however slow the machine (a sanitizer build on two
  // cores): every robot connected, every command the MC sent accounted for
  // at the RC (accepted, late, or refused as an ended session's). How fast
  // is realtime_bench's business. In the release build one session each and
  // no refusal; under the thread sanitizer the RC simulating every plant
  // overruns most periods, its commands go stale, and robots take new
  // sessions (whose first samples may meet the old session's answers).
  std::uint64_t sent = 0, samples = 0, refused = 0;
  for (const auto& robot : m["robots"]) {
    sent += robot["commands_sent"].get<std::uint64_t>();
    samples += robot["samples"].get<std::uint64_t>();
    refused += robot["received"]["refused_total"].get<std::uint64_t>();
    EXPECT_GE(robot["sessions"], 1) << robot["robot_id"];
  }
  // in the release build one session each, but for the trips a stall of the
  // machine made (each robot's own summary says; only robot 1 has a log, so
  // the loops' wake-up latency is the evidence for the rest)
  const nlohmann::json rc_loop = test::read_json(s.path("rc/robot_1/summary.json"));
  const double stall_ms = std::max(test::longest_stall_ms(m), test::longest_stall_ms(rc_loop));
  for (const auto& robot : m["robots"]) {
    const int id = robot["robot_id"];
    const auto mine = test::read_json(s.path("rc/robot_" + std::to_string(id) + "/summary.json"));
    const std::vector<test::Trip> all = test::trips(mine);
    if (!test::kSanitized) {
      test::expect_sessions(robot["sessions"], 1, all, "the MC, robot " + std::to_string(id));
      for (const test::Trip& t : all) {
        EXPECT_EQ(t.reason, "stale-commands") << "robot " << id << " at " << t.safe << " s";
        EXPECT_GE(stall_ms, 10.0) << "robot " << id << ": a trip at " << t.safe
                                  << " s that no stall explains";
      }
    }
  }
  std::uint64_t accepted = 0, samples_sent = 0;
  for (int i = 1; i <= fleet; ++i) {
    const auto r = test::read_json(s.path("rc/robot_" + std::to_string(i) + "/summary.json"));
    accepted += r["received"]["accepted"].get<std::uint64_t>() +
                r["received"]["late"].get<std::uint64_t>() +
                r["received"]["wrong_session"].get<std::uint64_t>();
    samples_sent += r["samples_sent"].get<std::uint64_t>();
  }
  if (!test::kSanitized) {
    EXPECT_EQ(refused, 0u);
  }
  EXPECT_EQ(samples, samples_sent);  // loopback loses nothing
  EXPECT_LE(accepted, sent);
  EXPECT_GE(accepted + fleet, sent);  // a robot's very last answer may come after it exited
  m["log"] = test::read_text(s.path("mc.log"));
  return m;
}

TEST(Load, OneMcServesFiftyRobotsAt1kHz) { run_fleet("fifty", kFleet, ""); }

// Two loops on one port, each robot's datagrams steered to its shard by the
// kernel (robot id % 2): had any reached the other shard it would be counted
// there as an unknown robot.
TEST(Load, TwoShardsShareOnePortEachRobotServedByItsOwn) {
  const nlohmann::json m = run_fleet("shards", kFleet, "shards: 2\n");
  ASSERT_FALSE(m.empty());
  EXPECT_THAT(m["log"].get<std::string>(), ::testing::HasSubstr("in 2 shards"));
  EXPECT_EQ(m["unrouted"]["unknown_robot"], 0) << m["unrouted"].dump();
  EXPECT_EQ(m["robots"].size(), static_cast<std::size_t>(kFleet));
  for (std::size_t i = 1; i < m["robots"].size(); ++i)
    EXPECT_LT(m["robots"][i - 1]["robot_id"], m["robots"][i]["robot_id"]);  // merged, by id
}

}  // namespace
}  // namespace splitloop
