#include "splitloop/cosim/cosim.hpp"

#include <algorithm>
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
  std::uint64_t order;   // insertion order: ties resolved first-in first-out
  std::uint32_t slot;    // index of the message / torque payload
  std::uint8_t replica;  // which MC (and its path) a message or MC tick is for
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
    if (rc.tracker())
      rc.goal(t, g, status_);
    else
      mc->goal(g, status_);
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
  if (c.replicas < 1 || c.replicas > node::kMaxReplicas)
    throw Error(expected_found("replicas", cat("1 to ", node::kMaxReplicas), cat(c.replicas)));
  if (c.replicas > 1 && c.placement == node::Placement::kLocal)
    throw Error(expected_found("replicas", "1 in the local placement (no MC)", cat(c.replicas)));
  if (c.replicas > 1 && c.stream.enabled)
    throw Error(expected_found("replicas", "1 with a stream of setpoints (one commander, one MC)",
                               cat(c.replicas)));
}

namespace {

/// One co-simulation: the event queue, the channels, the payloads in
/// flight, and a handler per kind of event.
class Simulation {
 public:
  Simulation(const CosimConfig& cfg, plant::SimulatedRobot& robot, node::RcNode& rc,
             const std::vector<node::McNode*>& mcs, robot::Robot& device)
      : cfg_(cfg),
        tm_(cfg.timing),
        n_(robot.dof()),
        robot_(robot),
        device_(device),
        rc_(rc),
        mcs_(mcs),
        mc_(mcs.empty() ? nullptr : mcs.front()),
        reference_(cfg.reference),
        command_link_(cfg.stream.link, Rng::derive(cfg.seed, 4)),
        recorder_(result_, robot.model(),
                  static_cast<std::size_t>(cfg.duration / cfg.log_period) + 1,
                  static_cast<std::size_t>(cfg.duration / cfg.timing.rc_period) + 1),
        on_arrival_(node::mc_serves_on_arrival(cfg.placement)),
        commander_(reference_),
        last_y_(Vec::Zero(n_)),
        d_err_(Vec::Zero(n_)),
        measured_(Vec::Zero(n_)),
        log_noise_(Rng::derive(cfg.seed, 3)),  // the log's sensor reading draws from its own stream
        law_(rc.tracker() ? rc.tracker() : (mc_ ? mc_->tracker() : nullptr)) {
    meas_.q = Vec::Zero(n_);
    // each replica's path its own random streams (the first: a lone MC's)
    for (std::size_t r = 0; r < std::max<std::size_t>(1, mcs.size()); ++r) {
      uplinks_.emplace_back(cfg.uplink, Rng::derive(cfg.seed, r == 0 ? 1 : 100 + 2 * r));
      downlinks_.emplace_back(cfg.downlink, Rng::derive(cfg.seed, r == 0 ? 2 : 101 + 2 * r));
    }
  }

  node::RunRecord run() {
    schedule(0, Kind::kRcTick);
    schedule(0, Kind::kLog);
    if (cfg_.placement != node::Placement::kLocal && !on_arrival_)
      for (std::size_t r = 0; r < mcs_.size(); ++r)
        schedule(tm_.mc_phase, Kind::kMcTick, 0, static_cast<std::uint8_t>(r));
    if (cfg_.stream.enabled) schedule(0, Kind::kStreamSend);
    while (!queue_.empty()) {
      const Event ev = queue_.top();
      queue_.pop();
      handle(ev);
    }
    // Messages still queued never arrived.
    for (node::LinkStats* l : {&result_.uplink, &result_.downlink, &result_.command})
      l->in_flight = l->sent - l->lost - l->delivered - l->stale;
    robot_.advance_to(cfg_.duration);
    recorder_.finish(rc_, mc_, &robot_.counters());
    return std::move(result_);
  }

 private:
  void schedule(TimeNs t, Kind k, std::uint32_t slot = 0, std::uint8_t replica = 0) {
    if (t <= cfg_.duration) queue_.push({t, k, order_++, slot, replica});
  }
  // One message into a channel at t: lost, or delivered after the sender's
  // latency plus the channel's delay (`put` stores it only then).
  template <typename Put>
  void transmit(net::ChannelModel& channel, node::LinkStats& link, TimeNs t, TimeNs latency,
                Kind deliver, Put&& put, std::uint8_t replica = 0) {
    ++link.sent;
    const net::ChannelModel::Fate f = channel.next(t);
    if (f.lost)
      ++link.lost;
    else
      schedule(t + latency + f.delay, deliver, put(), replica);
  }

  void handle(const Event& ev) {
    switch (ev.kind) {
      case Kind::kRcTick:
        rc_tick(ev.t);
        break;
      case Kind::kActuate:
        rc_.wrote(device_.write(ev.t, torques_.take(ev.slot)));
        break;
      case Kind::kMcTick:
        mc_tick(ev.t, ev.replica);
        break;
      case Kind::kDeliverToMc:
        if (mcs_[ev.replica]->receive(samples_.take(ev.slot))) {
          ++result_.uplink.delivered;
          if (on_arrival_)  // served now, sent after mc_exec
            schedule(ev.t, Kind::kMcTick, 0, ev.replica);
        } else {
          ++result_.uplink.stale;
        }
        break;
      case Kind::kDeliverToRc:
        (rc_.receive(commands_.take(ev.slot), ev.replica) ? result_.downlink.delivered
                                                          : result_.downlink.stale)++;
        break;
      case Kind::kStreamSend:
        transmit(command_link_, result_.command, ev.t, 0, Kind::kDeliverSetpoint,
                 [&] { return setpoints_.put(commander_.setpoint(ev.t)); });
        schedule(ev.t + cfg_.stream.period, Kind::kStreamSend);
        break;
      case Kind::kDeliverSetpoint:
        commander_.deliver(setpoints_.take(ev.slot), ev.t, rc_, mc_, result_.command);
        break;
      case Kind::kLog:
        log(ev.t);
        break;
    }
  }

  void rc_tick(TimeNs t) {
    const Status read = device_.read(t, meas_);
    (void)rc_.tick(t, meas_, read, rc_out_);  // the node counts what its status says
    recorder_.rc_period(t, rc_out_);
    schedule(t + tm_.rc_exec, Kind::kActuate, torques_.put(rc_out_.u));
    if (rc_.tracker()) last_y_ = rc_out_.y;
    if (cfg_.diagnose_model_term && rc_.model_term_error(d_err_))
      for (int i = 0; i < n_; ++i) result_.model_term_error.push_back(std::abs(d_err_[i]));
    if (rc_out_.send)  // to every replica, each over its own path
      for (std::size_t r = 0; r < mcs_.size(); ++r)
        transmit(
            uplinks_[r], result_.uplink, t, tm_.rc_send, Kind::kDeliverToMc,
            [&] { return samples_.put(rc_out_.sample); }, static_cast<std::uint8_t>(r));
    schedule(t + tm_.rc_period, Kind::kRcTick);
  }

  void mc_tick(TimeNs t, std::uint8_t r) {
    // periodic (central) or one per fresh sample (split)
    node::McNode& mc = *mcs_[r];
    (void)mc.tick(t, mc_out_);  // likewise; mc_out.send says whether to send
    if (r == 0 && mc.tracker() && mc_out_.send) last_y_ = mc_out_.y;
    if (mc_out_.send)
      transmit(
          downlinks_[r], result_.downlink, t, tm_.mc_exec, Kind::kDeliverToRc,
          [&] { return commands_.put(mc_out_.command); }, r);
    if (!on_arrival_) schedule(t + tm_.mc_period, Kind::kMcTick, 0, r);
  }

  void log(TimeNs t) {
    robot_.advance_to(t);
    reference_.sample(t, ref_);
    robot_.measure(measured_, log_noise_);
    recorder_.row(t, {ref_.q, robot_.q(), &measured_, robot_.commanded_torque(),
                      &robot_.applied_torque(), law_, &last_y_});
    schedule(t + cfg_.log_period, Kind::kLog);
  }

  const CosimConfig& cfg_;
  const Timing& tm_;
  const int n_;
  plant::SimulatedRobot& robot_;
  robot::Robot& device_;
  node::RcNode& rc_;
  const std::vector<node::McNode*> mcs_;  // the MCs (replicas); empty: local
  node::McNode* mc_;                      // the first: its law and counters are the run's
  const control::Reference reference_;
  std::vector<net::ChannelModel> uplinks_, downlinks_;  // per replica
  net::ChannelModel command_link_;
  node::RunRecord result_;
  node::RunRecorder recorder_;
  std::priority_queue<Event, std::vector<Event>, Later> queue_;
  std::uint64_t order_ = 0;
  Pool<net::Sample> samples_;
  Pool<net::Command> commands_;
  Pool<Vec> torques_;
  Pool<net::Goal> setpoints_;
  const bool on_arrival_;
  StreamCommander commander_;
  robot::JointMeasurement meas_;
  node::RcTick rc_out_;
  node::McTick mc_out_;
  control::ReferenceSample ref_;
  Vec last_y_;  // acceleration command of whichever node runs the law
  Vec d_err_, measured_;
  Rng log_noise_;
  const control::Tracker* law_;
};

}  // namespace

node::RunRecord run_cosim(const CosimConfig& cfg, plant::SimulatedRobot& robot, node::RcNode& rc,
                          node::McNode* mc, robot::Robot* io) {
  return run_cosim(cfg, robot, rc,
                   mc ? std::vector<node::McNode*>{mc} : std::vector<node::McNode*>{}, io);
}

node::RunRecord run_cosim(const CosimConfig& cfg, plant::SimulatedRobot& robot, node::RcNode& rc,
                          const std::vector<node::McNode*>& mcs, robot::Robot* io) {
  const bool networked = cfg.placement != node::Placement::kLocal;
  validate(cfg);
  if (networked && (mcs.size() != static_cast<std::size_t>(cfg.replicas) ||
                    std::find(mcs.begin(), mcs.end(), nullptr) != mcs.end()))
    throw Error(expected_found("co-simulation MC nodes", cat(cfg.replicas, " (the replicas)"),
                               cat(mcs.size())));
  if (rc.placement() != cfg.placement)
    throw Error(expected_found("co-simulation RC node placement", to_string(cfg.placement),
                               to_string(rc.placement())));
  if (rc.replica_count() != cfg.replicas)
    throw Error(expected_found("co-simulation RC node replicas", cat(cfg.replicas),
                               cat(rc.replica_count())));
  return Simulation(cfg, robot, rc, networked ? mcs : std::vector<node::McNode*>{},
                    io ? *io : robot)
      .run();
}

}  // namespace splitloop::cosim
