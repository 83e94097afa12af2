#include "splitloop/net/wire.hpp"

#include <sodium.h>

#include <cmath>
#include <cstring>

namespace splitloop::net {
namespace {

// ---- explicit little-endian byte access

class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) : out_(out) {}
  bool ok() const noexcept { return ok_; }
  std::size_t size() const noexcept { return at_; }
  void u8(std::uint8_t v) noexcept { put(&v, 1); }
  void u32(std::uint32_t v) noexcept {
    std::uint8_t b[4];
    for (int i = 0; i < 4; ++i) b[i] = static_cast<std::uint8_t>(v >> (8 * i));
    put(b, 4);
  }
  void u64(std::uint64_t v) noexcept {
    std::uint8_t b[8];
    for (int i = 0; i < 8; ++i) b[i] = static_cast<std::uint8_t>(v >> (8 * i));
    put(b, 8);
  }
  void i64(std::int64_t v) noexcept { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v) noexcept {
    std::uint64_t bits;
    std::memcpy(&bits, &v, 8);  // IEEE 754 binary64, little-endian on the wire
    u64(bits);
  }
  void bytes(const std::uint8_t* p, std::size_t n) noexcept { put(p, n); }

 private:
  void put(const std::uint8_t* p, std::size_t n) noexcept {
    if (!ok_ || at_ + n > out_.size()) {
      ok_ = false;
      return;
    }
    std::memcpy(out_.data() + at_, p, n);
    at_ += n;
  }
  std::span<std::uint8_t> out_;
  std::size_t at_ = 0;
  bool ok_ = true;
};

class Reader {
 public:
  Reader(std::span<const std::uint8_t> in, std::size_t at) : in_(in), at_(at) {}
  std::uint8_t u8() noexcept { return in_[at_++]; }
  std::uint32_t u32() noexcept {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v |= static_cast<std::uint32_t>(in_[at_ + static_cast<std::size_t>(i)]) << (8 * i);
    at_ += 4;
    return v;
  }
  std::uint64_t u64() noexcept {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i)
      v |= static_cast<std::uint64_t>(in_[at_ + static_cast<std::size_t>(i)]) << (8 * i);
    at_ += 8;
    return v;
  }
  std::int64_t i64() noexcept { return static_cast<std::int64_t>(u64()); }
  double f64() noexcept {
    const std::uint64_t bits = u64();
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
  }
  void bytes(std::uint8_t* p, std::size_t n) noexcept {
    std::memcpy(p, in_.data() + at_, n);
    at_ += n;
  }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t at_;
};

bool known(std::uint8_t t) noexcept { return message_type(t) != nullptr; }

// Version 1's HELLO payload: placement, period_us, nonce. Every later
// version's HELLO starts with these, at these offsets.
constexpr std::size_t kHelloV1Payload = 1 + 4 + kNonceSize;

void write_header(Writer& w, const Header& h, bool authenticated) noexcept {
  w.u32(kMagic);
  w.u8(kVersion);
  w.u8(static_cast<std::uint8_t>(h.type));
  w.u8(static_cast<std::uint8_t>((h.flags & ~kFlagAuthenticated) |
                                 (authenticated ? kFlagAuthenticated : 0)));
  w.u8(h.joints);
  w.u32(h.robot_id);
  w.u64(h.session);
  w.u64(h.seq);
  w.i64(h.send_time);
}

/// Appends the tag (if keyed) and returns the datagram size, 0 on overflow.
std::size_t finish(Writer& w, const MacKey& key, std::span<std::uint8_t> out) noexcept {
  if (key.present) {
    std::array<std::uint8_t, kTagSize> tag;
    mac(key, out.first(w.size()), tag);
    w.bytes(tag.data(), tag.size());
  }
  return w.ok() ? w.size() : 0;
}

template <typename Body>
std::size_t encode(Header h, MsgType type, const MacKey& key, std::span<std::uint8_t> out,
                   Body&& body) noexcept {
  h.type = type;
  Writer w(out);
  write_header(w, h, key.present);
  body(w);
  return finish(w, key, out);
}

}  // namespace

const char* to_string(WireError e) noexcept {
  switch (e) {
    case WireError::kNone:
      return "ok";
    case WireError::kTooShort:
      return "too-short";
    case WireError::kBadMagic:
      return "bad-magic";
    case WireError::kBadVersion:
      return "bad-version";
    case WireError::kBadType:
      return "bad-type";
    case WireError::kBadFlags:
      return "bad-flags";
    case WireError::kBadJoints:
      return "bad-joint-count";
    case WireError::kBadSize:
      return "bad-size";
    case WireError::kBadField:
      return "bad-field";
    case WireError::kNotFinite:
      return "not-finite";
    case WireError::kUnauthenticated:
      return "unauthenticated";
    case WireError::kUnexpectedTag:
      return "unexpected-tag";
  }
  return "?";
}

static_assert(sizeof(crypto_generichash_blake2b_state) == sizeof(MacKey::keyed_state));
static_assert(alignof(crypto_generichash_blake2b_state) <= alignof(MacKey));

void prepare_mac(MacKey& key) noexcept {
  crypto_generichash_blake2b_state st;
  crypto_generichash_blake2b_init(&st, key.bytes.data(), key.bytes.size(), kTagSize);
  std::memcpy(key.keyed_state.data(), &st, sizeof st);
  key.prepared = true;
}

void mac(const MacKey& key, std::span<const std::uint8_t> data,
         std::array<std::uint8_t, kTagSize>& tag) noexcept {
  if (!key.prepared) {
    crypto_generichash(tag.data(), tag.size(), data.data(), data.size(), key.bytes.data(),
                       key.bytes.size());
    return;
  }
  // the state after the key block, copied: BLAKE2b's keyed mode as if from the start
  crypto_generichash_blake2b_state st;
  std::memcpy(&st, key.keyed_state.data(), sizeof st);
  crypto_generichash_blake2b_update(&st, data.data(), data.size());
  crypto_generichash_blake2b_final(&st, tag.data(), tag.size());
}

std::size_t encode_hello(const Header& h, const Hello& p, const MacKey& key,
                         std::span<std::uint8_t> out) noexcept {
  return encode(h, MsgType::kHello, key, out, [&](Writer& w) {
    w.u8(p.placement);
    w.u32(p.period_us);
    w.bytes(p.nonce.data(), p.nonce.size());
    w.bytes(p.cookie.data(), p.cookie.size());
  });
}

std::size_t encode_cookie(const Header& h, const Cookie& p, const MacKey& key,
                          std::span<std::uint8_t> out) noexcept {
  return encode(h, MsgType::kCookie, key, out, [&](Writer& w) {
    w.bytes(p.rc_nonce.data(), p.rc_nonce.size());
    w.bytes(p.cookie.data(), p.cookie.size());
  });
}

std::size_t encode_welcome(const Header& h, const Welcome& p, const MacKey& key,
                           std::span<std::uint8_t> out) noexcept {
  return encode(h, MsgType::kWelcome, key, out, [&](Writer& w) {
    w.bytes(p.rc_nonce.data(), p.rc_nonce.size());
    w.bytes(p.mc_nonce.data(), p.mc_nonce.size());
  });
}

std::size_t encode_reject(const Header& h, const Reject& p, const MacKey& key,
                          std::span<std::uint8_t> out) noexcept {
  return encode(h, MsgType::kReject, key, out, [&](Writer& w) {
    w.u8(static_cast<std::uint8_t>(p.reason));
    w.u32(p.expected);
    w.u32(p.found);
    w.bytes(p.rc_nonce.data(), p.rc_nonce.size());
  });
}

std::size_t encode_reject_v1(const Header& h, const Reject& p, const MacKey& key,
                             std::span<std::uint8_t> out) noexcept {
  return encode(h, MsgType::kReject, key, out, [&](Writer& w) {
    w.u8(static_cast<std::uint8_t>(p.reason));
    w.u32(p.expected);
    w.u32(p.found);
  });
}

std::size_t encode_sample(const Header& h, const Sample& p, const MacKey& key,
                          std::span<std::uint8_t> out) noexcept {
  if (p.q.size() != h.joints || p.v.size() != h.joints) return 0;
  return encode(h, MsgType::kSample, key, out, [&](Writer& w) {
    w.i64(p.t_sample);
    w.u8(p.safe ? 1 : 0);
    for (int i = 0; i < h.joints; ++i) w.f64(p.q[i]);
    for (int i = 0; i < h.joints; ++i) w.f64(p.v[i]);
  });
}

std::size_t encode_command(const Header& h, const Command& c, const MacKey& key,
                           std::span<std::uint8_t> out) noexcept {
  if (c.values.size() != h.joints) return 0;
  const MsgType type = c.kind == CommandKind::kTorque ? MsgType::kTorque : MsgType::kModelTerm;
  return encode(h, type, key, out, [&](Writer& w) {
    w.u64(c.sample_seq);
    w.i64(c.t_sample);
    for (int i = 0; i < h.joints; ++i) w.f64(c.values[i]);
  });
}

std::size_t encode_goal(const Header& h, const Goal& g, const MacKey& key,
                        std::span<std::uint8_t> out) noexcept {
  if (g.q.size() != h.joints) return 0;
  return encode(h, MsgType::kGoal, key, out, [&](Writer& w) {
    w.u8(static_cast<std::uint8_t>(g.kind));
    w.u8(0);  // reserved
    w.f64(g.min_duration_s);
    for (int i = 0; i < h.joints; ++i) w.f64(g.q[i]);
  });
}

std::size_t encode_goal_status(const Header& h, const GoalStatus& g, const MacKey& key,
                               std::span<std::uint8_t> out) noexcept {
  if (g.q.size() != h.joints || g.q_ref.size() != h.joints) return 0;
  return encode(h, MsgType::kGoalStatus, key, out, [&](Writer& w) {
    w.u8(static_cast<std::uint8_t>(g.verdict));
    w.u8(g.state);
    w.u32(g.detail);
    w.f64(g.duration_s);
    w.f64(g.remaining_s);
    for (int i = 0; i < h.joints; ++i) w.f64(g.q[i]);
    for (int i = 0; i < h.joints; ++i) w.f64(g.q_ref[i]);
  });
}

WireError decode_header(std::span<const std::uint8_t> in, Header& h) noexcept {
  if (in.size() < kHeaderSize) return WireError::kTooShort;
  Reader r(in, 0);
  if (r.u32() != kMagic) return WireError::kBadMagic;
  h.version = r.u8();
  const std::uint8_t type = r.u8();
  h.flags = r.u8();
  h.joints = r.u8();
  h.robot_id = r.u32();
  h.session = r.u64();
  h.seq = r.u64();
  h.send_time = r.i64();
  if (known(type)) h.type = static_cast<MsgType>(type);
  // the header keeps this layout in every version: a peer of another
  // version is read this far, so that it can be told which version we speak
  if (h.version != kVersion) return WireError::kBadVersion;
  if (!known(type)) return WireError::kBadType;
  if (h.flags & kFlagsReserved) return WireError::kBadFlags;
  if (h.joints > kMaxJoints || h.joints == 0) return WireError::kBadJoints;
  const std::size_t tag = (h.flags & kFlagAuthenticated) ? kTagSize : 0;
  if (in.size() != kHeaderSize + payload_size(h.type, h.joints) + tag) return WireError::kBadSize;
  return WireError::kNone;
}

WireError verify(std::span<const std::uint8_t> in, const Header& h, const MacKey& key) noexcept {
  const bool tagged = (h.flags & kFlagAuthenticated) != 0;
  if (!key.present) return tagged ? WireError::kUnexpectedTag : WireError::kNone;
  if (!tagged || in.size() < kHeaderSize + kTagSize) return WireError::kUnauthenticated;
  std::array<std::uint8_t, kTagSize> expected;
  const std::size_t body = in.size() - kTagSize;
  mac(key, in.first(body), expected);
  return sodium_memcmp(expected.data(), in.data() + body, kTagSize) == 0
             ? WireError::kNone
             : WireError::kUnauthenticated;
}

WireError decode_hello_prefix(std::span<const std::uint8_t> in, const Header& h,
                              Hello& p) noexcept {
  const std::size_t tag = (h.flags & kFlagAuthenticated) ? kTagSize : 0;
  if (in.size() < kHeaderSize + kHelloV1Payload + tag) return WireError::kBadSize;
  Reader r(in, kHeaderSize);
  p.placement = r.u8();
  p.period_us = r.u32();
  r.bytes(p.nonce.data(), p.nonce.size());
  p.cookie = {};
  return WireError::kNone;
}

std::size_t reject_size(bool tagged) noexcept {
  return kHeaderSize + payload_size(MsgType::kReject, 0) + (tagged ? kTagSize : 0);
}

WireError decode_hello(std::span<const std::uint8_t> in, Hello& p) noexcept {
  Reader r(in, kHeaderSize);
  p.placement = r.u8();
  p.period_us = r.u32();
  r.bytes(p.nonce.data(), p.nonce.size());
  r.bytes(p.cookie.data(), p.cookie.size());
  if (p.placement != static_cast<std::uint8_t>(Placement8::kCentral) &&
      p.placement != static_cast<std::uint8_t>(Placement8::kSplit))
    return WireError::kBadField;
  return WireError::kNone;
}

WireError decode_cookie(std::span<const std::uint8_t> in, Cookie& p) noexcept {
  Reader r(in, kHeaderSize);
  r.bytes(p.rc_nonce.data(), p.rc_nonce.size());
  r.bytes(p.cookie.data(), p.cookie.size());
  return WireError::kNone;
}

WireError decode_welcome(std::span<const std::uint8_t> in, Welcome& p) noexcept {
  Reader r(in, kHeaderSize);
  r.bytes(p.rc_nonce.data(), p.rc_nonce.size());
  r.bytes(p.mc_nonce.data(), p.mc_nonce.size());
  return WireError::kNone;
}

WireError decode_reject(std::span<const std::uint8_t> in, Reject& p) noexcept {
  Reader r(in, kHeaderSize);
  const std::uint8_t reason = r.u8();
  if (reason < 1 || reason > 6) return WireError::kBadField;
  p.reason = static_cast<RejectReason>(reason);
  p.expected = r.u32();
  p.found = r.u32();
  r.bytes(p.rc_nonce.data(), p.rc_nonce.size());
  return WireError::kNone;
}

WireError decode_sample(std::span<const std::uint8_t> in, const Header& h, Sample& p) noexcept {
  Reader r(in, kHeaderSize);
  p.seq = h.seq;
  p.t_sample = r.i64();
  const std::uint8_t flags = r.u8();
  if (flags & ~1u) return WireError::kBadField;
  p.safe = (flags & 1u) != 0;
  p.q.resize(h.joints);
  p.v.resize(h.joints);
  for (int i = 0; i < h.joints; ++i) p.q[i] = r.f64();
  for (int i = 0; i < h.joints; ++i) p.v[i] = r.f64();
  return all_finite(p.q) && all_finite(p.v) ? WireError::kNone : WireError::kNotFinite;
}

WireError decode_command(std::span<const std::uint8_t> in, const Header& h, Command& c) noexcept {
  Reader r(in, kHeaderSize);
  c.kind = h.type == MsgType::kTorque ? CommandKind::kTorque : CommandKind::kModelTerm;
  c.seq = h.seq;
  c.sample_seq = r.u64();
  c.t_sample = r.i64();
  c.values.resize(h.joints);
  for (int i = 0; i < h.joints; ++i) c.values[i] = r.f64();
  return all_finite(c.values) ? WireError::kNone : WireError::kNotFinite;
}

WireError decode_goal(std::span<const std::uint8_t> in, const Header& h, Goal& g) noexcept {
  Reader r(in, kHeaderSize);
  const std::uint8_t kind = r.u8();
  const std::uint8_t reserved = r.u8();
  if (kind < 1 || kind > 4 || reserved != 0) return WireError::kBadField;
  g.kind = static_cast<GoalKind>(kind);
  g.sent = h.send_time;
  g.min_duration_s = r.f64();
  g.q.resize(h.joints);
  for (int i = 0; i < h.joints; ++i) g.q[i] = r.f64();
  return std::isfinite(g.min_duration_s) && all_finite(g.q) ? WireError::kNone
                                                            : WireError::kNotFinite;
}

WireError decode_goal_status(std::span<const std::uint8_t> in, const Header& h,
                             GoalStatus& g) noexcept {
  Reader r(in, kHeaderSize);
  const std::uint8_t verdict = r.u8();
  g.state = r.u8();
  if (verdict >= kGoalVerdictCount ||
      (g.state & ~(kGoalStateSafe | kGoalStateMoving | kGoalStateCommanded)))
    return WireError::kBadField;
  g.verdict = static_cast<GoalVerdict>(verdict);
  g.detail = r.u32();
  g.duration_s = r.f64();
  g.remaining_s = r.f64();
  g.q.resize(h.joints);
  g.q_ref.resize(h.joints);
  for (int i = 0; i < h.joints; ++i) g.q[i] = r.f64();
  for (int i = 0; i < h.joints; ++i) g.q_ref[i] = r.f64();
  return std::isfinite(g.duration_s) && std::isfinite(g.remaining_s) && all_finite(g.q) &&
                 all_finite(g.q_ref)
             ? WireError::kNone
             : WireError::kNotFinite;
}

}  // namespace splitloop::net
