#pragma once
// The command port of a node that generates references (docs/motion.md,
// "Goals at run time"): its own UDP socket, polled once per period by the
// node's loop; link::GoalServer decides what each datagram is, the loop's
// node applies the goals (node::apply_goal), and every answer goes back to
// its GOAL's source. Polling is noexcept and allocation-free, and takes at
// most kPerPeriod datagrams a period (a flood cannot stall the loop; the
// rest waits in the socket's buffer).

#include <array>
#include <string>

#include "splitloop/link/goal_server.hpp"
#include "splitloop/net/udp.hpp"
#include "splitloop/rt/periodic.hpp"

namespace splitloop::runtime {

struct CommandPortConfig {
  std::string listen;  // "host:port"; "" = no command port
  net::MacKey key;     // the commander key (a key file of its own)
  TimeNs freshness = 2 * kNsPerS;
};

class GoalPort {
 public:
  static constexpr int kPerPeriod = 8;
  /// Binds the port; throws splitloop::Error naming the address.
  explicit GoalPort(const CommandPortConfig& config);
  /// Takes what is waiting. For each goal that passed the server's checks,
  /// `route(robot_id)` gives the robot's index in the caller's list (-1: not
  /// here, answered kUnknownRobot), and `apply(index, goal, status)` fills
  /// `status` (node::apply_goal and the measured q).
  template <typename Route, typename Apply>
  void poll(Route&& route, Apply&& apply) noexcept {
    for (int k = 0; k < kPerPeriod; ++k) {
      net::Endpoint from;
      const long n = socket_.receive(in_, from);
      if (n < 0) return;
      const TimeNs now = rt::realtime_now();
      const link::GoalServer::Verdict v = server_.on_datagram(
          {in_.data(), static_cast<std::size_t>(n)}, now, header_, goal_, status_);
      if (v == link::GoalServer::Verdict::kDrop) continue;
      if (v == link::GoalServer::Verdict::kGoal) {
        const int index = route(header_.robot_id);
        if (index < 0)
          status_.verdict = net::GoalVerdict::kUnknownRobot;
        else
          apply(index, goal_, status_);
        if (goal_.kind == net::GoalKind::kStream) {  // a stream is never answered
          server_.count_stream(status_.verdict == net::GoalVerdict::kAccepted);
          continue;
        }
      }
      if (const std::size_t len = server_.answer(header_, status_, now, out_); len > 0)
        (void)socket_.send_to({out_.data(), len}, from);
    }
  }
  net::Endpoint local() const { return socket_.local(); }
  const link::GoalCounters& counters() const noexcept { return server_.counters(); }

 private:
  net::UdpSocket socket_;
  link::GoalServer server_;
  std::array<std::uint8_t, net::kMaxDatagram + 1> in_{};
  std::array<std::uint8_t, net::kMaxDatagram> out_{};
  net::Header header_;
  net::Goal goal_;
  net::GoalStatus status_;
};

}  // namespace splitloop::runtime
