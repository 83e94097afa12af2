// What the monitor module publishes, read back the way its consumers read
// it: the Prometheus text parsed line by line against the exposition
// format (families with one HELP and TYPE before their samples, label
// syntax, cumulative buckets ending in +Inf = count), served over real
// HTTP (cpp-httplib's client); a robot's state never torn between periods;
// the PlotJuggler datagrams parsed as JSON from a real UDP socket.

#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "splitloop/core/error.hpp"
#include "splitloop/monitor/metrics_server.hpp"
#include "splitloop/monitor/prometheus.hpp"
#include "splitloop/monitor/state_stream.hpp"
#include "splitloop/runtime/transport.hpp"
#include "support/prometheus_text.hpp"
#include "support/test_support.hpp"

// last: it includes <resolv.h>, whose `_res` macro breaks Eigen's headers
#include <httplib.h>

namespace splitloop::monitor {
namespace {

using ::testing::HasSubstr;

TEST(Prometheus, McFiguresAsPublishedInTheTextFormat) {
  runtime::McLive live(2);
  live.robots[0].robot_id = 7;
  live.robots[1].robot_id = 8;
  link::ReceiveCounters c;
  c.accepted = 42;
  c.handshakes = 2;
  c.refused[static_cast<std::size_t>(net::WireError::kBadFlags)] = 3;
  c.wrong_type = 5;
  live.robots[0].received.publish(c);
  runtime::McRobotCounters counters;       // the runtime publishes whole structs
  counters.commands_sent = 1234567890123;  // counts print exactly
  live.robots[0].robot.publish(counters);
  counters = {};
  counters.session_active = 1;
  live.robots[1].robot.publish(counters);
  rt::Histogram h;
  for (TimeNs d : {5'000, 30'000, 2'000'000, 300'000'000}) h.add(d);
  live.robots[0].service.publish(h);
  link::ReceiveCounters unrouted;
  unrouted.unknown_robot = 9;
  live.unrouted.publish(unrouted);

  const test::Exposition e(prometheus_text(live));
  for (const auto& err : e.errors) ADD_FAILURE() << err;
  EXPECT_EQ(e.at(R"(splitloop_mc_datagrams_received_total{robot="7",fate="accepted"})"), 42);
  EXPECT_EQ(e.at(R"(splitloop_mc_datagrams_received_total{robot="7",fate="handshakes"})"), 2);
  EXPECT_EQ(e.at(R"(splitloop_mc_datagrams_received_total{robot="7",fate="refused"})"), 8);
  EXPECT_EQ(e.at(R"(splitloop_mc_datagrams_refused_total{robot="7",reason="bad-flags"})"), 3);
  EXPECT_EQ(e.at(R"(splitloop_mc_datagrams_refused_total{robot="7",reason="wrong_type"})"), 5);
  EXPECT_EQ(e.at(R"(splitloop_mc_datagrams_refused_total{robot="8",reason="wrong_type"})"), 0);
  EXPECT_EQ(e.at(R"(splitloop_mc_datagrams_refused_total{robot="none",reason="unknown_robot"})"),
            9);
  EXPECT_EQ(e.at(R"(splitloop_mc_commands_sent_total{robot="7"})"), 1234567890123.0);
  EXPECT_EQ(e.at(R"(splitloop_mc_session_active{robot="8"})"), 1);
  EXPECT_EQ(e.types.at("splitloop_mc_session_active"), "gauge");
  EXPECT_EQ(e.types.at("splitloop_mc_service_seconds"), "histogram");
  // cumulative buckets: 5 us, 30 us, 2 ms, 300 ms
  const auto bucket = [&](const std::string& le) {
    return e.at(R"(splitloop_mc_service_seconds_bucket{robot="7",le=")" + le + "\"}");
  };
  EXPECT_EQ(bucket("1e-05"), 1);
  EXPECT_EQ(bucket("2.5e-05"), 1);
  EXPECT_EQ(bucket("5e-05"), 2);
  EXPECT_EQ(bucket("0.001"), 2);
  EXPECT_EQ(bucket("0.0025"), 3);
  EXPECT_EQ(bucket("0.1"), 3);
  EXPECT_EQ(bucket("+Inf"), 4);
  EXPECT_EQ(e.at(R"(splitloop_mc_service_seconds_count{robot="7"})"), 4);
  EXPECT_NEAR(e.at(R"(splitloop_mc_service_seconds_sum{robot="7"})"), 0.302035, 1e-9);
  EXPECT_EQ(e.at(R"(splitloop_mc_service_seconds_count{robot="8"})"), 0);
  EXPECT_EQ(e.types.at("splitloop_mc_loop_deadline_misses_total"), "counter");
}

// A sharded MC: one exposition with every shard's robots, each shard's loop
// and unrouted datagrams labelled by shard (families still appear once).
TEST(Prometheus, ShardsOfOneMcInOneExposition) {
  runtime::McLive a(1), b(1);
  a.robots[0].robot_id = 2;
  b.robots[0].robot_id = 3;
  runtime::McRobotCounters counters;
  counters.samples = 10;
  a.robots[0].robot.publish(counters);
  counters.samples = 20;
  b.robots[0].robot.publish(counters);
  rt::CycleStats loop;
  loop.cycles = 5;
  b.loop.publish(loop);
  link::ReceiveCounters unrouted;
  unrouted.unknown_robot = 4;
  b.unrouted.publish(unrouted);
  const test::Exposition e(prometheus_text(std::vector<const runtime::McLive*>{&a, &b}));
  for (const auto& err : e.errors) ADD_FAILURE() << err;
  EXPECT_EQ(e.at(R"(splitloop_mc_samples_total{robot="2"})"), 10);
  EXPECT_EQ(e.at(R"(splitloop_mc_samples_total{robot="3"})"), 20);
  EXPECT_EQ(e.at(R"(splitloop_mc_loop_cycles_total{shard="0"})"), 0);
  EXPECT_EQ(e.at(R"(splitloop_mc_loop_cycles_total{shard="1"})"), 5);
  EXPECT_EQ(
      e.at(
          R"(splitloop_mc_datagrams_refused_total{robot="none",shard="1",reason="unknown_robot"})"),
      4);
}

TEST(Prometheus, RcFiguresAsPublishedInTheTextFormat) {
  runtime::RcLive live(1);
  live.robots[0].robot_id = 3;
  runtime::RcRobotCounters counters;
  counters.safe_state = 1;
  counters.handovers_begun = 1;
  live.robots[0].robot.publish(counters);
  node::SafetyCounters safety;
  safety.trips = 2;
  live.robots[0].safety.publish(safety);
  rt::CycleStats loop;
  loop.cycles = 1000;
  loop.overruns = 4;
  loop.wakeup.add(60'000);
  live.loop.publish(loop);
  const test::Exposition e(prometheus_text(live));
  for (const auto& err : e.errors) ADD_FAILURE() << err;
  EXPECT_EQ(e.at(R"(splitloop_rc_safety_trips_total{robot="3"})"), 2);
  EXPECT_EQ(e.at(R"(splitloop_rc_safe_state{robot="3"})"), 1);
  EXPECT_EQ(e.types.at("splitloop_rc_safe_state"), "gauge");
  EXPECT_EQ(e.at(R"(splitloop_rc_handovers_begun_total{robot="3"})"), 1);
  // one family per row of each of the robot's tables
  for (const auto& row : CounterTable<node::RcCounters>::rows)
    EXPECT_EQ(e.at("splitloop_rc_" + std::string(row.name) + "_total{robot=\"3\"}"), 0) << row.name;
  for (const auto& row : CounterTable<link::RcLinkCounters>::rows)
    EXPECT_EQ(e.types.at("splitloop_rc_" + std::string(row.name) + "_total"), "counter")
        << row.name;
  EXPECT_EQ(e.at("splitloop_rc_loop_cycles_total"), 1000);
  EXPECT_EQ(e.at("splitloop_rc_loop_deadline_misses_total"), 4);
  EXPECT_EQ(e.at(R"(splitloop_rc_loop_wakeup_seconds_bucket{le="5e-05"})"), 0);
  EXPECT_EQ(e.at(R"(splitloop_rc_loop_wakeup_seconds_bucket{le="0.0001"})"), 1);
}

// The writer publishes snapshots whose every field is the same number; a
// reader that ever sees two different numbers in one snapshot saw a torn one.
TEST(LiveState, AReaderNeverSeesHalfAPeriod) {
  runtime::LiveState state;
  runtime::StateSnapshot probe;
  EXPECT_FALSE(state.read(probe));  // nothing published yet
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    runtime::StateSnapshot s;
    s.n = kMaxJoints;
    for (int k = 1; !stop.load(); ++k) {
      s.t = k;
      s.command_age_ms = k;
      for (std::size_t i = 0; i < kMaxJoints; ++i) s.q[i] = s.v[i] = s.q_ref[i] = s.u[i] = k;
      s.has_u = k % 2 == 0;  // the flag travels with its period too
      state.publish(s);
      // a breath between writes (the loop writes once a period): a writer
      // that never pauses starves every reader under a sanitizer's slowdown
      for (const TimeNs t = rt::now() + 2 * kNsPerUs; rt::now() < t;) {
      }
    }
  });
  std::uint64_t reads = 0, torn = 0;
  double last = 0;
  bool monotonic = true;
  for (const TimeNs until = rt::now() + 300 * kNsPerMs; rt::now() < until;) {
    runtime::StateSnapshot s;
    if (!state.read(s)) continue;
    ++reads;
    for (std::size_t i = 0; i < kMaxJoints; ++i)
      torn += s.q[i] != s.t || s.v[i] != s.t || s.q_ref[i] != s.t || s.u[i] != s.t ||
              s.command_age_ms != s.t || s.has_u != (static_cast<long>(s.t) % 2 == 0);
    monotonic = monotonic && s.t >= last;
    last = s.t;
  }
  stop.store(true);
  writer.join();
  std::cout << "[ measured ] " << reads << " reads beside a writer, " << torn << " torn\n";
  EXPECT_GT(reads, 1000u);
  EXPECT_EQ(torn, 0u);
  EXPECT_TRUE(monotonic);
}

TEST(MetricsServer, ServesWhatRenderReturnsOverHttp) {
  std::atomic<int> calls{0};
  MetricsServer server("127.0.0.1:0", [&] { return "x_total " + std::to_string(++calls) + "\n"; });
  const std::string at = server.local().text();
  httplib::Client client("127.0.0.1", std::stoi(at.substr(at.rfind(':') + 1)));
  auto first = client.Get("/metrics");
  ASSERT_TRUE(first) << httplib::to_string(first.error());
  EXPECT_EQ(first->status, 200);
  EXPECT_EQ(first->body, "x_total 1\n");
  EXPECT_THAT(first->get_header_value("Content-Type"), HasSubstr("version=0.0.4"));
  auto second = client.Get("/metrics");
  ASSERT_TRUE(second);
  EXPECT_EQ(second->body, "x_total 2\n");  // rendered at each request
  auto missing = client.Get("/nothing");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  EXPECT_EQ(server.requests(), 2u);
}

TEST(MetricsServer, AnAddressItCannotHaveIsNamed) {
  MetricsServer first("127.0.0.1:0", [] { return std::string(); });
  const std::string taken = first.local().text();
  EXPECT_THAT(test::error_of([&] { MetricsServer again(taken, [] { return std::string(); }); }),
              HasSubstr(taken));
  EXPECT_THAT(test::error_of([] { MetricsServer bad("localhost", [] { return std::string(); }); }),
              HasSubstr("localhost"));
}

TEST(StateStream, EachRobotsStateAsPlotJugglerJson) {
  runtime::RcLive live(2);
  live.robots[0].robot_id = 1;
  live.robots[1].robot_id = 2;
  net::UdpSocket sink = net::UdpSocket::bind("127.0.0.1:0");
  StateStream stream(live, sink.local().text(), 200);
  runtime::StateSnapshot s;
  s.n = 3;
  std::map<std::uint32_t, std::vector<double>> stamps;
  std::array<std::uint8_t, 4096> buf{};
  net::Endpoint from;
  for (int k = 1; k <= 40; ++k) {
    for (std::size_t r = 0; r < 2; ++r) {
      s.t = 0.01 * k;
      s.q = {0.1 * k, 0.2, 0.3};
      s.v = {-1, -2, -3.0 * static_cast<double>(r)};
      s.q_ref = {0.1 * k + 0.001, 0.2, 0.3};
      s.u = {1, 2, static_cast<double>(r)};
      s.command_age_ms = 0.5;
      s.safe = r == 1;
      live.robots[r].state.publish(s);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    for (long n; (n = sink.receive(buf, from)) > 0;) {
      const auto j = nlohmann::json::parse(std::string(buf.begin(), buf.begin() + n));
      ASSERT_TRUE(j.contains("timestamp")) << j.dump();
      for (std::uint32_t id : {1u, 2u}) {
        const std::string key = "robot_" + std::to_string(id);
        if (!j.contains(key)) continue;
        const auto& r = j[key];
        ASSERT_EQ(r["q"].size(), 3u);
        EXPECT_NEAR(r["error_deg"][0].get<double>(), 0.001 * 180 / M_PI, 1e-9);
        EXPECT_EQ(r["u"][2], id - 1);
        EXPECT_EQ(r["v"][1], -2);
        EXPECT_EQ(r["v"][2], -3.0 * (id - 1));
        EXPECT_EQ(r["safe"], id == 2 ? 1 : 0);
        stamps[id].push_back(j["timestamp"]);
      }
    }
  }
  for (std::uint32_t id : {1u, 2u}) {
    ASSERT_GT(stamps[id].size(), 10u) << "robot " << id;
    EXPECT_TRUE(std::is_sorted(stamps[id].begin(), stamps[id].end()));
    // a state is sent once: no two datagrams of a robot share a timestamp
    EXPECT_EQ(std::set<double>(stamps[id].begin(), stamps[id].end()).size(), stamps[id].size());
  }
  EXPECT_THAT(test::error_of([&] { StateStream bad(live, "127.0.0.1:1", 0); }),
              HasSubstr("between 0 and 1000 Hz"));
}

}  // namespace
}  // namespace splitloop::monitor
