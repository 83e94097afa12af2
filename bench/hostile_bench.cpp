// The MC under hostile traffic: 50 legitimate robots at 1 kHz (the load of
// support/load.hpp, each with the RC's own link) while another address sends
// 10^6 forged datagrams (captured samples with a wrong tag) and 10^6
// replayed ones (captured samples, sent again). Prints what the MC accepted
// and refused, by reason; the legitimate robots' round-trip p99 without and
// with the flood; and what one refusal costs the MC, measured twice: its
// thread's CPU time per flooded datagram in the run, and McLink's refusal
// alone in a loop (no socket).
//
//   hostile_bench [--quick] [--json FILE]

#include <poll.h>
#include <time.h>

#include <atomic>
#include <fstream>
#include <iostream>
#include <random>

#include "splitloop/link/mc_link.hpp"
#include "splitloop/net/auth.hpp"
#include "splitloop/runtime/mc_runtime.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/scenario/system.hpp"
#include "support/load.hpp"

namespace sl = splitloop;
using sl::TimeNs;
using namespace sl::bench;

namespace {

constexpr int kRobots = 50;

double thread_cpu_s(std::thread& t) {
  clockid_t id;
  pthread_getcpuclockid(t.native_handle(), &id);
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Phase {
  Dist median_p99, worst_p99;
  std::uint64_t replies = 0;
  double mc_cpu_s = 0, seconds = 0;
};

/// Runs the legitimate load for `duration`; the robots' p99 round trips.
Phase measure(Generator& g, std::thread& mc, TimeNs duration) {
  for (auto& r : g.robots) r.rtt = sl::rt::Histogram();
  const double cpu0 = thread_cpu_s(mc);
  const TimeNs t0 = sl::rt::now();
  g.run(duration);
  Phase p;
  p.seconds = sl::to_seconds(sl::rt::now() - t0);
  p.mc_cpu_s = thread_cpu_s(mc) - cpu0;
  std::vector<double> p99;
  for (auto& r : g.robots) {
    p99.push_back(static_cast<double>(r.rtt.percentile(0.99)) / 1e3);
    p.replies += r.rtt.count();
  }
  std::sort(p99.begin(), p99.end());
  p.median_p99.p99_us = p99[p99.size() / 2];
  p.worst_p99.p99_us = p99.back();
  return p;
}

/// McLink's refusal alone, in a session opened by a real handshake with an
/// RcLink: ns per forged (a sample of the session with a wrong tag) or
/// replayed (the session's first sample again) datagram.
double refusal_ns(bool forge) {
  sl::link::Admission admission;
  const sl::net::MacKey psk = fixed_key(3);
  sl::link::McLink mc({1, 3, sl::node::Placement::kSplit, 1000, psk, 5 * sl::kNsPerS});
  sl::link::RcLink rc({1, 3, sl::node::Placement::kSplit, 1000, psk, 100 * sl::kNsPerMs});
  const sl::net::Endpoint from = sl::net::resolve("127.0.0.1:9");
  std::array<std::uint8_t, sl::net::kMaxDatagram> a{}, b{};
  std::size_t len = rc.hello(sl::kNsPerS, true, a);
  sl::net::Sample s;
  sl::net::Command c;
  // HELLO -> COOKIE -> HELLO -> WELCOME
  for (int hop = 0; hop < 4 && len > 0; ++hop) {
    sl::net::Header h;
    const sl::net::WireError e = sl::net::decode_header({a.data(), len}, h);
    if (hop % 2 == 0) {
      len = mc.on_datagram({a.data(), len}, h, e, from, sl::kNsPerS, admission, s, b).answer;
    } else {
      std::size_t reply = 0;
      rc.on_datagram({a.data(), len}, h, e, sl::kNsPerS, c, b, reply);
      len = reply;
    }
    std::swap(a, b);
  }
  const auto feed = [&](std::span<const std::uint8_t> d) {
    sl::net::Header h;
    const sl::net::WireError e = sl::net::decode_header(d, h);
    return mc.on_datagram(d, h, e, from, sl::kNsPerS, admission, s, b);
  };
  const sl::net::Sample sample{1, 1000, sl::Vec3(0.1, 0.2, 0.3), sl::Vec3::Zero(), false};
  len = rc.encode_sample(sample, sl::kNsPerS, a);
  if (!rc.connected() || !feed({a.data(), len}).sample) return -1;  // the session works
  if (forge) {
    const sl::net::Sample next{2, 2000, sample.q, sample.v, false};
    len = rc.encode_sample(next, sl::kNsPerS, a);
    a[len - 1] ^= 0x5A;
  }
  constexpr int kLoops = 200000;
  const TimeNs t0 = sl::rt::now();
  for (int k = 0; k < kLoops; ++k) (void)feed({a.data(), len});
  const double ns = static_cast<double>(sl::rt::now() - t0) / kLoops;
  const auto& got = mc.counters().received;
  const std::uint64_t refused =
      forge ? got.refused[static_cast<std::size_t>(sl::net::WireError::kUnauthenticated)]
            : got.replayed;
  return refused == static_cast<std::uint64_t>(kLoops) ? ns : -1;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse_args(argc, argv, "hostile_bench");
  if (!args.ok) return 2;
  const bool quick = args.quick;
  const std::string& json_path = args.json_path;
  sl::net::crypto_init();
  const std::uint64_t per_kind = quick ? 20000 : 1000000;
  const TimeNs flood_time = quick ? sl::kNsPerS : 20 * sl::kNsPerS;

  // the MC: 50 split robots, one thread, pinned to core 0
  const sl::scenario::Scenario sc = sl::scenario::load_scenario(
      std::string(SPLITLOOP_SOURCE_DIR) + "/config/experiments/split_sin_30ms.yaml",
      {{"network.t_max_ms", "0"}});
  sl::runtime::McRuntimeConfig cfg;
  cfg.bind = "127.0.0.1:0";
  for (int i = 0; i < kRobots; ++i) {
    cfg.robots.push_back(sl::scenario::mc_robot_setup(sc, static_cast<std::uint32_t>(i + 1)));
    cfg.robots.back().psk = fixed_key(3);
  }
  sl::runtime::McRuntime mc(cfg);
  std::atomic<bool> stop{false};
  std::thread server([&] {
    pin(0);
    mc.begin();
    while (!stop.load() && mc.cycle()) {
    }
  });

  // the legitimate load, at SCHED_FIFO where permitted (the flood is not)
  Generator g(kRobots, false, mc.local());
  std::vector<std::vector<std::uint8_t>> captured;
  captured.reserve(20000);
  g.capture = &captured;
  g.capture_max = 20000;
  if (!g.handshake()) {
    std::cerr << "hostile_bench: the robots did not connect\n";
    stop.store(true);
    mc.stop();
    server.join();
    return 1;
  }
  {
    sl::rt::RtSettings rt;
    rt.priority = 80;
    (void)sl::rt::apply(rt);
  }
  const Phase quiet = measure(g, server, flood_time / 2);
  g.capture = nullptr;

  // the flood from another address: forged and replayed copies of those samples
  std::atomic<std::uint64_t> forged{0}, replayed{0};
  std::thread flood([&] {
    pin(1);
    sl::net::UdpSocket sock = sl::net::UdpSocket::bind("127.0.0.1:0");
    std::mt19937_64 rng(7);
    sl::net::SendBatch batch;
    const TimeNs start = sl::rt::now();
    for (std::uint64_t k = 0; k < 2 * per_kind;) {
      for (int b = 0; b < 32 && k < 2 * per_kind; ++b, ++k) {
        std::vector<std::uint8_t> d = captured[rng() % captured.size()];
        if (k % 2 == 0) {
          for (std::size_t i = d.size() - sl::net::kTagSize; i < d.size(); ++i)
            d[i] = static_cast<std::uint8_t>(rng());
          ++forged;
        } else {
          ++replayed;
        }
        std::span<std::uint8_t> slot = batch.next();
        std::copy(d.begin(), d.end(), slot.begin());
        batch.commit(d.size(), mc.local());
      }
      sock.send_batch(batch);
      // pace: the whole flood over flood_time
      const TimeNs due =
          start + static_cast<TimeNs>(static_cast<double>(flood_time) * static_cast<double>(k) /
                                      static_cast<double>(2 * per_kind));
      while (sl::rt::now() < due) std::this_thread::yield();
    }
  });
  const Phase flooded = measure(g, server, flood_time);
  flood.join();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  stop.store(true);
  mc.stop();
  server.join();
  const sl::runtime::McRunResult r = mc.finish();

  std::uint64_t accepted = 0, unauth = 0, replays = 0, other = 0, samples_sent = 0;
  for (const auto& x : r.robots) {
    accepted += x.link.received.accepted;
    unauth +=
        x.link.received.refused[static_cast<std::size_t>(sl::net::WireError::kUnauthenticated)];
    replays += x.link.received.replayed + x.link.received.too_old;
    other +=
        x.link.received.refused_total() - x.link.received.replayed - x.link.received.too_old -
        x.link.received.refused[static_cast<std::size_t>(sl::net::WireError::kUnauthenticated)];
  }
  for (const auto& rb : g.robots) samples_sent += rb.seq;
  const double flood_rate = static_cast<double>(2 * per_kind) / sl::to_seconds(flood_time);
  // what the load generator managed: 1 kHz per robot is its aim, and a
  // single-threaded generator on a 2-core VM falls short of it (said, so that
  // the sample count adds up)
  const double measured_s = quiet.seconds + flooded.seconds;
  const double aimed = kRobots * 1000.0 * measured_s;
  const double extra_cpu = flooded.mc_cpu_s - quiet.mc_cpu_s * flooded.seconds / quiet.seconds;
  const double in_run_ns = 1e9 * extra_cpu / static_cast<double>(2 * per_kind);
  const double forged_ns = refusal_ns(true);
  const double replay_ns = refusal_ns(false);

  std::cout << "hostile traffic at the MC: " << forged.load() << " forged + " << replayed.load()
            << " replayed datagrams in " << sl::to_seconds(flood_time) << " s (" << flood_rate
            << "/s) from another address, while " << kRobots << " robots ran at 1 kHz\n"
            << "  the MC accepted " << accepted << " samples; the robots sent " << samples_sent
            << " (accepted beyond them: " << (accepted > samples_sent ? accepted - samples_sent : 0)
            << "; theirs not accepted, lost at a full socket or late: "
            << (samples_sent > accepted ? samples_sent - accepted : 0) << ")\n  refused: " << unauth
            << " unauthenticated, " << replays << " replayed or too old, " << other << " other\n"
            << "  the load generator sent " << samples_sent << " samples in " << measured_s
            << " s measured, " << 100.0 * static_cast<double>(samples_sent) / aimed << " % of the "
            << aimed << " that " << kRobots << " robots at 1 kHz would (the handshakes and the "
            << "pause between the phases not counted)\n"
            << "  round-trip p99 per robot, median / worst [us]: without the flood "
            << quiet.median_p99.p99_us << " / " << quiet.worst_p99.p99_us << ", with it "
            << flooded.median_p99.p99_us << " / " << flooded.worst_p99.p99_us << " (ratio "
            << flooded.median_p99.p99_us / quiet.median_p99.p99_us << "x)\n"
            << "  MC thread CPU: " << 100 * quiet.mc_cpu_s / quiet.seconds << " % without, "
            << 100 * flooded.mc_cpu_s / flooded.seconds << " % with the flood: " << in_run_ns
            << " ns per flooded datagram (receive included)\n"
            << "  McLink alone: " << forged_ns << " ns per forged, " << replay_ns
            << " ns per replayed datagram\n";
  if (!json_path.empty()) {
    nlohmann::json j = {{"forged", forged.load()},
                        {"replayed", replayed.load()},
                        {"flood_per_s", flood_rate},
                        {"robots", kRobots},
                        {"accepted", accepted},
                        {"samples_sent", samples_sent},
                        {"generator_share_of_1khz", static_cast<double>(samples_sent) / aimed},
                        {"refused_unauthenticated", unauth},
                        {"refused_replayed_or_too_old", replays},
                        {"refused_other", other},
                        {"p99_us_median_quiet", quiet.median_p99.p99_us},
                        {"p99_us_worst_quiet", quiet.worst_p99.p99_us},
                        {"p99_us_median_flood", flooded.median_p99.p99_us},
                        {"p99_us_worst_flood", flooded.worst_p99.p99_us},
                        {"mc_cpu_quiet", quiet.mc_cpu_s / quiet.seconds},
                        {"mc_cpu_flood", flooded.mc_cpu_s / flooded.seconds},
                        {"ns_per_flooded_datagram", in_run_ns},
                        {"mclink_ns_forged", forged_ns},
                        {"mclink_ns_replayed", replay_ns}};
    std::ofstream(json_path) << j.dump(2) << "\n";
  }
  return accepted == samples_sent && unauth >= forged.load() ? 0 : 1;
}
