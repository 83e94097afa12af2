#include "splitloop/node/mc_runtime.hpp"

#include <poll.h>

#include "splitloop/core/error.hpp"

namespace splitloop::node {

struct McRuntime::Robot {
  McRobotSetup setup;
  McNode node;
  std::unique_ptr<Sender> sender;  // only when the downlink is impaired
  McRobotResult result;
  net::MacKey hello_key;
  // the active session and the one a HELLO opened
  struct Session {
    std::uint64_t id = 0;
    net::MacKey key;
    net::Endpoint peer;
    net::ReplayWindow replay;
  } active, pending;
  std::uint64_t command_seq = 0;
  TimeNs welcome_window_start = 0;
  int welcomes_in_window = 0;
  std::array<std::uint8_t, net::kMaxDatagram> out{};
  net::Header header;
  net::Sample sample;
  net::Hello hello;
  McTick tick;
  bool fresh = false;  // a new sample since the last service

  explicit Robot(McRobotSetup s) : setup(std::move(s)), node(setup.node) {}
};

McRuntime::McRuntime(McRuntimeConfig config)
    : config_(std::move(config)), rbatch_(std::make_unique<net::RecvBatch>()) {
  net::crypto_init();
  if (config_.robots.empty()) throw Error("MC: no robot to serve");
  socket_ = net::UdpSocket::bind(config_.bind);
  socket_.enable_timestamps();
  for (McRobotSetup& s : config_.robots) {
    if (!s.identified) throw Error(cat("MC robot ", s.robot_id, ": no model"));
    if (index_.count(s.robot_id)) throw Error(cat("MC: robot id ", s.robot_id, " given twice"));
    auto r = std::make_unique<Robot>(std::move(s));
    if (r->setup.psk.present) r->hello_key = net::hello_key(r->setup.psk, r->setup.robot_id);
    r->sender = std::make_unique<Sender>(socket_, r->setup.downlink, r->setup.seed, config_.mirror);
    r->result.robot_id = r->setup.robot_id;
    index_[r->setup.robot_id] = robots_.size();
    robots_.push_back(std::move(r));
  }
  result_.bound = socket_.local();
}

McRuntime::~McRuntime() = default;

void McRuntime::send(Robot& r, std::span<const std::uint8_t> bytes, const net::Endpoint& to,
                     TimeNs now) {
  if (r.sender->impaired()) {
    r.sender->send(bytes, to, now);
    return;
  }
  std::span<std::uint8_t> slot = batch_.next();
  if (slot.empty()) {  // batch full: send what we have first
    socket_.send_batch(batch_);
    slot = batch_.next();
  }
  std::copy(bytes.begin(), bytes.end(), slot.begin());
  batch_.commit(bytes.size(), to);
  if (config_.mirror.valid()) socket_.send_to(bytes, config_.mirror);
}

void McRuntime::serve(Robot& r, TimeNs now, TimeNs arrival) {
  r.node.tick(now, r.tick);
  if (!r.tick.send || r.active.id == 0) return;
  const int n = r.setup.identified->nv();
  net::Header h;
  h.joints = static_cast<std::uint8_t>(n);
  h.robot_id = r.setup.robot_id;
  h.session = r.active.id;
  h.seq = ++r.command_seq;
  h.send_time = now;
  r.tick.command.seq = h.seq;
  const std::size_t len = net::encode_command(h, r.tick.command, r.active.key, r.out);
  send(r, {r.out.data(), len}, r.active.peer, now);
  ++r.result.commands_sent;
  if (arrival > 0) r.result.service.add(realtime_now() - arrival);
}

void McRuntime::handle(std::span<const std::uint8_t> d, const net::Endpoint& from, TimeNs arrival,
                       TimeNs now) {
  net::Header h;
  const net::WireError e = net::decode_header(d, h);
  const auto robot_it = e == net::WireError::kNone || e == net::WireError::kBadVersion
                            ? index_.find(h.robot_id)
                            : index_.end();
  if (e != net::WireError::kNone &&
      !(e == net::WireError::kBadVersion && robot_it != index_.end())) {
    ++result_.unrouted.refused[static_cast<std::size_t>(e)];
    return;
  }
  if (robot_it == index_.end()) {
    ++result_.unrouted.unknown_robot;
    return;
  }
  Robot& r = *robots_[robot_it->second];
  ReceiveCounters& rc = r.result.received;
  const int n = r.setup.identified->nv();
  // at most a few handshake answers a second per robot: replayed or spoofed
  // HELLOs buy nothing
  const auto answer_allowed = [&] {
    if (now - r.welcome_window_start > kNsPerS) {
      r.welcome_window_start = now;
      r.welcomes_in_window = 0;
    }
    if (++r.welcomes_in_window > config_.max_welcomes_per_second) {
      ++r.result.welcomes_limited;
      return false;
    }
    return true;
  };
  const auto reject = [&](net::RejectReason why, std::uint32_t mine, std::uint32_t theirs) {
    if (!answer_allowed()) return;
    net::Header rh;
    rh.joints = static_cast<std::uint8_t>(n);
    rh.robot_id = r.setup.robot_id;
    rh.seq = ++r.command_seq;
    rh.send_time = now;
    const std::size_t len = net::encode_reject(rh, {why, mine, theirs}, r.hello_key, r.out);
    send(r, {r.out.data(), len}, from, now);
    ++r.result.rejects;
  };

  if (h.type == net::MsgType::kHello || e == net::WireError::kBadVersion) {
    // a HELLO of another version: the header, the HELLO and the tag keep
    // their layout across versions, so it is verified before it is answered
    const bool hello_size =
        d.size() == net::kHeaderSize + net::payload_size(net::MsgType::kHello, h.joints) +
                        ((h.flags & net::kFlagAuthenticated) ? net::kTagSize : 0);
    if (e == net::WireError::kBadVersion && (h.type != net::MsgType::kHello || !hello_size)) {
      ++rc.refused[static_cast<std::size_t>(e)];
      return;
    }
    const net::WireError v = net::verify(d, h, r.hello_key);
    if (v != net::WireError::kNone) {
      ++rc.refused[static_cast<std::size_t>(v)];
      return;
    }
    if (e == net::WireError::kBadVersion) {
      ++rc.refused[static_cast<std::size_t>(e)];
      reject(net::RejectReason::kVersionMismatch, net::kVersion, h.version);
      return;
    }
    if (net::decode_hello(d, r.hello) != net::WireError::kNone) {
      ++rc.refused[static_cast<std::size_t>(net::WireError::kBadSize)];
      return;
    }
    ++rc.handshakes;
    if (h.joints != n)
      return reject(net::RejectReason::kJoints, static_cast<std::uint32_t>(n), h.joints);
    const auto mine = static_cast<std::uint8_t>(r.setup.node.placement == Placement::kCentral
                                                    ? net::Placement8::kCentral
                                                    : net::Placement8::kSplit);
    if (r.hello.placement != mine)
      return reject(net::RejectReason::kPlacement, mine, r.hello.placement);
    if (!answer_allowed()) return;
    Robot::Session& p = r.pending;
    p.id = net::random_u64() | 1;  // never 0
    net::Welcome w;
    w.rc_nonce = r.hello.nonce;
    net::random_bytes(w.mc_nonce);
    p.key = r.setup.psk.present
                ? net::session_key(r.setup.psk, r.setup.robot_id, w.rc_nonce, w.mc_nonce, p.id)
                : net::MacKey{};
    p.peer = from;
    p.replay.reset();
    net::Header wh;
    wh.joints = static_cast<std::uint8_t>(n);
    wh.robot_id = r.setup.robot_id;
    wh.session = p.id;
    wh.seq = ++r.command_seq;
    wh.send_time = now;
    const std::size_t len = net::encode_welcome(wh, w, p.key, r.out);
    send(r, {r.out.data(), len}, from, now);
    ++r.result.welcomes;
    return;
  }
  if (h.type != net::MsgType::kSample) {
    ++rc.wrong_type;
    return;
  }
  Robot::Session* s = h.session != 0 && h.session == r.active.id    ? &r.active
                      : h.session != 0 && h.session == r.pending.id ? &r.pending
                                                                    : nullptr;
  if (s == nullptr) {
    ++rc.wrong_session;
    return;
  }
  if (h.joints != n) {
    ++rc.refused[static_cast<std::size_t>(net::WireError::kBadJoints)];
    return;
  }
  const net::WireError v = net::verify(d, h, s->key);
  if (v != net::WireError::kNone) {
    ++rc.refused[static_cast<std::size_t>(v)];
    return;
  }
  const net::WireError pe = net::decode_sample(d, h, r.sample);
  if (pe != net::WireError::kNone) {
    ++rc.refused[static_cast<std::size_t>(pe)];
    return;
  }
  const net::ReplayWindow::Verdict verdict = s->replay.check_and_mark(h.seq);
  if (verdict == net::ReplayWindow::Verdict::kReplay) {
    ++rc.replayed;
    return;
  }
  if (verdict == net::ReplayWindow::Verdict::kTooOld) {
    ++rc.too_old;
    return;
  }
  if (s == &r.pending) {  // the RC speaks in the new session: it becomes the active one
    r.active = r.pending;
    r.pending = {};
    r.node.begin_session();
    ++r.result.sessions;
  }
  r.active.peer = from;
  ++rc.accepted;
  ++r.result.samples;
  if (!r.node.receive(r.sample)) {
    ++r.result.stale_samples;
    return;
  }
  if (mc_serves_on_arrival(r.setup.node.placement)) serve(r, now, arrival);
}

McRunResult McRuntime::run() {
  begin();
  while (cycle()) {
  }
  return finish();
}

void McRuntime::begin() {
  result_.rt = rt::apply(config_.rt);
  // the impairment threads release delayed datagrams: just below the loop
  if (result_.rt.fifo)
    for (auto& r : robots_)
      if (r->sender->impaired() &&
          !r->sender->set_fifo_priority(std::max(1, config_.rt.priority - 1)))
        result_.rt.warnings.push_back(
            cat("robot ", r->setup.robot_id, ": the impairment thread stays off SCHED_FIFO"));
  deadline_ = rt::now() + config_.period;
  end_ = config_.duration > 0 ? rt::now() + config_.duration : 0;
  for (const auto& r : robots_) any_central_ |= !mc_serves_on_arrival(r->setup.node.placement);
}

bool McRuntime::cycle() {
  if (stop_.load() || (end_ != 0 && rt::now() >= end_)) return false;
  // wait for datagrams or the next deadline, whichever comes first
  pollfd pfd{socket_.fd(), POLLIN, 0};
  const TimeNs wait = std::max<TimeNs>(0, deadline_ - rt::now());
  timespec ts{static_cast<time_t>(wait / kNsPerS), static_cast<long>(wait % kNsPerS)};
  ::ppoll(&pfd, 1, &ts, nullptr);
  TimeNs now = rt::now();
  for (int got; (got = socket_.receive_batch(*rbatch_)) > 0;) {
    for (int i = 0; i < got; ++i) {
      if (rbatch_->truncated(i)) {
        ++result_.unrouted.truncated;
        continue;
      }
      handle(rbatch_->datagram(i), rbatch_->source(i), rbatch_->arrival(i), now);
    }
    if (got < net::RecvBatch::kCapacity) break;
  }
  socket_.send_batch(batch_);
  now = rt::now();
  if (now >= deadline_) {
    // the periodic part: central robots tick on the newest sample they sent
    rt::CycleStats& stats = result_.cycles;
    stats.wakeup.add(now - deadline_);
    const TimeNs start = now;
    if (any_central_)
      for (auto& rp : robots_)
        if (!mc_serves_on_arrival(rp->setup.node.placement)) serve(*rp, now, 0);
    socket_.send_batch(batch_);
    const TimeNs finish_t = rt::now();
    stats.compute.add(finish_t - start);
    ++stats.cycles;
    deadline_ += config_.period;
    if (finish_t > deadline_) {
      ++stats.overruns;
      const TimeNs late = (finish_t - deadline_) / config_.period;
      stats.missed_periods += static_cast<std::uint64_t>(late);
      deadline_ += late * config_.period;
    }
  }
  return true;
}

McRunResult McRuntime::finish() {
  // what arrived before the stop is still counted (and answered)
  const TimeNs now = rt::now();
  for (int got; (got = socket_.receive_batch(*rbatch_)) > 0;) {
    for (int i = 0; i < got; ++i) {
      if (rbatch_->truncated(i))
        ++result_.unrouted.truncated;
      else
        handle(rbatch_->datagram(i), rbatch_->source(i), rbatch_->arrival(i), now);
    }
  }
  socket_.send_batch(batch_);
  McRunResult out = std::move(result_);
  for (auto& rp : robots_) {
    rp->result.injected_losses = rp->sender->injected_losses();
    out.robots.push_back(rp->result);
  }
  return out;
}

}  // namespace splitloop::node
