#pragma once
// The capacity harness of realtime_bench: N robots at 1 kHz against a server
// (the splitloop MC, or a raw batched UDP echo as its peer), the robots split
// between generator threads; a point holds when every robot's round-trip p99
// is under 1 ms and no more than 1 % of the replies are missing.

#include <poll.h>
#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "splitloop/runtime/mc_runtime.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/scenario/system.hpp"
#include "support/load.hpp"

namespace splitloop::bench {

/// Raw batched echo server (the peer): every datagram back to its sender,
/// cut to the size of a model term. `busy`: spin instead of ppoll, as the
/// MC's busy_poll does.
inline void echo_server(net::UdpSocket& sock, std::atomic<bool>& stop, std::size_t reply_len,
                        bool busy) {
  pin(0);
  net::RecvBatch in;
  net::SendBatch out;
  pollfd pfd{sock.fd(), POLLIN, 0};
  while (!stop.load(std::memory_order_relaxed)) {
    if (!busy) {
      timespec ts{0, 1'000'000};
      ::ppoll(&pfd, 1, &ts, nullptr);
    }
    for (int got; (got = sock.receive_batch(in)) > 0;) {
      for (int k = 0; k < got; ++k) {
        std::span<std::uint8_t> slot = out.next();
        const std::span<const std::uint8_t> d = in.datagram(k);
        std::memcpy(slot.data(), d.data(), std::min(d.size(), reply_len));
        out.commit(reply_len, in.source(k));
      }
      sock.send_batch(out);
      if (got < net::RecvBatch::kCapacity) break;
    }
  }
}

struct CapacityPoint {
  int robots = 0;
  double worst_p99_us = 0, median_p99_us = 0, generator_p99_us = 0;
  std::uint64_t replies = 0, expected = 0;
};

/// How a capacity point is served and loaded.
struct CapacitySetup {
  bool raw = false;    // the raw echo peer instead of the MC
  bool busy = false;   // the server spins instead of sleeping in ppoll
  int generators = 1;  // load-generator threads (robots split between them)
  std::string name() const {
    return std::string(raw ? "raw echo" : "splitloop MC") + (busy ? ", busy-polling" : "") + ", " +
           std::to_string(generators) + " generator thread" + (generators > 1 ? "s" : "");
  }
};

inline CapacityPoint capacity_point(int n, const CapacitySetup& setup, TimeNs duration) {
  CapacityPoint pt;
  pt.robots = n;
  std::atomic<bool> stop{false};
  std::unique_ptr<runtime::McRuntime> mc;
  net::UdpSocket echo;
  std::thread server;
  net::Endpoint to;
  if (setup.raw) {
    echo = net::UdpSocket::bind("127.0.0.1:0");
    to = echo.local();
    server = std::thread([&] {
      pthread_setname_np(pthread_self(), "echo");
      echo_server(echo, stop, 36 + 8 + 8 + 24 + 16, setup.busy);
    });
  } else {
    const scenario::Scenario sc = scenario::load_scenario(
        std::string(SPLITLOOP_SOURCE_DIR) + "/config/experiments/split_sin_30ms.yaml",
        {{"network.t_max_ms", "0"}});
    runtime::McRuntimeConfig cfg;
    cfg.bind = "127.0.0.1:0";
    cfg.busy_poll = setup.busy;
    for (int i = 0; i < n; ++i) {
      cfg.robots.push_back(scenario::mc_robot_setup(sc, static_cast<std::uint32_t>(i + 1)));
      cfg.robots.back().psk = fixed_key(3);
    }
    mc = std::make_unique<runtime::McRuntime>(cfg);
    to = mc->local();
    server = std::thread([&] {
      pthread_setname_np(pthread_self(), "mc");
      pin(0);
      mc->begin();
      while (!stop.load() && mc->cycle()) {
      }
    });
  }
  // robots split between the generator threads, each with its own socket
  std::vector<std::unique_ptr<Generator>> gens;
  const int k_gen = std::max(1, std::min(setup.generators, n));
  for (int k = 0, first = 1; k < k_gen; ++k) {
    const int count = n / k_gen + (k < n % k_gen ? 1 : 0);
    gens.push_back(
        std::make_unique<Generator>(count, setup.raw, to, static_cast<std::uint32_t>(first)));
    first += count;
  }
  bool connected = true;
  for (auto& g : gens) connected = connected && g->handshake();
  if (connected) {
    std::vector<std::thread> threads;
    for (auto& g : gens)
      threads.emplace_back([&g, &setup, duration] {
        pthread_setname_np(pthread_self(), "generator");
        // one generator: the other core; several: wherever the scheduler finds room
        g->run(duration, setup.generators == 1 ? 1 : -1);
      });
    for (auto& t : threads) t.join();
  }
  stop.store(true);
  if (mc) mc->stop();
  server.join();
  if (!connected) {
    pt.worst_p99_us = -1;
    return pt;
  }
  std::vector<double> p99;
  rt::Histogram cycles;
  for (auto& g : gens) {
    for (auto& r : g->robots) {
      p99.push_back(static_cast<double>(r.rtt.percentile(0.99)) / 1e3);
      pt.replies += r.rtt.count();
    }
    cycles.merge(g->cycle);
  }
  std::sort(p99.begin(), p99.end());
  pt.worst_p99_us = p99.back();
  pt.median_p99_us = p99[p99.size() / 2];
  pt.generator_p99_us = static_cast<double>(cycles.percentile(0.99)) / 1e3;
  pt.expected = static_cast<std::uint64_t>(n) *
                static_cast<std::uint64_t>((duration - 200 * kNsPerMs) / kNsPerMs);
  return pt;
}

inline void print_point(const CapacitySetup& setup, const CapacityPoint& p, bool ok) {
  std::cout << "capacity, " << setup.name() << ": " << p.robots
            << " robots at 1 kHz: per-robot round-trip p99 median " << p.median_p99_us
            << " us, worst " << p.worst_p99_us << " us; replies " << p.replies << "/" << p.expected
            << "; generator cycle p99 " << p.generator_p99_us << " us" << (ok ? "" : "  <- over")
            << "\n";
}

inline bool holds(const CapacityPoint& p) {
  return p.worst_p99_us > 0 && p.worst_p99_us < 1000.0 && p.replies >= p.expected * 99 / 100;
}

}  // namespace splitloop::bench
