#include "splitloop/cosim/cosim.hpp"

#include <queue>

#include "splitloop/core/error.hpp"

namespace splitloop::cosim {
namespace {

// Order of events at the same instant.
// (the stream's kinds exist only with a stream: the others keep their order)
enum class Kind : std::uint8_t {
  kDeliverToMc,
  kDeliverToRc,
  kDeliverSetpoint,
  kActuate,
  kLog,
  kRcTick,
  kMcTick,
  kStreamSend
};

struct Event {
  TimeNs t;
  Kind kind;
  std::uint64_t order;  // insertion order: ties resolved first-in first-out
  std::uint32_t slot;   // index of the message / torque payload
};

struct Later {
  bool operator()(const Event& a, const Event& b) const noexcept {
    if (a.t != b.t) return a.t > b.t;
    if (a.kind != b.kind) return a.kind > b.kind;
    return a.order > b.order;
  }
};

/// Fixed pool of payloads reused by index (messages in flight, torques).
template <typename T>
class Pool {
 public:
  std::uint32_t put(const T& value) {
    std::uint32_t i;
    if (!free_.empty()) {
      i = free_.back();
      free_.pop_back();
      items_[i] = value;
    } else {
      i = static_cast<std::uint32_t>(items_.size());
      items_.push_back(value);
    }
    return i;
  }
  T take(std::uint32_t i) {
    free_.push_back(i);
    return items_[i];
  }

 private:
  std::vector<T> items_;
  std::vector<std::uint32_t> free_;
};

/// The co-simulation's commander (CosimConfig::stream): the reference at its
/// own clock as a setpoint, and its delivery to the node that generates the
/// reference (the RC in local and split, the MC in central), counted in
/// `link` as followed (delivered) or dropped (stale).
class StreamCommander {
 public:
  explicit StreamCommander(const control::Reference& reference) : reference_(reference) {
    setpoint_.kind = net::GoalKind::kStream;
  }
  const net::Goal& setpoint(TimeNs t) noexcept {
    reference_.sample(t, sample_);
    setpoint_.q = sample_.q;
    setpoint_.sent = t;
    return setpoint_;
  }
  void deliver(net::Goal g, TimeNs t, node::RcNode& rc, node::McNode* mc,
               node::LinkStats& link) noexcept {
    g.age = t - g.sent;  // one clock in virtual time
    if (rc.tracker()) rc.goal(t, g, status_);
    else mc->goal(g, status_);
    (status_.verdict == net::GoalVerdict::kAccepted ? link.delivered : link.stale)++;
  }

 private:
  const control::Reference& reference_;
  control::ReferenceSample sample_;
  net::Goal setpoint_;
  net::GoalStatus status_;
};

}  // namespace

void validate(const CosimConfig& c) {
  const Timing& t = c.timing;
  const auto require = [](bool okay, const char* name, const char* expected, TimeNs found) {
    if (!okay)
      throw Error(expected_found(cat("timing ", name), expected, cat(found * 1e-6, " ms")));
  };
  require(t.rc_period > 0, "rc_period", "> 0", t.rc_period);
  require(t.mc_period > 0, "mc_period", "> 0", t.mc_period);
  require(t.rc_exec >= 0 && t.rc_exec < t.rc_period, "rc_exec", "in [0, rc_period)", t.rc_exec);
  require(t.rc_send >= 0 && t.rc_send < t.rc_period, "rc_send", "in [0, rc_period)", t.rc_send);
  require(t.mc_phase >= 0 && t.mc_phase < t.mc_period, "mc_phase", "in [0, mc_period)", t.mc_phase);
  require(t.mc_exec >= 0 && t.mc_exec < t.mc_period, "mc_exec", "in [0, mc_period)", t.mc_exec);
  require(c.duration > 0, "duration", "> 0", c.duration);
  require(c.log_period > 0, "log_period", "> 0", c.log_period);
  net::validate(c.uplink, "network.uplink");
  net::validate(c.downlink, "network.downlink");
  if (c.stream.enabled) {
    require(c.stream.period > 0, "stream period", "> 0", c.stream.period);
    net::validate(c.stream.link, "stream.link");
  }
}

node::RunRecord run_cosim(const CosimConfig& cfg, plant::SimulatedRobot& robot, node::RcNode& rc, node::McNode* mc,
                    robot::Robot* io) {
  const bool networked = cfg.placement != node::Placement::kLocal;
  if (networked && mc == nullptr) throw Error("co-simulation: the placement needs an MC node");
  if (rc.placement() != cfg.placement)
    throw Error(expected_found("co-simulation RC node placement", to_string(cfg.placement),
                               to_string(rc.placement())));
  validate(cfg);
  robot::Robot& device = io ? *io : robot;
  const Timing& tm = cfg.timing;
  const int n = robot.dof();
  const control::Reference reference(cfg.reference);
  net::ChannelModel uplink(cfg.uplink, Rng::derive(cfg.seed, 1));
  net::ChannelModel downlink(cfg.downlink, Rng::derive(cfg.seed, 2));
  net::ChannelModel command_link(cfg.stream.link, Rng::derive(cfg.seed, 4));

  node::RunRecord result;
  node::RunRecorder recorder(result, n, static_cast<std::size_t>(cfg.duration / cfg.log_period) + 1,
                       static_cast<std::size_t>(cfg.duration / tm.rc_period) + 1);

  std::priority_queue<Event, std::vector<Event>, Later> queue;
  std::uint64_t order = 0;
  const auto schedule = [&](TimeNs t, Kind k, std::uint32_t slot = 0) {
    if (t <= cfg.duration) queue.push({t, k, order++, slot});
  };
  Pool<net::Sample> samples;
  Pool<net::Command> commands;
  Pool<Vec> torques;
  Pool<net::Goal> setpoints;
  // One message into a channel at t: lost, or delivered after the sender's
  // latency plus the channel's delay (`put` stores it only then).
  const auto transmit = [&](net::ChannelModel& channel, node::LinkStats& link, TimeNs t, TimeNs latency,
                            Kind deliver, auto&& put) {
    ++link.sent;
    const net::ChannelModel::Fate f = channel.next(t);
    if (f.lost)
      ++link.lost;
    else
      schedule(t + latency + f.delay, deliver, put());
  };

  schedule(0, Kind::kRcTick);
  schedule(0, Kind::kLog);
  const bool on_arrival = node::mc_serves_on_arrival(cfg.placement);
  if (networked && !on_arrival) schedule(tm.mc_phase, Kind::kMcTick);
  if (cfg.stream.enabled) schedule(0, Kind::kStreamSend);
  StreamCommander commander(reference);

  robot::JointMeasurement meas;
  meas.q = Vec::Zero(n);
  node::RcTick rc_out;
  node::McTick mc_out;
  control::ReferenceSample ref;
  Vec last_y = Vec::Zero(n);  // acceleration command of whichever node runs the law
  Vec d_err = Vec::Zero(n);
  Vec measured = Vec::Zero(n);
  Rng log_noise(Rng::derive(cfg.seed, 3));  // the log's sensor reading draws from its own stream
  const control::Tracker* law = rc.tracker() ? rc.tracker() : (mc ? mc->tracker() : nullptr);

  while (!queue.empty()) {
    const Event ev = queue.top();
    queue.pop();
    switch (ev.kind) {
      case Kind::kRcTick: {
        const Status read = device.read(ev.t, meas);
        (void)rc.tick(ev.t, meas, read, rc_out);  // the node counts what its status says
        recorder.rc_period(ev.t, rc_out);
        schedule(ev.t + tm.rc_exec, Kind::kActuate, torques.put(rc_out.u));
        if (rc.tracker()) last_y = rc_out.y;
        if (cfg.diagnose_model_term && rc.model_term_error(d_err))
          for (int i = 0; i < n; ++i) result.model_term_error.push_back(std::abs(d_err[i]));
        if (rc_out.send)
          transmit(uplink, result.uplink, ev.t, tm.rc_send, Kind::kDeliverToMc,
                   [&] { return samples.put(rc_out.sample); });
        schedule(ev.t + tm.rc_period, Kind::kRcTick);
        break;
      }
      case Kind::kActuate:
        rc.wrote(device.write(ev.t, torques.take(ev.slot)));
        break;
      case Kind::kMcTick: {
        // periodic (central) or one per fresh sample (split)
        (void)mc->tick(ev.t, mc_out);  // likewise; mc_out.send says whether to send
        if (mc->tracker() && mc_out.send) last_y = mc_out.y;
        if (mc_out.send)
          transmit(downlink, result.downlink, ev.t, tm.mc_exec, Kind::kDeliverToRc,
                   [&] { return commands.put(mc_out.command); });
        if (!on_arrival) schedule(ev.t + tm.mc_period, Kind::kMcTick);
        break;
      }
      case Kind::kDeliverToMc: {
        if (mc->receive(samples.take(ev.slot))) {
          ++result.uplink.delivered;
          if (on_arrival) schedule(ev.t, Kind::kMcTick);  // served now, sent after mc_exec
        } else {
          ++result.uplink.stale;
        }
        break;
      }
      case Kind::kDeliverToRc:
        (rc.receive(commands.take(ev.slot)) ? result.downlink.delivered : result.downlink.stale)++;
        break;
      case Kind::kStreamSend:
        transmit(command_link, result.command, ev.t, 0, Kind::kDeliverSetpoint,
                 [&] { return setpoints.put(commander.setpoint(ev.t)); });
        schedule(ev.t + cfg.stream.period, Kind::kStreamSend);
        break;
      case Kind::kDeliverSetpoint:
        commander.deliver(setpoints.take(ev.slot), ev.t, rc, mc, result.command);
        break;
      case Kind::kLog: {
        robot.advance_to(ev.t);
        reference.sample(ev.t, ref);
        robot.measure(measured, log_noise);
        recorder.row(ev.t, {ref.q, robot.q(), &measured, robot.commanded_torque(),
                            &robot.applied_torque(), law, &last_y});
        schedule(ev.t + cfg.log_period, Kind::kLog);
        break;
      }
    }
  }
  // Messages still queued never arrived.
  for (node::LinkStats* l : {&result.uplink, &result.downlink, &result.command})
    l->in_flight = l->sent - l->lost - l->delivered - l->stale;
  robot.advance_to(cfg.duration);
  recorder.finish(rc, mc, &robot.counters());
  return result;
}

}  // namespace splitloop::cosim
