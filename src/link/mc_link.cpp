#include "splitloop/link/mc_link.hpp"

#include "splitloop/core/error.hpp"

namespace splitloop::link {

McLink::McLink(const McLinkConfig& config)
    : config_(config), placement8_(wire_placement(config.placement, "MC", config.robot_id)) {
  if (config_.joints < 1 || config_.joints > kMaxJoints)
    throw Error(expected_found(cat("MC robot ", config_.robot_id, " joints"),
                               cat("1..", kMaxJoints), cat(config_.joints)));
  if (config_.psk.present) hello_key_ = net::hello_key(config_.psk, config_.robot_id);
}

std::size_t McLink::answer(std::size_t len, const net::Endpoint& to, TimeNs now,
                           Admission& admission, std::uint64_t& sent) noexcept {
  if (len == 0) return 0;
  if (!admission.answers.allow(to, config_.robot_id, now)) {
    ++counters_.answers_limited;
    return 0;
  }
  ++sent;
  return len;
}

std::size_t McLink::reject(const net::Header& hello, const net::Nonce& nonce, net::RejectReason why,
                           std::uint32_t expected, std::uint32_t found, const net::Endpoint& from,
                           TimeNs now, Admission& admission, std::span<std::uint8_t> out) noexcept {
  const net::Header h =
      header_for(net::MsgType::kReject, config_.joints, config_.robot_id, 0, hello.seq, now);
  const net::Reject r{why, expected, found, nonce};
  // an HELLO that cannot be verified gets an answer that cannot be either:
  // the RC reports it, never trusts it
  const net::MacKey& key = why == net::RejectReason::kUnauthenticated ? net::MacKey{} : hello_key_;
  const std::size_t len = hello.version == 1 ? net::encode_reject_v1(h, r, key, out)
                                             : net::encode_reject(h, r, key, out);
  return answer(len, from, now, admission, counters_.rejects);
}

std::size_t McLink::welcome(const net::Header& hello, const net::Endpoint& from, TimeNs now,
                            Admission& admission, std::span<std::uint8_t> out) noexcept {
  const net::Header h = header_for(net::MsgType::kWelcome, config_.joints, config_.robot_id,
                                   pending_.id, hello.seq, now);
  const std::size_t len = net::encode_welcome(h, {pending_.rc_nonce, mc_nonce_}, pending_.key, out);
  return answer(len, from, now, admission, counters_.welcomes);
}

bool McLink::used(const net::Nonce& nonce) const noexcept {
  const std::size_t n = std::min(used_count_, kUsedNonces);
  for (std::size_t i = 0; i < n; ++i)
    if (used_[i] == nonce) return true;
  return false;
}

McLink::Result McLink::on_datagram(std::span<const std::uint8_t> d, const net::Header& h,
                                   net::WireError e, const net::Endpoint& from, TimeNs now,
                                   Admission& admission, net::Sample& sample,
                                   std::span<std::uint8_t> out) noexcept {
  if (h.type == net::MsgType::kHello) return on_hello(d, h, e, from, now, admission, out);
  ReceiveCounters& c = counters_.received;
  if (e != net::WireError::kNone) {  // another version, not a HELLO: nothing to answer
    ++c.refused[static_cast<std::size_t>(e)];
    return {};
  }
  if (net::message_type(h.type).from != net::Side::kRc) {
    ++c.wrong_type;  // what an MC sends, never takes
    return {};
  }
  return on_sample(d, h, from, now, sample);
}

McLink::Result McLink::on_hello(std::span<const std::uint8_t> d, const net::Header& h,
                                net::WireError e, const net::Endpoint& from, TimeNs now,
                                Admission& admission, std::span<std::uint8_t> out) noexcept {
  ReceiveCounters& c = counters_.received;
  const auto refuse = [&](net::WireError why) {
    ++c.refused[static_cast<std::size_t>(why)];
    return Result{};
  };
  // Every version's HELLO starts with placement, period and nonce, and ends
  // with the tag when flagged: enough to answer it in any version.
  net::Hello hello;
  if (net::decode_hello_prefix(d, h, hello) != net::WireError::kNone)
    return refuse(e == net::WireError::kBadVersion ? e : net::WireError::kBadSize);
  if (const net::WireError v = net::verify(d, h, hello_key_); v != net::WireError::kNone) {
    refuse(v);
    const bool tagged = (h.flags & net::kFlagAuthenticated) != 0;
    return {reject(h, hello.nonce, net::RejectReason::kUnauthenticated, config_.psk.present ? 1 : 0,
                   tagged ? 1 : 0, from, now, admission, out)};
  }
  if (e == net::WireError::kBadVersion) {
    refuse(e);
    return {reject(h, hello.nonce, net::RejectReason::kVersionMismatch, net::kVersion, h.version,
                   from, now, admission, out)};
  }
  if (const net::WireError p = net::decode_hello(d, hello); p != net::WireError::kNone)
    return refuse(p);
  ++c.handshakes;
  const auto mismatch = [&](net::RejectReason why, std::uint32_t mine, std::uint32_t theirs) {
    return Result{reject(h, hello.nonce, why, mine, theirs, from, now, admission, out)};
  };
  if (h.joints != config_.joints)
    return mismatch(net::RejectReason::kJoints, static_cast<std::uint32_t>(config_.joints),
                    h.joints);
  if (hello.placement != placement8_)
    return mismatch(net::RejectReason::kPlacement, placement8_, hello.placement);
  if (hello.period_us != config_.period_us)
    return mismatch(net::RejectReason::kPeriod, config_.period_us, hello.period_us);

  // No valid cookie for this nonce from this address: ask for one, keep nothing.
  if (!admission.cookies.valid(hello.cookie, config_.robot_id, hello.nonce, from, now)) {
    const net::Header ch =
        header_for(net::MsgType::kCookie, config_.joints, config_.robot_id, 0, h.seq, now);
    const net::Cookie cookie{hello.nonce,
                             admission.cookies.make(config_.robot_id, hello.nonce, from, now)};
    return {answer(net::encode_cookie(ch, cookie, hello_key_, out), from, now, admission,
                   counters_.cookies)};
  }
  // A nonce that opened a session already: the same WELCOME again if that
  // session is still pending (the first was lost), never a new session.
  if (pending_.open() && hello.nonce == pending_.rc_nonce) {
    ++counters_.hellos_repeated;
    return {welcome(h, from, now, admission, out)};
  }
  if (used(hello.nonce)) {
    ++counters_.hellos_repeated;
    return {};
  }
  pending_ = {};
  pending_.id = net::random_u64() | 1;  // never 0
  pending_.rc_nonce = hello.nonce;
  pending_.peer = from;
  pending_.last_heard = now;
  net::random_bytes(mc_nonce_);
  pending_.key = config_.psk.present ? net::session_key(config_.psk, config_.robot_id, hello.nonce,
                                                        mc_nonce_, pending_.id)
                                     : net::MacKey{};
  used_[used_count_++ % kUsedNonces] = hello.nonce;
  return {welcome(h, from, now, admission, out)};
}

McLink::Result McLink::on_sample(std::span<const std::uint8_t> d, const net::Header& h,
                                 const net::Endpoint& from, TimeNs now,
                                 net::Sample& sample) noexcept {
  ReceiveCounters& c = counters_.received;
  Session* s = h.session == 0             ? nullptr
               : h.session == active_.id  ? &active_
               : h.session == pending_.id ? &pending_
                                          : nullptr;
  if (s == nullptr) {
    ++c.wrong_session;
    return {};
  }
  if (!accept(*s, d, h, config_.joints, c,
              [&](std::span<const std::uint8_t> b, const net::Header& hh) {
                return net::decode_sample(b, hh, sample);
              }))
    return {};
  Result r;
  if (s == &pending_) {  // the RC speaks in the new session: it becomes the active one
    active_ = pending_;
    pending_ = {};
    ++counters_.sessions;
    r.new_session = true;
  }
  active_.peer = from;  // commands follow the RC wherever it sends from
  active_.last_heard = now;
  ++c.accepted;
  r.sample = true;
  return r;
}

std::size_t McLink::encode_command(const net::Command& c, TimeNs now,
                                   std::span<std::uint8_t> out) noexcept {
  if (!active_.open()) return 0;
  const net::MsgType type =
      c.kind == net::CommandKind::kTorque ? net::MsgType::kTorque : net::MsgType::kModelTerm;
  const net::Header h =
      header_for(type, config_.joints, config_.robot_id, active_.id, ++active_.sent, now);
  return net::encode_command(h, c, active_.key, out);
}

void McLink::expire(TimeNs now) noexcept {
  if (active_.open() && now - active_.last_heard > config_.session_timeout) {
    active_ = {};
    ++counters_.sessions_expired;
  }
  if (pending_.open() && now - pending_.last_heard > config_.session_timeout) pending_ = {};
}

}  // namespace splitloop::link
