#pragma once
// The Main Controller for real: one thread serves many robots over one UDP
// socket with batched I/O (recvmmsg / sendmmsg). Split robots are answered
// as their samples arrive (the H block is stateless); central robots are
// ticked on absolute 1 kHz deadlines from the newest sample they sent.
//
// Sessions: a valid HELLO (hello key) opens a pending session and is
// answered by a WELCOME tagged with the new session's key; the pending
// session replaces the active one only when a valid SAMPLE arrives under it,
// so a replayed HELLO can never disturb a running robot. Mismatched version,
// joint count or placement are answered with a REJECT that names both sides.

#include <atomic>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "splitloop/node/link.hpp"
#include "splitloop/node/nodes.hpp"
#include "splitloop/rt/periodic.hpp"

namespace splitloop::node {

struct McRobotSetup {
  std::uint32_t robot_id = 1;
  std::shared_ptr<const dynamics::Model> identified;
  McNodeConfig node;  // its control.identified -> *identified
  net::MacKey psk;
  net::ChannelSpec downlink;  // impairment injected on send
  std::uint64_t seed = 1;
};

struct McRuntimeConfig {
  std::vector<McRobotSetup> robots;
  std::string bind = "127.0.0.1:47000";
  TimeNs period = kNsPerMs;
  TimeNs duration = 0;  // 0: until stop()
  rt::RtSettings rt;
  net::Endpoint mirror;              // tests: every datagram sent is mirrored here
  int max_welcomes_per_second = 20;  // per robot
};

struct McRobotResult {
  std::uint32_t robot_id = 0;
  ReceiveCounters received;
  std::uint64_t samples = 0;        // accepted samples
  std::uint64_t stale_samples = 0;  // accepted but older than the newest held
  std::uint64_t commands_sent = 0;
  std::uint64_t sessions = 0;  // sessions activated
  std::uint64_t welcomes = 0, rejects = 0, welcomes_limited = 0;
  std::uint64_t injected_losses = 0;
  rt::Histogram service;  // kernel arrival of a sample -> its command sent [ns] (split)
};

struct McRunResult {
  std::vector<McRobotResult> robots;
  ReceiveCounters unrouted;  // datagrams refused before a robot was known
  rt::CycleStats cycles;     // the periodic part
  rt::RtReport rt;
  net::Endpoint bound;
};

class McRuntime {
 public:
  explicit McRuntime(McRuntimeConfig config);
  ~McRuntime();
  /// The address actually bound (port 0 picks a free one).
  net::Endpoint local() const { return socket_.local(); }
  /// begin(), cycle() while it returns true, finish().
  McRunResult run();
  void begin();
  /// Waits for datagrams or the next deadline, serves what came, ticks the
  /// central robots at their deadline: allocation-free. False once stopped
  /// or past the duration.
  bool cycle();
  McRunResult finish();
  void stop() noexcept { stop_.store(true); }

 private:
  struct Robot;
  void handle(std::span<const std::uint8_t> d, const net::Endpoint& from, TimeNs arrival,
              TimeNs now);
  void serve(Robot& r, TimeNs now, TimeNs arrival);
  void send(Robot& r, std::span<const std::uint8_t> bytes, const net::Endpoint& to, TimeNs now);

  McRuntimeConfig config_;
  net::UdpSocket socket_;
  std::vector<std::unique_ptr<Robot>> robots_;
  std::unordered_map<std::uint32_t, std::size_t> index_;  // robot id -> robots_
  McRunResult result_;
  std::atomic<bool> stop_{false};
  net::SendBatch batch_;
  std::unique_ptr<net::RecvBatch> rbatch_;
  TimeNs deadline_ = 0, end_ = 0;
  bool any_central_ = false;
};

}  // namespace splitloop::node
