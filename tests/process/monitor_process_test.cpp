// Watching a running MC and RC the way an operator does: `splitloop mc
// --metrics` and `splitloop rc --metrics --plotjuggler` as real processes,
// scraped twice over HTTP while they run (every figure a scraper reads is
// in the exposition format and moves as the run does), and the RC's state
// stream read from a UDP socket as PlotJuggler would.

#include <nlohmann/json.hpp>

#include "process/fault_support.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/rt/periodic.hpp"
#include "support/prometheus_text.hpp"

// last: it includes <resolv.h>, whose `_res` macro breaks Eigen's headers
#include <httplib.h>

namespace splitloop {
namespace {

test::Exposition scrape(int port) {
  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(2, 0);
  const auto res = client.Get("/metrics");
  if (!res) throw Error(cat("scrape of port ", port, ": ", httplib::to_string(res.error())));
  test::Exposition e(res->body);
  for (const auto& err : e.errors) ADD_FAILURE() << err;
  return e;
}

TEST(Monitoring, MetricsOfBothSidesAndTheStateStreamWhileTheyRun) {
  test::Scratch s("monitoring");
  const int port = test::free_port(), mc_metrics = test::free_port(),
            rc_metrics = test::free_port();
  const std::string o = "duration_s=4;settling_s=1;network.t_max_ms=0;" + test::kWideWatchdog;
  const std::string scenario = test::scenario_file("split_sin_30ms.yaml");
  s.write("mc.yaml", test::mc_yaml(s, port, scenario, o));
  s.write("rc.yaml", test::rc_yaml(s, port, 0, scenario, o));
  net::UdpSocket plotjuggler = net::UdpSocket::bind("127.0.0.1:0");
  auto mc = std::make_unique<test::Child>(
      std::vector<std::string>{test::kBin, "mc", "--config", s.path("mc.yaml"), "--metrics",
                               "127.0.0.1:" + std::to_string(mc_metrics)},
      s.path("mc.log"));
  ASSERT_TRUE(test::wait_for_file(s.path("mc.address"), 5)) << test::read_text(s.path("mc.log"));
  auto rc = std::make_unique<test::Child>(
      std::vector<std::string>{test::kBin, "rc", "--config", s.path("rc.yaml"), "--metrics",
                               "127.0.0.1:" + std::to_string(rc_metrics), "--plotjuggler",
                               plotjuggler.local().text(), "--plotjuggler-hz", "100"},
      s.path("rc.log"));

  // the state stream, read while the run goes on
  std::vector<nlohmann::json> states;
  std::array<std::uint8_t, 4096> buf{};
  net::Endpoint from;
  const auto read_stream = [&](TimeNs for_ns) {
    for (const TimeNs until = rt::now() + for_ns; rt::now() < until;) {
      const long n = plotjuggler.receive(buf, from);
      if (n > 0)
        states.push_back(nlohmann::json::parse(std::string(buf.begin(), buf.begin() + n)));
      else
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  };
  read_stream(1500 * kNsPerMs);
  const TimeNs before = rt::now();
  const test::Exposition mc1 = scrape(mc_metrics), rc1 = scrape(rc_metrics);
  read_stream(1000 * kNsPerMs);
  const test::Exposition mc2 = scrape(mc_metrics), rc2 = scrape(rc_metrics);
  const double scraped_ms = static_cast<double>(rt::now() - before) * 1e-6;
  ASSERT_EQ(rc->wait(), 0) << test::read_text(s.path("rc.log"));
  mc->signal(SIGTERM);
  EXPECT_EQ(mc->wait(), 0) << test::read_text(s.path("mc.log"));
  EXPECT_THAT(test::read_text(s.path("mc.log")),
              ::testing::HasSubstr("metrics at http://127.0.0.1:" + std::to_string(mc_metrics)));
  const nlohmann::json rc_run = test::read_json(s.path("rc/summary.json"));
  const nlohmann::json mc_run = test::read_json(s.path("mc/mc.json"));
  const node::RunLog log = results::read_csv(s.path("rc/log.csv"));
  const std::vector<test::Trip> stalls =
      test::machine_trips(rc_run, log, &mc_run, test::kWideStaleMs);

  const std::string accepted =
      R"(splitloop_mc_datagrams_received_total{robot="1",fate="accepted"})";
  const std::string commands =
      R"(splitloop_rc_datagrams_received_total{robot="1",fate="accepted"})";
  const std::string rtt = R"(splitloop_rc_round_trip_seconds_count{robot="1"})";
  const std::string cycles = "splitloop_mc_loop_cycles_total";
  std::cout << "[ measured ] over " << scraped_ms << " ms of the run: MC accepted "
            << mc2.at(accepted) - mc1.at(accepted) << " samples, the RC "
            << rc2.at(commands) - rc1.at(commands) << " commands, " << rc2.at(rtt) - rc1.at(rtt)
            << " round trips ("
            << rc2.at(R"(splitloop_rc_round_trip_seconds_bucket{robot="1",le="0.001"})") << " of "
            << rc2.at(rtt) << " under 1 ms in all); MC loop " << mc2.at(cycles) - mc1.at(cycles)
            << " cycles; " << states.size() << " state datagrams in 2.5 s\n";
  // every figure moves as the run does, and no faster than a 1 kHz loop can
  // (publishing lags by a few periods; how many per second is the machine's)
  for (const auto& [a, b, key] :
       {std::tuple{&mc1, &mc2, accepted}, std::tuple{&rc1, &rc2, commands},
        std::tuple{&rc1, &rc2, rtt}, std::tuple{&mc1, &mc2, cycles}}) {
    EXPECT_GT(b->at(key) - a->at(key), 0) << key;
    EXPECT_LE(b->at(key) - a->at(key), scraped_ms + 20) << key;
  }
  // what was scraped is what the run then recorded, up to that moment
  EXPECT_LE(mc2.at(accepted), mc_run["robots"][0]["samples"].get<double>());
  EXPECT_LE(rc2.at(commands), rc_run["received"]["accepted"].get<double>());
  // each round trip answers a command accepted: exactly so in the run's own
  // record; a scrape reads each family as the loop last published it, and
  // the loop may publish between two families (a period's commands apart)
  EXPECT_LE(rc_run["round_trip"]["count"].get<double>(),
            rc_run["received"]["accepted"].get<double>());
  EXPECT_LE(rc2.at(rtt), rc2.at(commands) + 5);
  EXPECT_EQ(mc2.at(R"(splitloop_mc_session_active{robot="1"})"), 1);
  if (stalls.empty()) {
    EXPECT_EQ(rc2.at(R"(splitloop_rc_safe_state{robot="1"})"), 0);
  }
  test::expect_sessions(nlohmann::json(rc2.at(R"(splitloop_rc_sessions_total{robot="1"})")), 1,
                        stalls, "the RC's metrics");
  EXPECT_EQ(rc2.at(R"(splitloop_rc_datagrams_received_total{robot="1",fate="refused"})"),
            rc2.at(R"(splitloop_rc_datagrams_refused_total{robot="1",reason="wrong_session"})"));

  // states in order, tracking the sinusoid, from the run's first period
  // (where the largest error often is), at most 100 a second
  ASSERT_FALSE(states.empty());
  EXPECT_LE(states.size(), 2500 / 10 + 5);
  EXPECT_EQ(states.front()["timestamp"], 0.0);
  double last = -1, worst = 0;
  for (const auto& j : states) {
    ASSERT_TRUE(j.contains("robot_1")) << j.dump();
    const double t = j["timestamp"];
    EXPECT_GT(t, last);
    last = t;
    ASSERT_EQ(j["robot_1"]["q"].size(), 3u);
    if (test::in_trip(stalls, t, 1.2)) continue;
    for (const auto& e : j["robot_1"]["error_deg"])
      worst = std::max(worst, std::abs(e.get<double>()));
    EXPECT_EQ(j["robot_1"]["safe"], 0);
  }
  EXPECT_LT(worst, 1.0);
}

}  // namespace
}  // namespace splitloop
