#include "splitloop/monitor/state_stream.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "splitloop/core/error.hpp"

namespace splitloop::monitor {

StateStream::StateStream(const runtime::RcLive& live, const std::string& to, double rate_hz)
    : live_(live), to_(net::resolve(to)) {
  if (!(rate_hz > 0 && rate_hz <= 1000))
    throw Error(expected_found("PlotJuggler stream rate", "between 0 and 1000 Hz (excluded 0)",
                               cat(rate_hz, " Hz")));
  period_ = static_cast<TimeNs>(1e9 / rate_hz);
  socket_ = net::UdpSocket::bind(to_.addr.ss_family == AF_INET6 ? "[::]:0" : "0.0.0.0:0");
  thread_ = std::thread([this] { run(); });
}

StateStream::~StateStream() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

std::string StateStream::json(const runtime::RcRobotLive& robot, const runtime::StateSnapshot& s) {
  nlohmann::json q = nlohmann::json::array(), v = nlohmann::json::array(),
                 ref = nlohmann::json::array(), err = nlohmann::json::array(),
                 err_mm = nlohmann::json::array(), u = nlohmann::json::array();
  bool any_prismatic = false;
  for (int i = 0; i < s.n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    q.push_back(s.q[k]);
    v.push_back(s.v[k]);
    ref.push_back(s.q_ref[k]);
    // each joint's error in its own unit: degrees, or mm for a prismatic joint
    const bool prismatic = robot.prismatic[k];
    any_prismatic |= prismatic;
    const double e = s.q_ref[k] - s.q[k];
    err.push_back(prismatic ? nlohmann::json(nullptr) : nlohmann::json(e * 180.0 / M_PI));
    err_mm.push_back(prismatic ? nlohmann::json(e * 1e3) : nlohmann::json(nullptr));
    u.push_back(s.u[k]);
  }
  nlohmann::json j;
  j["timestamp"] = s.t;
  nlohmann::json& r = j["robot_" + std::to_string(robot.robot_id)];
  r = {{"q", q},
       {"v", v},
       {"q_ref", ref},
       {"error_deg", err},
       {"u", u},
       {"command_age_ms", s.command_age_ms},
       {"safe", s.safe ? 1 : 0}};
  if (any_prismatic) r["error_mm"] = err_mm;
  return j.dump();
}

void StateStream::run() {
  std::vector<double> last(live_.robots.size(), -1.0);
  runtime::StateSnapshot s;
  const auto send = [&](std::size_t i) {
    last[i] = s.t;
    const std::string text = json(live_.robots[i], s);
    if (socket_.send_to({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}, to_))
      sent_.fetch_add(1, std::memory_order_relaxed);
  };
  while (!stop_.load()) {
    for (std::size_t i = 0; i < live_.robots.size(); ++i) {
      const runtime::RcRobotLive& r = live_.robots[i];
      // the run's first period before any later state: the stream starts where the run does
      if (last[i] < 0 && r.first.read(s)) send(i);
      if (!r.state.read(s) || s.t == last[i]) continue;
      send(i);
    }
    std::this_thread::sleep_for(std::chrono::nanoseconds(period_));
  }
}

}  // namespace splitloop::monitor
