#include "splitloop/link/rc_link.hpp"

#include "splitloop/core/error.hpp"

namespace splitloop::link {
namespace {

const char* placement_name(std::uint32_t p8) {
  return p8 == static_cast<std::uint32_t>(net::Placement8::kCentral) ? "central"
         : p8 == static_cast<std::uint32_t>(net::Placement8::kSplit) ? "split"
                                                                     : "unknown";
}

}  // namespace

RcLink::RcLink(const RcLinkConfig& config)
    : config_(config), placement8_(wire_placement(config.placement, "RC", config.robot_id)) {
  if (config_.psk.present) hello_key_ = net::hello_key(config_.psk, config_.robot_id);
  new_nonce();
}

void RcLink::new_nonce() noexcept {
  net::random_bytes(nonce_);
  cookie_ = {};
  nonce_used_ = false;
}

std::size_t RcLink::hello(TimeNs now, bool wanted, std::span<std::uint8_t> out) noexcept {
  if (!wanted || (hello_sent_ && now - last_hello_ < config_.hello_interval)) return 0;
  if (nonce_used_) new_nonce();  // that nonce opened a session: this HELLO opens another
  hello_sent_ = true;
  last_hello_ = now;
  const net::Header h = header_for(net::MsgType::kHello, config_.joints, config_.robot_id, 0,
                                   ++counters_.hellos_sent, now);
  return net::encode_hello(h, {placement8_, config_.period_us, nonce_, cookie_}, hello_key_, out);
}

std::size_t RcLink::encode_sample(const net::Sample& s, TimeNs now,
                                  std::span<std::uint8_t> out) noexcept {
  if (!session_.open()) return 0;
  ++session_.sent;
  const net::Header h =
      header_for(net::MsgType::kSample, config_.joints, config_.robot_id, session_.id, s.seq, now);
  return net::encode_sample(h, s, session_.key, out);
}

RcLink::Event RcLink::on_datagram(std::span<const std::uint8_t> d, const net::Header& h,
                                  net::WireError e, TimeNs now, net::Command& command,
                                  std::span<std::uint8_t> reply, std::size_t& reply_len) noexcept {
  reply_len = 0;
  ReceiveCounters& c = counters_.received;
  const auto refuse = [&](net::WireError why) {
    ++c.refused[static_cast<std::size_t>(why)];
    if (why == net::WireError::kUnauthenticated) ++answers_failing_tag_;
    return Event::kNone;
  };
  if (h.type == net::MsgType::kReject) return on_reject(d, h, e);
  if (e != net::WireError::kNone) return refuse(e);
  if (net::message_type(h.type).from != net::Side::kMc) {
    ++c.wrong_type;  // what an RC sends, never takes
    return Event::kNone;
  }
  switch (h.type) {
    case net::MsgType::kCookie: {
      if (const net::WireError v = net::verify(d, h, hello_key_); v != net::WireError::kNone)
        return refuse(v);
      net::Cookie ck;
      net::decode_cookie(d, ck);
      if (ck.rc_nonce != nonce_ || nonce_used_) {
        ++c.wrong_session;  // for an older HELLO
        return Event::kNone;
      }
      ++c.handshakes;
      ++counters_.cookies;
      cookie_ = ck.cookie;
      // the cookie proves we receive here: HELLO again with it, now
      hello_sent_ = false;
      reply_len = hello(now, true, reply);
      return Event::kNone;
    }
    case net::MsgType::kWelcome: {
      // tagged with the key of the session it opens, which only an MC that
      // holds the PSK and saw our nonce can derive: read its nonce, derive, verify
      net::Welcome w;
      net::decode_welcome(d, w);
      const net::MacKey key = config_.psk.present ? net::session_key(config_.psk, config_.robot_id,
                                                                     nonce_, w.mc_nonce, h.session)
                                                  : net::MacKey{};
      if (const net::WireError v = net::verify(d, h, key); v != net::WireError::kNone)
        return refuse(v);
      if (h.session != 0 && h.session == session_.id) {
        ++c.replayed;  // the same WELCOME again
        return Event::kNone;
      }
      if (w.rc_nonce != nonce_ || nonce_used_ || h.session == 0) {
        ++c.wrong_session;  // an answer to an older HELLO
        return Event::kNone;
      }
      ++c.handshakes;
      ++counters_.sessions;
      session_ = {};
      session_.id = h.session;
      session_.key = key;
      session_.rc_nonce = nonce_;
      session_.last_heard = now;
      nonce_used_ = true;
      return Event::kSession;
    }
    case net::MsgType::kModelTerm:
    case net::MsgType::kTorque: {
      const net::MsgType expected = config_.placement == node::Placement::kCentral
                                        ? net::MsgType::kTorque
                                        : net::MsgType::kModelTerm;
      if (h.type != expected) {
        ++c.wrong_type;  // the other placement's command
        return Event::kNone;
      }
      if (!session_.open() || h.session != session_.id) {
        ++c.wrong_session;
        return Event::kNone;
      }
      if (!accept(session_, d, h, config_.joints, c,
                  [&](std::span<const std::uint8_t> b, const net::Header& hh) {
                    return net::decode_command(b, hh, command);
                  }))
        return Event::kNone;
      ++c.accepted;
      session_.last_heard = now;
      return Event::kCommand;
    }
    default:  // every type the MC sends has its case above
      ++c.wrong_type;
      return Event::kNone;
  }
}

bool RcLink::own_value(const net::Reject& r) const noexcept {
  switch (r.reason) {
    case net::RejectReason::kVersionMismatch:
      return r.found == net::kVersion;
    case net::RejectReason::kJoints:
      return r.found == static_cast<std::uint32_t>(config_.joints);
    case net::RejectReason::kPlacement:
      return r.found == placement8_;
    case net::RejectReason::kPeriod:
      return r.found == config_.period_us;
    case net::RejectReason::kBusy:
      return true;
    case net::RejectReason::kUnauthenticated:
      return r.found == (config_.psk.present ? 1u : 0u);
  }
  return false;
}

RcLink::Event RcLink::on_reject(std::span<const std::uint8_t> d, const net::Header& h,
                                net::WireError e) noexcept {
  ReceiveCounters& c = counters_.received;
  const auto refuse = [&](net::WireError why) {
    ++c.refused[static_cast<std::size_t>(why)];
    if (why == net::WireError::kUnauthenticated) ++answers_failing_tag_;
    return Event::kNone;
  };
  const bool tagged = (h.flags & net::kFlagAuthenticated) != 0;
  // a REJECT of another version keeps version 2's layout (the MC tells us its version in it)
  if (e == net::WireError::kBadVersion && d.size() != net::reject_size(tagged)) return refuse(e);
  if (e != net::WireError::kNone && e != net::WireError::kBadVersion) return refuse(e);
  net::Reject r;
  if (const net::WireError p = net::decode_reject(d, r); p != net::WireError::kNone)
    return refuse(p);
  const bool unverifiable = r.reason == net::RejectReason::kUnauthenticated;
  if (!unverifiable)
    if (const net::WireError v = net::verify(d, h, hello_key_); v != net::WireError::kNone)
      return refuse(v);
  if (r.rc_nonce != nonce_ || nonce_used_ || !own_value(r)) {
    ++c.wrong_session;  // not an answer to our current HELLO, or not about us
    return Event::kNone;
  }
  if (unverifiable) {
    // the MC cannot verify our HELLO, so it cannot tag its answer either:
    // counted as the unauthenticated datagram it is, reported, and believed
    // only where nothing is authenticated anyway
    ++counters_.unverified_rejects;
    unverified_ = r;
    if (config_.psk.present || tagged) {
      ++c.refused[static_cast<std::size_t>(net::WireError::kUnauthenticated)];
      return Event::kNone;
    }
  }
  ++c.handshakes;
  refusal_ = r;
  refusal_version_ = h.version;
  refused_ = true;
  return Event::kRefused;
}

std::string RcLink::failure() const {
  if (!refused_) return "";
  const std::uint32_t id = config_.robot_id;
  const net::Reject& r = refusal_;
  switch (r.reason) {
    case net::RejectReason::kVersionMismatch:
      return cat("the MC speaks protocol version ", r.expected, ", this RC speaks version ",
                 static_cast<int>(net::kVersion));
    case net::RejectReason::kJoints:
      return cat("the MC refused robot ", id, ": its joint count is ", r.expected,
                 ", this RC's is ", r.found);
    case net::RejectReason::kPlacement:
      return cat("the MC refused robot ", id, ": its placement is ", placement_name(r.expected),
                 " (", r.expected, "), this RC's is ", placement_name(r.found), " (", r.found, ")");
    case net::RejectReason::kPeriod:
      return cat("the MC refused robot ", id, ": its RC period is ", r.expected,
                 " us, this RC's is ", r.found, " us");
    case net::RejectReason::kBusy:
      return cat("the MC refused robot ", id, ": it has no room for another session");
    case net::RejectReason::kUnauthenticated:
      return cat("the MC refused robot ", id,
                 ": it requires authentication, and this RC runs without a key (key: none)");
  }
  return "the MC refused";
}

std::string RcLink::diagnosis() const {
  std::string out;
  const std::uint32_t id = config_.robot_id;
  if (counters_.unverified_rejects > 0) {
    const net::Reject& r = unverified_;
    const char* why =
        r.expected == 0
            ? "it runs this robot without authentication (key: none) and this RC has a key"
        : r.found == 0 ? "it requires a key and this RC has none"
                       : "its key for this robot is not this RC's key: give both the same file";
    out += cat("the MC answered ", counters_.unverified_rejects, " HELLO(s) for robot ", id,
               " that it cannot verify them: ", why,
               " (that answer cannot be authenticated, so it is reported, not trusted)");
  }
  if (answers_failing_tag_ > 0)
    out += cat(out.empty() ? "" : "; ", answers_failing_tag_,
               " answer(s) failed verification under this RC's key for robot ", id,
               " (an MC with another key?)");
  return out;
}

}  // namespace splitloop::link
