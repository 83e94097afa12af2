#include "splitloop/node/rc_runtime.hpp"

#include <cstring>

#include "splitloop/core/error.hpp"

namespace splitloop::node {

namespace {

enum class Phase : std::uint8_t { kConnecting, kRunning, kDone, kFailed };

constexpr std::size_t kRttRing = 4096;

}  // namespace

struct RcRuntime::Robot {
  RcRobotSetup setup;
  RcNode node;
  std::unique_ptr<Sender> sender;
  control::Reference reference;
  RcRobotResult result;
  Phase phase = Phase::kConnecting;

  // session
  net::MacKey hello_key, session_key;
  std::uint64_t session = 0;
  std::array<std::uint8_t, net::kNonceSize> nonce{};
  std::uint64_t hello_seq = 0;
  TimeNs last_hello = -kNsPerS;
  net::ReplayWindow replay;

  // experiment clock
  TimeNs t0 = 0;
  bool was_safe = false;

  // buffers
  std::array<std::uint8_t, net::kMaxDatagram> out{};
  plant::JointMeasurement meas;
  RcTick tick;
  control::ReferenceSample ref;
  net::Sample sample_in;
  net::Command command_in;
  std::array<std::uint64_t, kRttRing> rtt_seq{};
  std::array<TimeNs, kRttRing> rtt_sent{};

  explicit Robot(RcRobotSetup s)
      : setup(std::move(s)), node(setup.node), reference(setup.reference) {}
};

RcRuntime::RcRuntime(RcRuntimeConfig config)
    : config_(std::move(config)), rbatch_(std::make_unique<net::RecvBatch>()) {
  net::crypto_init();
  if (config_.robots.empty()) throw Error("RC: no robot to drive");
  if (config_.period <= 0) throw Error(expected_found("RC period", "> 0", cat(config_.period)));
  socket_ = net::UdpSocket::bind(config_.bind);
  socket_.enable_timestamps();
  for (RcRobotSetup& s : config_.robots) {
    if (!s.identified || !s.robot)
      throw Error(cat("RC robot ", s.robot_id, ": no model or no robot"));
    if (s.node.placement == Placement::kLocal)
      throw Error(expected_found(cat("RC robot ", s.robot_id, " placement"), "central or split",
                                 "local (nothing to talk to an MC about)"));
    if (!s.mc.valid()) throw Error(cat("RC robot ", s.robot_id, ": no MC address"));
    if (index_.count(s.robot_id)) throw Error(cat("RC: robot id ", s.robot_id, " given twice"));
    auto r = std::make_unique<Robot>(std::move(s));
    r->sender = std::make_unique<Sender>(socket_, r->setup.uplink, r->setup.seed, config_.mirror);
    index_[r->setup.robot_id] = robots_.size();
    if (r->setup.psk.present) r->hello_key = net::hello_key(r->setup.psk, r->setup.robot_id);
    const int n = r->setup.identified->nv();
    r->meas.q = Vec::Zero(n);
    r->result.robot_id = r->setup.robot_id;
    if (config_.log) {
      RunLog& log = r->result.run.log;
      log.n = n;
      const auto rows = static_cast<std::size_t>(config_.duration / config_.period) + 2;
      log.t.reserve(rows);
      for (auto* v : {&log.qd, &log.q, &log.u, &log.s, &log.y})
        v->reserve(rows * static_cast<std::size_t>(n));
      log.age_ms.reserve(rows);
      r->result.run.tick_age_ms.reserve(rows);
    }
    r->result.events.reserve(256);
    robots_.push_back(std::move(r));
  }
}

RcRuntime::~RcRuntime() = default;

namespace {

void append(std::vector<double>& v, const Vec& x) {
  for (int i = 0; i < x.size(); ++i)
    if (v.size() < v.capacity()) v.push_back(x[i]);
}

net::Header header_for(std::uint32_t id, net::MsgType type, int joints, std::uint64_t session,
                       std::uint64_t seq, TimeNs now) {
  net::Header h;
  h.type = type;
  h.joints = static_cast<std::uint8_t>(joints);
  h.robot_id = id;
  h.session = session;
  h.seq = seq;
  h.send_time = now;
  return h;
}

}  // namespace

void RcRuntime::receive(Robot& r, std::span<const std::uint8_t> d, const net::Header& h,
                        net::WireError e, TimeNs arrival, TimeNs deadline) {
  const int n = r.setup.identified->nv();
  const std::uint32_t id = r.setup.robot_id;
  // a REJECT from a peer of another version: the header, the REJECT and
  // the tag keep their layout across versions, so it is verified like any other
  const bool foreign_reject =
      e == net::WireError::kBadVersion && h.type == net::MsgType::kReject &&
      d.size() == net::kHeaderSize + net::payload_size(net::MsgType::kReject, 0) +
                      ((h.flags & net::kFlagAuthenticated) ? net::kTagSize : 0);
  if (e != net::WireError::kNone && !foreign_reject) {
    ++r.result.received.refused[static_cast<std::size_t>(e)];
    return;
  }
  if (h.robot_id != id) {
    ++r.result.received.unknown_robot;
    return;
  }
  if (h.type == net::MsgType::kWelcome) {
    // tagged with the key of the session it opens, which only the MC
    // that saw our nonce can derive
    net::Welcome w;
    net::MacKey k;
    if (r.setup.psk.present) {
      // the mc nonce is in the payload: read it, derive, then verify
      if (net::decode_welcome(d, w) != net::WireError::kNone) {
        ++r.result.received.refused[static_cast<std::size_t>(net::WireError::kBadSize)];
        return;
      }
      k = net::session_key(r.setup.psk, id, r.nonce, w.mc_nonce, h.session);
    }
    const net::WireError v = net::verify(d, h, k);
    if (v != net::WireError::kNone) {
      ++r.result.received.refused[static_cast<std::size_t>(v)];
      return;
    }
    net::decode_welcome(d, w);
    if (w.rc_nonce != r.nonce || h.session == 0) {
      ++r.result.received.wrong_session;  // an answer to an older HELLO
      return;
    }
    if (h.session == r.session) {
      ++r.result.received.replayed;
      return;
    }
    ++r.result.received.handshakes;
    ++r.result.sessions;
    r.session = h.session;
    r.session_key = k;
    r.replay.reset();
    r.node.begin_session();
    net::random_bytes(r.nonce);  // this nonce is used up
    if (r.phase == Phase::kConnecting) {
      r.phase = Phase::kRunning;
      r.t0 = deadline + config_.period;  // the experiment starts at the next period
    }
    return;
  }
  if (h.type == net::MsgType::kReject) {
    const net::WireError v = net::verify(d, h, r.hello_key);
    if (v != net::WireError::kNone) {
      ++r.result.received.refused[static_cast<std::size_t>(v)];
      return;
    }
    net::Reject rej;
    if (net::decode_reject(d, rej) != net::WireError::kNone) {
      ++r.result.received.refused[static_cast<std::size_t>(net::WireError::kBadSize)];
      return;
    }
    ++r.result.received.handshakes;
    const char* what = rej.reason == net::RejectReason::kVersionMismatch ? "protocol version"
                       : rej.reason == net::RejectReason::kJoints        ? "joint count"
                       : rej.reason == net::RejectReason::kPlacement     ? "placement"
                                                                         : "capacity";
    r.result.failure = cat("the MC refused robot ", id, ": its ", what, " is ", rej.expected,
                           ", this RC's is ", rej.found);
    if (foreign_reject)
      r.result.failure = cat("the MC speaks protocol version ", static_cast<int>(h.version),
                             ", this RC speaks version ", static_cast<int>(net::kVersion));
    r.phase = Phase::kFailed;
    return;
  }
  if (h.type != net::MsgType::kModelTerm && h.type != net::MsgType::kTorque) {
    ++r.result.received.wrong_type;
    return;
  }
  if (h.session != r.session || r.session == 0) {
    ++r.result.received.wrong_session;
    return;
  }
  if (h.joints != n) {
    ++r.result.received.refused[static_cast<std::size_t>(net::WireError::kBadJoints)];
    return;
  }
  const net::WireError v = net::verify(d, h, r.session_key);
  if (v != net::WireError::kNone) {
    ++r.result.received.refused[static_cast<std::size_t>(v)];
    return;
  }
  const net::WireError pe = net::decode_command(d, h, r.command_in);
  if (pe != net::WireError::kNone) {
    ++r.result.received.refused[static_cast<std::size_t>(pe)];
    return;
  }
  const net::ReplayWindow::Verdict verdict = r.replay.check_and_mark(h.seq);
  if (verdict == net::ReplayWindow::Verdict::kReplay) {
    ++r.result.received.replayed;
    return;
  }
  if (verdict == net::ReplayWindow::Verdict::kTooOld) {
    ++r.result.received.too_old;
    return;
  }
  ++r.result.received.accepted;
  const std::uint64_t stale_before = r.node.inbox().stale();
  r.node.receive(r.command_in);
  (r.node.inbox().stale() > stale_before ? r.result.run.downlink.stale
                                         : r.result.run.downlink.delivered)++;
  // round trip of the sample this answers (kernel arrival - our send)
  const std::size_t slot = r.command_in.sample_seq % kRttRing;
  if (arrival > 0 && r.rtt_seq[slot] == r.command_in.sample_seq)
    r.result.round_trip.add(arrival - r.rtt_sent[slot]);
}

void RcRuntime::flush() {
  const int queued = sbatch_.size();
  batch_failures_ += static_cast<std::uint64_t>(queued - socket_.send_batch(sbatch_));
}

void RcRuntime::send(Robot& r, std::size_t len, TimeNs now) {
  if (r.sender->impaired()) {
    r.sender->send({r.out.data(), len}, r.setup.mc, now);
    return;
  }
  std::span<std::uint8_t> slot = sbatch_.next();
  if (slot.empty()) {
    flush();
    slot = sbatch_.next();
  }
  std::copy(r.out.begin(), r.out.begin() + static_cast<long>(len), slot.begin());
  sbatch_.commit(len, r.setup.mc);
  if (config_.mirror.valid()) socket_.send_to({r.out.data(), len}, config_.mirror);
}

RcRunResult RcRuntime::run() {
  begin();
  while (cycle()) {
  }
  return finish();
}

void RcRuntime::begin() {
  rt_report_ = rt::apply(config_.rt);
  // the impairment threads release delayed datagrams: just below the loop
  if (rt_report_.fifo)
    for (auto& r : robots_)
      if (r->sender->impaired() &&
          !r->sender->set_fifo_priority(std::max(1, config_.rt.priority - 1)))
        rt_report_.warnings.push_back(
            cat("robot ", r->setup.robot_id, ": the impairment thread stays off SCHED_FIFO"));
  task_ = std::make_unique<rt::PeriodicTask>(config_.period);
  started_ = rt::now();
}

bool RcRuntime::cycle() {
  if (stop_.load()) return false;
  rt::PeriodicTask& task = *task_;
  const TimeNs started = started_;
  {
    const TimeNs deadline = task.wait();
    bool any_active = false;
    // ---- everything that arrived since the last period, for every robot
    for (int got; (got = socket_.receive_batch(*rbatch_)) > 0;) {
      for (int i = 0; i < got; ++i) {
        if (rbatch_->truncated(i)) {
          ++unrouted_.truncated;
          continue;
        }
        const std::span<const std::uint8_t> d = rbatch_->datagram(i);
        net::Header h;
        const net::WireError e = net::decode_header(d, h);
        const auto it = e == net::WireError::kNone || e == net::WireError::kBadVersion
                            ? index_.find(h.robot_id)
                            : index_.end();
        if (it == index_.end()) {
          if (e != net::WireError::kNone && e != net::WireError::kBadVersion)
            ++unrouted_.refused[static_cast<std::size_t>(e)];
          else if (e == net::WireError::kBadVersion)
            ++unrouted_.refused[static_cast<std::size_t>(e)];
          else
            ++unrouted_.unknown_robot;
          continue;
        }
        Robot& r = *robots_[it->second];
        if (r.phase == Phase::kDone || r.phase == Phase::kFailed) {
          ++r.result.received.late;  // arrived after the robot's run ended
          continue;
        }
        receive(r, d, h, e, rbatch_->arrival(i), deadline);
      }
      if (got < net::RecvBatch::kCapacity) break;
    }
    for (auto& rp : robots_) {
      Robot& r = *rp;
      if (r.phase == Phase::kDone || r.phase == Phase::kFailed) continue;
      any_active = true;
      const int n = r.setup.identified->nv();
      const std::uint32_t id = r.setup.robot_id;

      if (r.phase == Phase::kFailed) continue;

      const TimeNs mono = rt::now();
      // ---- HELLO while connecting, and again while safe (the MC may have restarted)
      // (only when the commands went stale: a limit trip is not the network's doing)
      const bool want_hello =
          r.phase == Phase::kConnecting || r.node.safe_reason() == SafeReason::kStale;
      if (want_hello && mono - r.last_hello >= config_.hello_interval) {
        net::Hello hello;
        hello.placement = static_cast<std::uint8_t>(r.setup.node.placement == Placement::kCentral
                                                        ? net::Placement8::kCentral
                                                        : net::Placement8::kSplit);
        hello.period_us = static_cast<std::uint32_t>(config_.period / kNsPerUs);
        if (r.phase == Phase::kConnecting && r.hello_seq == 0) net::random_bytes(r.nonce);
        hello.nonce = r.nonce;
        const net::Header h = header_for(id, net::MsgType::kHello, n, 0, ++r.hello_seq, mono);
        const std::size_t len = net::encode_hello(h, hello, r.hello_key, r.out);
        send(r, len, mono);
        ++r.result.hellos_sent;
        r.last_hello = mono;
      }
      if (r.phase == Phase::kConnecting) {
        if (mono - started > config_.handshake_timeout) {
          r.result.failure = cat("robot ", id, ": no WELCOME from the MC at ", r.setup.mc.text(),
                                 " within ", config_.handshake_timeout / kNsPerMs, " ms");
          r.phase = Phase::kFailed;
        }
        continue;
      }

      // ---- one control period. The robot is sampled at the period's deadline
      // (a resolver board samples on its own clock, whatever the CPU's wake-up
      // jitter); the torque reaches it when the computation is done.
      const TimeNs t = deadline - r.t0;
      r.setup.robot->read(t, r.meas);
      const Status st = r.node.tick(r.meas, r.tick);
      r.setup.robot->write(std::max(t, rt::now() - r.t0), r.tick.u);
      ++r.result.run.rc_ticks;
      if (st == Status::kNoData) ++r.result.run.rc_without_command;
      if (r.tick.command_age >= 0) {
        const double age_ms = static_cast<double>(r.tick.command_age) * 1e-6;
        if (r.result.run.tick_age_ms.size() < r.result.run.tick_age_ms.capacity())
          r.result.run.tick_age_ms.push_back(age_ms);
      }
      if (r.tick.safe != r.was_safe && r.result.events.size() < r.result.events.capacity()) {
        r.result.events.push_back(
            {t, r.tick.safe, r.tick.safe ? r.tick.reason : SafeReason::kNone});
        if (r.tick.safe) net::random_bytes(r.nonce);  // a new nonce for the HELLOs that follow
      }
      r.was_safe = r.tick.safe;
      if (r.tick.send) {
        const TimeNs now = rt::now();
        const net::Header h =
            header_for(id, net::MsgType::kSample, n, r.session, r.tick.sample.seq, now);
        const std::size_t len = net::encode_sample(h, r.tick.sample, r.session_key, r.out);
        const std::size_t slot = r.tick.sample.seq % kRttRing;
        r.rtt_seq[slot] = r.tick.sample.seq;
        r.rtt_sent[slot] = realtime_now();
        send(r, len, now);
        ++r.result.samples_sent;
        ++r.result.run.uplink.sent;
      }
      // ---- the log (preallocated; stops growing at its capacity)
      if (config_.log) {
        RunLog& log = r.result.run.log;
        if (log.t.size() < log.t.capacity()) {
          r.reference.sample(t, r.ref);
          log.t.push_back(to_seconds(t));
          append(log.qd, r.ref.q);
          append(log.q, r.setup.truth ? r.setup.truth->q() : r.meas.q);
          append(log.u, r.tick.u);
          const control::Tracker* tr = r.node.tracker();
          append(log.s, tr ? tr->law().sliding() : Vec(Vec::Zero(n)));
          append(log.y, r.tick.y.size() == n ? r.tick.y : Vec(Vec::Zero(n)));
          log.age_ms.push_back(
              r.tick.command_age >= 0 ? static_cast<double>(r.tick.command_age) * 1e-6 : -1.0);
        }
      }
      if (t >= config_.duration) r.phase = Phase::kDone;
    }
    flush();
    task.done();
    return any_active;
  }
}

RcRunResult RcRuntime::finish() {
  RcRunResult out;
  out.rt = rt_report_;
  out.cycles = task_->stats();
  out.unrouted = unrouted_;
  out.send_failures = batch_failures_;
  for (auto& rp : robots_) {
    Robot& r = *rp;
    r.result.run.safety = r.node.safety();
    if (r.setup.truth) r.result.run.plant = r.setup.truth->counters();
    r.result.injected_losses = r.sender->injected_losses();
    r.result.send_failures = r.sender->send_failures();
    r.result.overflows = r.sender->overflows();
    r.result.run.uplink.lost = r.result.injected_losses;
    if (r.phase == Phase::kFailed || (r.phase != Phase::kDone && !stop_.load())) out.ok = false;
    if (r.phase == Phase::kConnecting && r.result.failure.empty())
      r.result.failure = cat("robot ", r.setup.robot_id, ": stopped before a session began");
    out.robots.push_back(std::move(r.result));
  }
  return out;
}

}  // namespace splitloop::node
