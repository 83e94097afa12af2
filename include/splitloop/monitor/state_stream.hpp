#pragma once
// Each robot's state as the RC sees it, streamed live to PlotJuggler (its
// "UDP Server" data source, message protocol JSON): one datagram per robot
// and tick, from a thread of its own on the normal scheduler, read from the
// RC's live figures (runtime::RcLive) without touching its loop:
//
//   {"timestamp": 2.345, "robot_1": {"q": [...], "q_ref": [...],
//    "error_deg": [...], "u": [...], "command_age_ms": 0.4, "safe": 0}}
//
// (an arm with prismatic joints adds "error_mm": each joint's error is in
// its own key, null in the other's).
//
// In PlotJuggler: tick "use field [timestamp] if available" (the RC's
// experiment clock, seconds). docs/monitoring.md.

#include <atomic>
#include <string>
#include <thread>

#include "splitloop/net/udp.hpp"
#include "splitloop/runtime/telemetry.hpp"

namespace splitloop::monitor {

class StateStream {
 public:
  /// Starts sending to `to` ("127.0.0.1:9870"), `rate_hz` times a second
  /// (each robot's newest state, when it has changed). Throws
  /// splitloop::Error on a bad address or rate.
  StateStream(const runtime::RcLive& live, const std::string& to, double rate_hz = 100);
  ~StateStream();
  StateStream(const StateStream&) = delete;
  StateStream& operator=(const StateStream&) = delete;

  std::uint64_t sent() const noexcept { return sent_.load(std::memory_order_relaxed); }

  /// The datagram for one state (the stream's format; for tests and tools).
  static std::string json(const runtime::RcRobotLive& robot, const runtime::StateSnapshot& s);

 private:
  void run();
  const runtime::RcLive& live_;
  net::Endpoint to_;
  net::UdpSocket socket_;
  TimeNs period_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> sent_{0};
  std::thread thread_;
};

}  // namespace splitloop::monitor
