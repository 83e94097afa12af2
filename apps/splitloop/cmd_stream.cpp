// splitloop stream: a stream of setpoints for a running robot (docs/motion.md,
// "Streaming"): a sinusoid about where its reference is, at --rate, through
// an impairment of this program's own (delay up to --jitter-ms, --loss) as an
// operator's device across a poor network would send it.

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <queue>
#include <thread>

#include "commands.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/link/commander.hpp"
#include "splitloop/net/channel.hpp"
#include "splitloop/rt/periodic.hpp"

namespace splitloop::app {

int run_stream(const StreamArgs& a) {
  link::CommanderConfig cc;
  cc.node = net::resolve(a.at);
  cc.key = net::load_key_file(a.key);
  cc.robot_id = a.robot;
  link::Commander commander(cc);
  const int n = commander.joints();
  const net::GoalStatus start = commander.query();
  if (start.verdict != net::GoalVerdict::kAccepted) {
    std::cerr << "splitloop stream: robot " << a.robot << ": " << commander.explain(start) << "\n";
    return 1;
  }
  net::ChannelSpec spec;
  spec.base_latency_ms = 0.0;
  spec.t_max_ms = a.jitter_ms;
  spec.loss = a.loss;
  net::validate(spec, "the stream's impairment");
  net::ChannelModel channel(spec, a.seed);
  // setpoints waiting for their (impaired) send time: (due, made)
  using Pending = std::pair<TimeNs, TimeNs>;
  std::priority_queue<Pending, std::vector<Pending>, std::greater<>> due;
  const Vec q0 = start.q_ref;
  const TimeNs period = from_seconds(1.0 / a.rate), t0 = rt::now(), real0 = rt::realtime_now();
  const TimeNs end = t0 + from_seconds(a.seconds);
  std::uint64_t made = 0, lost = 0, sent = 0;
  const auto setpoint = [&](TimeNs made_at) {
    const double s = to_seconds(made_at - real0);
    return Vec(q0.array() + a.amplitude * std::sin(2.0 * M_PI * a.frequency * s));
  };
  for (TimeNs next = t0; next < end || !due.empty();) {
    const TimeNs now = rt::now();
    if (now >= next && next < end) {
      const TimeNs made_at = real0 + (next - t0);  // the stream's own clock
      const net::ChannelModel::Fate f = channel.next(next - t0);
      ++made;
      if (f.lost)
        ++lost;
      else
        due.push({now + f.delay, made_at});
      next += period;
    }
    while (!due.empty() && due.top().first <= rt::now()) {
      sent += commander.stream(setpoint(due.top().second), due.top().second) ? 1 : 0;
      due.pop();
    }
    const TimeNs wake = std::min(next < end ? next : end, due.empty() ? end : due.top().first);
    if (wake > rt::now()) std::this_thread::sleep_for(std::chrono::nanoseconds(wake - rt::now()));
    if (next >= end && due.empty()) break;
  }
  const net::GoalStatus after = commander.query();
  std::cout << std::fixed << std::setprecision(3) << "robot " << a.robot << ": streamed a "
            << a.amplitude << " rad, " << a.frequency << " Hz sinusoid on " << n << " joints for "
            << a.seconds << " s at " << a.rate << " Hz: " << made << " setpoints, " << lost
            << " lost to the injected impairment (" << a.jitter_ms << " ms jitter, " << a.loss
            << " loss), " << sent << " sent; the robot "
            << ((after.state & net::kGoalStateSafe) ? "is in its safe state" : "is fine")
            << " (its counters: commands.streamed, commands.stream_dropped in summary.json)\n";
  return (after.state & net::kGoalStateSafe) ? 1 : 0;
}

}  // namespace splitloop::app
