// The wire codec: golden bytes computed independently (Python struct and
// hashlib.blake2b, the same keyed BLAKE2b as libsodium), round trips, and
// every malformed, truncated, forged or out-of-range datagram refused with
// its reason.

#include "splitloop/net/wire.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "splitloop/net/auth.hpp"
#include "support/test_support.hpp"
#include "wire_support.hpp"

namespace splitloop::net {
namespace {

using namespace test_wire;

Header sample_header() {
  Header h;
  h.type = MsgType::kSample;
  h.joints = 3;
  h.robot_id = 7;
  h.session = 0x0102030405060708ULL;
  h.seq = 42;
  h.send_time = 1234567890123;
  return h;
}

Sample sample() {
  Sample s;
  s.seq = 42;
  s.t_sample = 1000000;
  s.q = Vec3(0.5, -1.25, 2.0);
  s.v = Vec3(0.0, 1.5, -3.0);
  return s;
}

class Wire : public ::testing::Test {
 protected:
  void SetUp() override { crypto_init(); }
  std::array<std::uint8_t, kMaxDatagram> buf{};
};

// Golden bytes: tools/wire_golden.py, an encoder written from
// docs/wire-protocol.md alone (Python struct + hashlib.blake2b), prints them.
TEST_F(Wire, GoldenSampleWithoutKey) {
  const std::size_t n = encode_sample(sample_header(), sample(), {}, buf);
  ASSERT_EQ(n, kHeaderSize + payload_size(MsgType::kSample, 3));
  EXPECT_EQ(hex({buf.data(), n}),
            "53504c54020400030700000008070605040302012a00000000000000cb04fb711f01000040420f00000000"
            "0000000000000000e03f000000000000f4bf00000000000000400000000000000000000000000000f83f00"
            "000000000008c0");
}

TEST_F(Wire, GoldenSampleWithKey) {
  const std::size_t n = encode_sample(sample_header(), sample(), test_key(), buf);
  EXPECT_EQ(hex({buf.data(), n}),
            "53504c54020401030700000008070605040302012a00000000000000cb04fb711f01000040420f00000000"
            "0000000000000000e03f000000000000f4bf00000000000000400000000000000000000000000000f83f00"
            "000000000008c07bea71a3353c42e717b8fa6b1386b507");
}

Header handshake_header(MsgType type, std::uint64_t session, TimeNs send_time) {
  Header h;
  h.type = type;
  h.joints = 3;
  h.robot_id = 7;
  h.session = session;
  h.seq = 1;
  h.send_time = send_time;
  return h;
}

TEST_F(Wire, GoldenModelTerm) {
  Header h = sample_header();
  h.seq = 43;
  h.send_time = -5;
  Command c;
  c.kind = CommandKind::kModelTerm;
  c.sample_seq = 41;
  c.t_sample = 999000;
  c.values = Vec3(10.0, -20.5, 0.125);
  const std::size_t n = encode_command(h, c, test_key(), buf);
  EXPECT_EQ(hex({buf.data(), n}),
            "53504c54020501030700000008070605040302012b00000000000000fbffffffffffffff29000000000000"
            "00583e0f0000000000000000000000244000000000008034c0000000000000c03fb510f389d6bf957d0ae8"
            "2129d6cb0cc6");
}

TEST_F(Wire, GoldenHandshake) {
  const MacKey hk = hello_key(test_key(), 7);
  CookieBytes cookie;
  for (int i = 0; i < 16; ++i)
    cookie[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(0xA0 + i);
  Nonce mc;
  for (int i = 0; i < 16; ++i)
    mc[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(0x40 + i);
  const Nonce rc = nonce_16_31();

  std::size_t n =
      encode_hello(handshake_header(MsgType::kHello, 0, 77),
                   {static_cast<std::uint8_t>(Placement8::kSplit), 1000, rc, cookie}, hk, buf);
  EXPECT_EQ(hex({buf.data(), n}),
            "53504c540201010307000000000000000000000001000000000000004d0000000000000002e80300001011"
            "12131415161718191a1b1c1d1e1fa0a1a2a3a4a5a6a7a8a9aaabacadaeaf56d6459b0d3d20e07e6e27a5db"
            "73d72a");
  n = encode_cookie(handshake_header(MsgType::kCookie, 0, 78), {rc, cookie}, hk, buf);
  EXPECT_EQ(hex({buf.data(), n}),
            "53504c540207010307000000000000000000000001000000000000004e0000000000000010111213141516"
            "1718191a1b1c1d1e1fa0a1a2a3a4a5a6a7a8a9aaabacadaeaff2d96e389828a5e045317e84a8d2d60f");
  const std::uint64_t session = 0x0102030405060708ULL;
  n = encode_welcome(handshake_header(MsgType::kWelcome, session, 79), {rc, mc},
                     session_key(test_key(), 7, rc, mc, session), buf);
  EXPECT_EQ(hex({buf.data(), n}),
            "53504c540202010307000000080706050403020101000000000000004f0000000000000010111213141516"
            "1718191a1b1c1d1e1f404142434445464748494a4b4c4d4e4f441fccb96ca82720a21b06717ae3bc95");
  n = encode_reject(handshake_header(MsgType::kReject, 0, 80), {RejectReason::kPlacement, 1, 2, rc},
                    hk, buf);
  EXPECT_EQ(hex({buf.data(), n}),
            "53504c54020301030700000000000000000000000100000000000000500000000000000003010000000200"
            "0000101112131415161718191a1b1c1d1e1f33e11b08246ae8f95b991ee75cb9a0fc");
  // what a version-1 RC can read: version 1's REJECT layout, our version in the header
  n = encode_reject_v1(handshake_header(MsgType::kReject, 0, 81),
                       {RejectReason::kVersionMismatch, 2, 1, rc}, hk, buf);
  EXPECT_EQ(
      hex({buf.data(), n}),
      "53504c5402030103070000000000000000000000010000000000000051000000000000000102000000010000"
      "009e421945d77a3da1a371f481a08324c8");
}

Header goal_header(MsgType type, TimeNs send_time) {
  Header h;
  h.type = type;
  h.joints = 3;
  h.robot_id = 7;
  h.session = 0xC0FFEE;  // the commander's id
  h.seq = 5;
  h.send_time = send_time;
  return h;
}

TEST_F(Wire, GoldenGoalAndItsStatus) {
  const MacKey gk = goal_key(test_key(), 7);
  Goal g;
  g.kind = GoalKind::kMove;
  g.min_duration_s = 2.5;
  g.q = Vec3(0.5, -1.0, 0.25);
  std::size_t n = encode_goal(goal_header(MsgType::kGoal, 1766390400000000000), g, gk, buf);
  EXPECT_EQ(
      hex({buf.data(), n}),
      "53504c540208010307000000eeffc0000000000005000000000000000000a9c6b57a831801000000000000"
      "000440000000000000e03f000000000000f0bf000000000000d03fea0938f978978f1b9d4f38a305c76e7e");
  GoalStatus st;
  st.verdict = GoalVerdict::kAccepted;
  st.state = kGoalStateMoving | kGoalStateCommanded;
  st.duration_s = st.remaining_s = 2.5;
  st.q = st.q_ref = Vec::Zero(3);
  n = encode_goal_status(goal_header(MsgType::kGoalStatus, 1766390400001000000), st, gk, buf);
  EXPECT_EQ(
      hex({buf.data(), n}),
      "53504c540209010307000000eeffc0000000000005000000000000004042b8c6b57a83180006000000000000"
      "0000000004400000000000000440000000000000000000000000000000000000000000000000000000000000"
      "000000000000000000000000000000000000820ec0171316581109e41db6a3579b44");
}

TEST_F(Wire, GoalFieldsOutOfRangeAreRefused) {
  const MacKey gk = goal_key(test_key(), 7);
  Goal g;
  g.kind = GoalKind::kMove;
  g.q = Vec3(0.5, -1.0, 0.25);
  const Header h = goal_header(MsgType::kGoal, 1);
  const std::size_t n = encode_goal(h, g, gk, buf);
  Header d;
  ASSERT_EQ(decode_header({buf.data(), n}, d), WireError::kNone);
  Goal back;
  for (std::uint8_t kind : {0, 5, 255}) {
    auto bad = buf;
    bad[kHeaderSize] = kind;
    EXPECT_EQ(decode_goal({bad.data(), n}, d, back), WireError::kBadField) << int(kind);
  }
  auto reserved = buf;
  reserved[kHeaderSize + 1] = 1;
  EXPECT_EQ(decode_goal({reserved.data(), n}, d, back), WireError::kBadField);
  g.q[1] = std::nan("");
  const std::size_t m = encode_goal(h, g, gk, buf);
  EXPECT_EQ(decode_goal({buf.data(), m}, d, back), WireError::kNotFinite);
  g.q[1] = 0.0;
  g.min_duration_s = HUGE_VAL;
  const std::size_t k = encode_goal(h, g, gk, buf);
  EXPECT_EQ(decode_goal({buf.data(), k}, d, back), WireError::kNotFinite);

  GoalStatus st;
  st.q = st.q_ref = Vec::Zero(3);
  const Header hs = goal_header(MsgType::kGoalStatus, 1);
  const std::size_t s = encode_goal_status(hs, st, gk, buf);
  ASSERT_EQ(decode_header({buf.data(), s}, d), WireError::kNone);
  GoalStatus sb;
  auto verdict = buf;
  verdict[kHeaderSize] = kGoalVerdictCount;
  EXPECT_EQ(decode_goal_status({verdict.data(), s}, d, sb), WireError::kBadField);
  auto state = buf;
  state[kHeaderSize + 1] = 0x08;
  EXPECT_EQ(decode_goal_status({state.data(), s}, d, sb), WireError::kBadField);
}

TEST_F(Wire, RoundTripsEveryType) {
  const MacKey key = test_key();
  Header h = sample_header();
  std::size_t n = encode_sample(h, sample(), key, buf);
  Header d;
  ASSERT_EQ(decode_header({buf.data(), n}, d), WireError::kNone);
  ASSERT_EQ(verify({buf.data(), n}, d, key), WireError::kNone);
  Sample s;
  ASSERT_EQ(decode_sample({buf.data(), n}, d, s), WireError::kNone);
  EXPECT_EQ(s.q, sample().q);
  EXPECT_EQ(s.v, sample().v);
  EXPECT_EQ(s.seq, 42u);
  EXPECT_EQ(d.session, h.session);

  Sample safe = sample();
  safe.safe = true;
  n = encode_sample(h, safe, key, buf);
  ASSERT_EQ(decode_header({buf.data(), n}, d), WireError::kNone);
  ASSERT_EQ(decode_sample({buf.data(), n}, d, s), WireError::kNone);
  EXPECT_TRUE(s.safe);

  Command c{CommandKind::kTorque, 9, 8, 7000, Vec3(1, 2, 3)}, cd;
  n = encode_command(h, c, key, buf);
  ASSERT_EQ(decode_header({buf.data(), n}, d), WireError::kNone);
  EXPECT_EQ(d.type, MsgType::kTorque);
  ASSERT_EQ(decode_command({buf.data(), n}, d, cd), WireError::kNone);
  EXPECT_EQ(cd.values, c.values);
  EXPECT_EQ(cd.sample_seq, 8u);

  Welcome w, wd;
  w.rc_nonce[3] = 9;
  w.mc_nonce[15] = 4;
  h.type = MsgType::kWelcome;
  n = encode_welcome(h, w, key, buf);
  ASSERT_EQ(decode_header({buf.data(), n}, d), WireError::kNone);
  ASSERT_EQ(decode_welcome({buf.data(), n}, wd), WireError::kNone);
  EXPECT_EQ(wd.rc_nonce, w.rc_nonce);
  EXPECT_EQ(wd.mc_nonce, w.mc_nonce);

  Reject r{RejectReason::kJoints, 3, 7, nonce_16_31()}, rd;
  n = encode_reject(h, r, key, buf);
  ASSERT_EQ(decode_header({buf.data(), n}, d), WireError::kNone);
  ASSERT_EQ(decode_reject({buf.data(), n}, rd), WireError::kNone);
  EXPECT_EQ(rd.reason, RejectReason::kJoints);
  EXPECT_EQ(rd.found, 7u);
  EXPECT_EQ(rd.rc_nonce, nonce_16_31());

  Cookie ck{nonce_16_31(), {}}, ckd;
  ck.cookie[5] = 0x55;
  n = encode_cookie(h, ck, key, buf);
  ASSERT_EQ(decode_header({buf.data(), n}, d), WireError::kNone);
  EXPECT_EQ(d.type, MsgType::kCookie);
  ASSERT_EQ(decode_cookie({buf.data(), n}, ckd), WireError::kNone);
  EXPECT_EQ(ckd.cookie, ck.cookie);
  EXPECT_EQ(ckd.rc_nonce, ck.rc_nonce);

  Hello hello{2, 1000, nonce_16_31(), ck.cookie}, hd;
  n = encode_hello(h, hello, key, buf);
  ASSERT_EQ(decode_header({buf.data(), n}, d), WireError::kNone);
  ASSERT_EQ(decode_hello({buf.data(), n}, hd), WireError::kNone);
  EXPECT_EQ(hd.cookie, hello.cookie);
  EXPECT_EQ(hd.period_us, 1000u);
}

TEST_F(Wire, RefusesMalformedDatagrams) {
  const std::size_t n = encode_sample(sample_header(), sample(), test_key(), buf);
  Header d;
  const auto decode = [&](std::span<const std::uint8_t> b) { return decode_header(b, d); };
  EXPECT_EQ(decode({buf.data(), 10}), WireError::kTooShort);
  EXPECT_EQ(decode({buf.data(), n - 1}), WireError::kBadSize);  // truncated
  auto copy = buf;
  copy[0] ^= 1;
  EXPECT_EQ(decode({copy.data(), n}), WireError::kBadMagic);
  copy = buf;
  copy[4] = 3;
  EXPECT_EQ(decode({copy.data(), n}), WireError::kBadVersion);
  EXPECT_EQ(d.version, 3);  // read, so the caller can name it
  copy = buf;
  copy[5] = 99;
  EXPECT_EQ(decode({copy.data(), n}), WireError::kBadType);
  copy = buf;
  copy[7] = 13;
  EXPECT_EQ(decode({copy.data(), n}), WireError::kBadJoints);
  copy = buf;
  copy[7] = 0;
  EXPECT_EQ(decode({copy.data(), n}), WireError::kBadJoints);
}

// The defect: flags 0x03 and 0x81 were accepted although the document says
// the other bits are reserved. Every reserved bit, alone and together, with
// and without the tag bit, on every type: refused before anything else.
TEST_F(Wire, RefusesEveryReservedFlagBitOnEveryType) {
  const MacKey key = test_key();
  std::vector<std::pair<MsgType, std::size_t>> datagrams;
  Header h = sample_header();
  const auto add = [&](MsgType t, std::size_t n) { datagrams.push_back({t, n}); };
  std::array<std::array<std::uint8_t, kMaxDatagram>, 7> bufs{};
  add(MsgType::kSample, encode_sample(h, sample(), key, bufs[0]));
  add(MsgType::kModelTerm,
      encode_command(h, {CommandKind::kModelTerm, 1, 1, 0, Vec3(1, 2, 3)}, key, bufs[1]));
  add(MsgType::kTorque,
      encode_command(h, {CommandKind::kTorque, 1, 1, 0, Vec3(1, 2, 3)}, key, bufs[2]));
  add(MsgType::kHello, encode_hello(h, {2, 1000, {}, {}}, key, bufs[3]));
  add(MsgType::kCookie, encode_cookie(h, {}, key, bufs[4]));
  add(MsgType::kWelcome, encode_welcome(h, {}, key, bufs[5]));
  add(MsgType::kReject, encode_reject(h, {RejectReason::kJoints, 1, 2, {}}, key, bufs[6]));
  int refused = 0;
  for (std::size_t k = 0; k < datagrams.size(); ++k) {
    const auto [type, n] = datagrams[k];
    ASSERT_GT(n, 0u);
    for (int flags = 0; flags < 256; ++flags) {
      auto copy = bufs[k];
      copy[6] = static_cast<std::uint8_t>(flags);
      Header d;
      const WireError e = decode_header({copy.data(), n}, d);
      if (flags == kFlagAuthenticated) {
        EXPECT_EQ(e, WireError::kNone);
      } else if (flags & kFlagsReserved) {
        EXPECT_EQ(e, WireError::kBadFlags)
            << "type " << static_cast<int>(type) << " flags " << flags;
        ++refused;
      }
    }
  }
  EXPECT_EQ(refused, 7 * 254);
}

TEST_F(Wire, RefusesOutOfRangePayloadFields) {
  Header d;
  std::size_t n = encode_hello(sample_header(), {3, 1000, {}, {}}, {}, buf);  // placement 3
  ASSERT_EQ(decode_header({buf.data(), n}, d), WireError::kNone);
  Hello hello;
  EXPECT_EQ(decode_hello({buf.data(), n}, hello), WireError::kBadField);
  Sample s = sample();
  n = encode_sample(sample_header(), s, {}, buf);
  buf[kHeaderSize + 8] = 0x02;  // sample flags: a reserved bit
  ASSERT_EQ(decode_header({buf.data(), n}, d), WireError::kNone);
  EXPECT_EQ(decode_sample({buf.data(), n}, d, s), WireError::kBadField);
  n = encode_reject(sample_header(), {RejectReason::kJoints, 1, 2, {}}, {}, buf);
  for (const std::uint8_t reason : {0, 7, 255}) {
    buf[kHeaderSize] = reason;
    ASSERT_EQ(decode_header({buf.data(), n}, d), WireError::kNone);
    Reject r;
    EXPECT_EQ(decode_reject({buf.data(), n}, r), WireError::kBadField) << int(reason);
  }
}

TEST_F(Wire, EveryTypeHasOneSizeAndJointCountsAreOneToTwelve) {
  Header d;
  const std::size_t n = encode_welcome(sample_header(), {}, {}, buf);
  for (std::size_t len = kHeaderSize; len < n + 20; ++len)
    if (len != n) {
      EXPECT_NE(decode_header({buf.data(), len}, d), WireError::kNone) << len;
    }
  auto copy = buf;
  for (const int joints : {0, 13, 255}) {
    copy[7] = static_cast<std::uint8_t>(joints);
    EXPECT_EQ(decode_header({copy.data(), n}, d), WireError::kBadJoints) << joints;
  }
}

TEST_F(Wire, AnyVersionsHelloCanBeReadFarEnoughToBeAnswered) {
  // version 1's HELLO: placement, period, nonce (no cookie); tagged the same way
  Header h = handshake_header(MsgType::kHello, 0, 1);
  std::size_t n = encode_hello(h, {2, 1000, nonce_16_31(), {}}, test_key(), buf);
  std::vector<std::uint8_t> v1(buf.begin(), buf.begin() + kHeaderSize + 21);
  v1[4] = 1;
  v1[6] = 1;
  std::array<std::uint8_t, kTagSize> t;
  mac(test_key(), v1, t);
  v1.insert(v1.end(), t.begin(), t.end());
  Header d;
  ASSERT_EQ(decode_header(v1, d), WireError::kBadVersion);
  EXPECT_EQ(d.version, 1);
  EXPECT_EQ(verify(v1, d, test_key()), WireError::kNone);
  Hello p;
  ASSERT_EQ(decode_hello_prefix(v1, d, p), WireError::kNone);
  EXPECT_EQ(p.nonce, nonce_16_31());
  EXPECT_EQ(p.period_us, 1000u);
  EXPECT_EQ(decode_hello_prefix({v1.data(), kHeaderSize + 20}, d, p), WireError::kBadSize);
  (void)n;
}

TEST_F(Wire, RefusesForgedAndUnexpectedTags) {
  const MacKey key = test_key();
  MacKey other = key;
  other.bytes[0] ^= 0xff;
  std::size_t n = encode_sample(sample_header(), sample(), key, buf);
  Header d;
  ASSERT_EQ(decode_header({buf.data(), n}, d), WireError::kNone);
  EXPECT_EQ(verify({buf.data(), n}, d, other), WireError::kUnauthenticated);
  EXPECT_EQ(verify({buf.data(), n}, d, MacKey{}), WireError::kUnexpectedTag);
  for (std::size_t i = 0; i < n; ++i) {  // any flipped bit breaks the tag
    auto copy = buf;
    copy[i] ^= 0x10;
    Header dh;
    if (decode_header({copy.data(), n}, dh) != WireError::kNone) continue;
    EXPECT_EQ(verify({copy.data(), n}, dh, key), WireError::kUnauthenticated) << "byte " << i;
  }
  n = encode_sample(sample_header(), sample(), {}, buf);  // no tag where a key is required
  ASSERT_EQ(decode_header({buf.data(), n}, d), WireError::kNone);
  EXPECT_EQ(verify({buf.data(), n}, d, key), WireError::kUnauthenticated);
}

TEST_F(Wire, RefusesNonFiniteValues) {
  Sample s = sample();
  s.q[1] = std::nan("");
  const std::size_t n = encode_sample(sample_header(), s, {}, buf);
  Header d;
  ASSERT_EQ(decode_header({buf.data(), n}, d), WireError::kNone);
  Sample out;
  EXPECT_EQ(decode_sample({buf.data(), n}, d, out), WireError::kNotFinite);
}

TEST_F(Wire, EncoderRefusesWhatDoesNotFit) {
  std::array<std::uint8_t, 40> small{};
  EXPECT_EQ(encode_sample(sample_header(), sample(), {}, small), 0u);
  Header h = sample_header();
  h.joints = 2;  // the vectors have 3
  EXPECT_EQ(encode_sample(h, sample(), {}, buf), 0u);
}

}  // namespace
}  // namespace splitloop::net
