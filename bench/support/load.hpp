#pragma once
// The load the real-time benchmarks put on an MC: N robots' samples at 1 kHz
// from one thread, each robot with its own RcLink (the RC's handshake,
// session keys and checks, as a real RC has them), and a kernel-timestamped
// round trip per robot; and the small helpers of those programs.

#include <pthread.h>
#include <sched.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "splitloop/net/udp.hpp"
#include "splitloop/node/link.hpp"
#include "splitloop/node/rc_link.hpp"
#include "splitloop/rt/periodic.hpp"

namespace splitloop::bench {

/// The flags of the real-time benchmarks: --quick, --json FILE, and
/// --robots N (realtime_bench: only the capacity point at N robots, once per
/// server, for profiling).
struct Args {
  bool quick = false;
  std::string json_path;
  int robots = 0;
  bool ok = true;
};
inline Args parse_args(int argc, char** argv, const char* program) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--quick") {
      a.quick = true;
    } else if (s == "--json" && i + 1 < argc) {
      a.json_path = argv[++i];
    } else if (s == "--robots" && i + 1 < argc) {
      char* end = nullptr;
      const long n = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || n < 1 || n > 100000) {
        std::fprintf(stderr, "%s: --robots: expected a count from 1 to 100000, found '%s'\n",
                     program, argv[i]);
        a.ok = false;
        return a;
      }
      a.robots = static_cast<int>(n);
    } else {
      std::fprintf(stderr, "%s: expected --quick, --json FILE or --robots N, found '%s'%s\n",
                   program, s.c_str(),
                   s == "--json" ? " without a file" : s == "--robots" ? " without a count" : "");
      a.ok = false;
      return a;
    }
  }
  return a;
}

inline void pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu % static_cast<int>(std::thread::hardware_concurrency()), &set);
  pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

struct Dist {
  double p50_us = 0, p99_us = 0, max_us = 0;
  std::uint64_t count = 0;
};
inline Dist dist(const rt::Histogram& h) {
  return {static_cast<double>(h.percentile(0.5)) / 1e3,
          static_cast<double>(h.percentile(0.99)) / 1e3, static_cast<double>(h.max()) / 1e3,
          h.count()};
}
inline nlohmann::json to_json(const Dist& d) {
  return {{"p50_us", d.p50_us}, {"p99_us", d.p99_us}, {"max_us", d.max_us}, {"count", d.count}};
}
inline std::string text(const Dist& d) {
  std::ostringstream os;
  os.precision(4);
  os << "median " << d.p50_us << " us, p99 " << d.p99_us << " us, max " << d.max_us << " us ("
     << d.count << ")";
  return os.str();
}

inline net::MacKey fixed_key(std::uint8_t seed) {
  net::MacKey k;
  for (std::size_t i = 0; i < k.bytes.size(); ++i)
    k.bytes[i] = static_cast<std::uint8_t>(seed + 7 * i);
  k.present = true;
  return k;
}

/// N robots' worth of samples at 1 kHz from one thread, each robot with its
/// own RcLink (the RC's handshake, session keys and checks, as a real RC
/// has them), and a kernel-timestamped round trip per robot.
struct Generator {
  int n;
  bool raw;
  net::MacKey psk = fixed_key(3);
  net::UdpSocket sock = net::UdpSocket::bind("127.0.0.1:0");
  net::Endpoint server;
  struct Robot {
    std::unique_ptr<node::RcLink> link;
    std::uint64_t seq = 0;
    std::array<TimeNs, 1024> sent{};
    rt::Histogram rtt;
  };
  std::vector<Robot> robots;
  rt::Histogram cycle;
  std::size_t sample_len = 0;
  /// When set, copies of the samples sent go here, up to capture_max.
  std::vector<std::vector<std::uint8_t>>* capture = nullptr;
  std::size_t capture_max = 0;

  Generator(int count, bool raw_mode, net::Endpoint to)
      : n(count), raw(raw_mode), server(to), robots(static_cast<std::size_t>(count)) {
    sock.enable_timestamps();
    for (int i = 0; i < n && !raw; ++i)
      robots[static_cast<std::size_t>(i)].link = std::make_unique<node::RcLink>(
          node::RcLinkConfig{static_cast<std::uint32_t>(i + 1), 3, node::Placement::kSplit, 1000,
                             psk, 100 * kNsPerMs});
  }

  /// Hands one received datagram to its robot's link; the command, if it was one.
  const net::Command* deliver(std::span<const std::uint8_t> d, net::Command& c, std::uint32_t& id) {
    net::Header h;
    const net::WireError e = net::decode_header(d, h);
    if (e != net::WireError::kNone || h.robot_id < 1 || h.robot_id > static_cast<std::uint32_t>(n))
      return nullptr;
    id = h.robot_id;
    std::array<std::uint8_t, net::kMaxDatagram> reply{};
    std::size_t reply_len = 0;
    const auto ev = robots[id - 1].link->on_datagram(d, h, e, rt::now(), c, reply, reply_len);
    if (reply_len > 0) sock.send_to({reply.data(), reply_len}, server);
    return ev == node::RcLink::Event::kCommand ? &c : nullptr;
  }

  bool handshake() {
    if (raw) return true;
    std::array<std::uint8_t, net::kMaxDatagram> buf{};
    net::Command c;
    for (const TimeNs until = rt::now() + 5 * kNsPerS; rt::now() < until;) {
      int pending = 0;
      for (Robot& r : robots) {
        if (r.link->connected()) continue;
        ++pending;
        if (const std::size_t len = r.link->hello(rt::now(), true, buf); len > 0)
          sock.send_to({buf.data(), len}, server);
      }
      if (pending == 0) return true;
      net::Endpoint from;
      for (const TimeNs wait = rt::now() + 10 * kNsPerMs; rt::now() < wait;) {
        const long got = sock.receive(buf, from);
        std::uint32_t id = 0;
        if (got > 0) deliver({buf.data(), static_cast<std::size_t>(got)}, c, id);
      }
    }
    return false;
  }

  void run(TimeNs duration) {
    pin(1);
    net::SendBatch out;
    net::RecvBatch in;
    rt::PeriodicTask task(kNsPerMs);
    const TimeNs end = rt::now() + duration, warm = rt::now() + 200 * kNsPerMs;
    net::Sample s{0, 0, Vec3(0.1, 0.2, 0.3), Vec3(0.4, 0.5, 0.6)};
    net::Command c;
    while (rt::now() < end) {
      task.wait();
      const TimeNs t0 = rt::now();
      for (int i = 0; i < n; ++i) {
        Robot& r = robots[static_cast<std::size_t>(i)];
        std::span<std::uint8_t> slot = out.next();
        if (slot.empty()) {
          sock.send_batch(out);
          slot = out.next();
        }
        s.seq = ++r.seq;
        std::size_t len;
        if (raw) {
          len = sample_len;
          const auto id = static_cast<std::uint32_t>(i + 1);
          std::memcpy(slot.data(), &id, 4);
          std::memcpy(slot.data() + 4, &s.seq, 8);
        } else {
          len = r.link->encode_sample(s, t0, slot);
          sample_len = len;
          if (capture && capture->size() < capture_max)
            capture->emplace_back(slot.begin(), slot.begin() + static_cast<long>(len));
        }
        r.sent[r.seq % 1024] = node::realtime_now();
        out.commit(len, server);
      }
      sock.send_batch(out);
      // replies
      for (int got; (got = sock.receive_batch(in)) > 0;) {
        for (int k = 0; k < got; ++k) {
          const std::span<const std::uint8_t> d = in.datagram(k);
          std::uint32_t id = 0;
          std::uint64_t seq = 0;
          if (raw) {
            std::memcpy(&id, d.data(), 4);
            std::memcpy(&seq, d.data() + 4, 8);
          } else if (const net::Command* cmd = deliver(d, c, id)) {
            seq = cmd->sample_seq;
          } else {
            continue;
          }
          if (id < 1 || id > static_cast<std::uint32_t>(n)) continue;
          Robot& r = robots[id - 1];
          if (in.arrival(k) > 0 && rt::now() > warm && r.seq - seq < 1000)
            r.rtt.add(in.arrival(k) - r.sent[seq % 1024]);
        }
        if (got < net::RecvBatch::kCapacity) break;
      }
      cycle.add(rt::now() - t0);
      task.done();
    }
  }
};

}  // namespace splitloop::bench
