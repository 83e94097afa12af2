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

#include "splitloop/link/rc_link.hpp"
#include "splitloop/net/udp.hpp"
#include "splitloop/rt/periodic.hpp"
#include "splitloop/runtime/transport.hpp"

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
                   s == "--json"     ? " without a file"
                   : s == "--robots" ? " without a count"
                                     : "");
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

/// Robots first..first+n-1, their samples at 1 kHz from one thread, each
/// robot with its own RcLink (the RC's handshake, session keys and checks,
/// as a real RC has them), and a kernel-timestamped round trip per robot.
///
/// `raw`: the same datagrams to a raw echo peer, so that both servers meet
/// the same load: each sample encoded and tagged under a key the generator
/// holds, each reply's MAC computed as a verification would (against
/// nothing: the echo's bytes carry no valid tag) and its header decoded. The
/// generator's own work is then the same in both modes, and a capacity
/// figure compares the servers, not two different load generators.
struct Generator {
  int n;
  bool raw;
  std::uint32_t first = 1;
  net::MacKey psk = fixed_key(3);
  net::MacKey raw_key;
  net::UdpSocket sock = net::UdpSocket::bind("127.0.0.1:0");
  net::Endpoint server;
  struct Robot {
    std::unique_ptr<link::RcLink> link;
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

  Generator(int count, bool raw_mode, net::Endpoint to, std::uint32_t first_id = 1)
      : n(count),
        raw(raw_mode),
        first(first_id),
        server(to),
        robots(static_cast<std::size_t>(count)) {
    sock.enable_timestamps();
    raw_key = fixed_key(5);
    net::prepare_mac(raw_key);  // as a session key is
    for (int i = 0; i < n && !raw; ++i)
      robots[static_cast<std::size_t>(i)].link = std::make_unique<link::RcLink>(
          link::RcLinkConfig{first + static_cast<std::uint32_t>(i), 3, node::Placement::kSplit,
                             1000, psk, 100 * kNsPerMs});
  }

  Robot* robot(std::uint32_t id) {
    return id >= first && id < first + static_cast<std::uint32_t>(n) ? &robots[id - first]
                                                                     : nullptr;
  }

  /// Hands one received datagram to its robot's link; the command, if it was one.
  const net::Command* deliver(std::span<const std::uint8_t> d, net::Command& c, std::uint32_t& id) {
    net::Header h;
    const net::WireError e = net::decode_header(d, h);
    Robot* r = e == net::WireError::kNone ? robot(h.robot_id) : nullptr;
    if (!r) return nullptr;
    id = h.robot_id;
    std::array<std::uint8_t, net::kMaxDatagram> reply{};
    std::size_t reply_len = 0;
    const auto ev = r->link->on_datagram(d, h, e, rt::now(), c, reply, reply_len);
    if (reply_len > 0) sock.send_to({reply.data(), reply_len}, server);
    return ev == link::RcLink::Event::kCommand ? &c : nullptr;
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

  /// The sample of robot `index` now, into `slot`: its size.
  std::size_t encode(int index, const net::Sample& s, TimeNs now, std::span<std::uint8_t> slot) {
    Robot& r = robots[static_cast<std::size_t>(index)];
    if (!raw) return r.link->encode_sample(s, now, slot);
    net::Header h;
    h.joints = 3;
    h.robot_id = first + static_cast<std::uint32_t>(index);
    h.session = 1;
    h.seq = s.seq;
    h.send_time = now;
    return net::encode_sample(h, s, raw_key, slot);
  }

  /// The sample a reply answers (0: none): the MC's command through the
  /// robot's link; the echo's header read and its tag computed (not trusted).
  std::uint64_t answered(std::span<const std::uint8_t> d, net::Command& c, std::uint32_t& id) {
    if (!raw) {
      const net::Command* cmd = deliver(d, c, id);
      return cmd ? cmd->sample_seq : 0;
    }
    // the echo cut the sample to a model term's size: its header is intact,
    // its size and tag are not what a decoder accepts, so read the fields
    if (d.size() < 36 + net::kTagSize) return 0;
    std::array<std::uint8_t, net::kTagSize> tag;
    net::mac(raw_key, d.first(d.size() - net::kTagSize), tag);
    benchmark_keep(tag);
    std::uint64_t seq = 0;
    std::memcpy(&id, d.data() + 8, sizeof id);  // little-endian, as this machine
    std::memcpy(&seq, d.data() + 20, sizeof seq);
    return seq;
  }
  static void benchmark_keep(const std::array<std::uint8_t, net::kTagSize>& t) {
    asm volatile("" : : "r"(t.data()) : "memory");
  }

  void run(TimeNs duration, int cpu = 1) {
    if (cpu >= 0) pin(cpu);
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
        s.t_sample = t0;
        const std::size_t len = encode(i, s, t0, slot);
        sample_len = len;
        if (capture && capture->size() < capture_max)
          capture->emplace_back(slot.begin(), slot.begin() + static_cast<long>(len));
        r.sent[r.seq % 1024] = rt::realtime_now();
        out.commit(len, server);
      }
      sock.send_batch(out);
      // replies
      for (int got; (got = sock.receive_batch(in)) > 0;) {
        for (int k = 0; k < got; ++k) {
          std::uint32_t id = 0;
          const std::uint64_t seq = answered(in.datagram(k), c, id);
          Robot* r = seq > 0 ? robot(id) : nullptr;
          if (!r) continue;
          if (in.arrival(k) > 0 && rt::now() > warm && r->seq - seq < 1000)
            r->rtt.add(in.arrival(k) - r->sent[seq % 1024]);
        }
        if (got < net::RecvBatch::kCapacity) break;
      }
      cycle.add(rt::now() - t0);
      task.done();
    }
  }
};

}  // namespace splitloop::bench
