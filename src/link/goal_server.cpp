#include "splitloop/link/goal_server.hpp"

#include <cstdlib>

namespace splitloop::link {

GoalServer::GoalServer(const net::MacKey& commander_key, TimeNs freshness, TimeNs started) noexcept
    : key_(commander_key), freshness_(freshness), started_(started) {}

GoalServer::Commander* GoalServer::commander(std::uint64_t id, TimeNs now) noexcept {
  Commander* free = nullptr;
  for (Commander& c : commanders_) {
    if (c.id == id) return &c;
    // a slot whose commander sent nothing fresh any more can be reused: none
    // of its goals can pass the freshness check again
    if (!free && (c.id == 0 || now - c.last > 2 * freshness_)) free = &c;
  }
  if (!free) return nullptr;
  *free = Commander{};
  free->id = id;
  return free;
}

GoalServer::Verdict GoalServer::on_datagram(std::span<const std::uint8_t> d, TimeNs now,
                                            net::Header& h, net::Goal& goal,
                                            net::GoalStatus& status) noexcept {
  ReceiveCounters& c = counters_.received;
  if (d.size() > net::kMaxDatagram) {
    ++c.truncated;
    return Verdict::kDrop;
  }
  if (const net::WireError e = net::decode_header(d, h); e != net::WireError::kNone) {
    ++c.refused[static_cast<std::size_t>(e)];
    return Verdict::kDrop;
  }
  if (h.type != net::MsgType::kGoal) {
    ++c.wrong_type;
    return Verdict::kDrop;
  }
  // the key of this robot id (derived for any id: an unknown robot is
  // answered as such, to a holder of the commander key only)
  const net::MacKey robot_key = net::goal_key(key_, h.robot_id);
  if (const net::WireError e = net::verify(d, h, robot_key); e != net::WireError::kNone) {
    ++c.refused[static_cast<std::size_t>(e)];
    return Verdict::kDrop;
  }
  if (const net::WireError e = net::decode_goal(d, h, goal); e != net::WireError::kNone) {
    ++c.refused[static_cast<std::size_t>(e)];
    return Verdict::kDrop;
  }
  status = net::GoalStatus{};
  status.q = status.q_ref = Vec::Zero(h.joints);
  if (h.session == 0) {  // no commander id
    ++c.refused[static_cast<std::size_t>(net::WireError::kBadField)];
    return Verdict::kDrop;
  }
  // |now - send time| without overflow, whatever the send time says
  const auto un = static_cast<std::uint64_t>(now), us = static_cast<std::uint64_t>(h.send_time);
  const std::uint64_t skew = h.send_time > now ? us - un : un - us;
  if (h.send_time < started_ || skew > static_cast<std::uint64_t>(freshness_)) {
    ++counters_.stale;
    status.verdict = net::GoalVerdict::kStale;
    status.detail = static_cast<std::uint32_t>(
        std::min<std::uint64_t>(skew / static_cast<std::uint64_t>(kNsPerMs), 0xFFFFFFFF));
    return Verdict::kAnswer;
  }
  Commander* who = commander(h.session, now);
  if (!who) {
    ++counters_.busy;
    status.verdict = net::GoalVerdict::kBusy;
    status.detail = kCommanders;
    return Verdict::kAnswer;
  }
  switch (who->window.check_and_mark(h.seq)) {
    case net::ReplayWindow::Verdict::kReplay:
      ++c.replayed;
      return Verdict::kDrop;
    case net::ReplayWindow::Verdict::kTooOld:
      ++c.too_old;
      return Verdict::kDrop;
    default:
      break;
  }
  who->last = std::max(who->last, h.send_time);
  goal.age = h.send_time < now ? now - h.send_time : 0;  // within the freshness window here
  ++c.accepted;
  ++counters_.goals;
  return Verdict::kGoal;
}

std::size_t GoalServer::answer(const net::Header& h, const net::GoalStatus& status, TimeNs now,
                               std::span<std::uint8_t> out) noexcept {
  net::Header a;
  a.type = net::MsgType::kGoalStatus;
  a.joints = static_cast<std::uint8_t>(status.q.size());
  a.robot_id = h.robot_id;
  a.session = h.session;
  a.seq = h.seq;
  a.send_time = now;
  const std::size_t n = net::encode_goal_status(a, status, net::goal_key(key_, h.robot_id), out);
  if (n > 0) ++counters_.answers;
  return n;
}

}  // namespace splitloop::link
