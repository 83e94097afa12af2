// The wire codec: golden bytes computed independently (Python struct and
// hashlib.blake2b, the same keyed BLAKE2b as libsodium), round trips, and
// every malformed, truncated, forged or out-of-range datagram refused with
// its reason.

#include "splitloop/net/wire.hpp"

#include <string>

#include "splitloop/net/auth.hpp"
#include "support/test_support.hpp"

namespace splitloop::net {
namespace {

std::string hex(std::span<const std::uint8_t> b) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (std::uint8_t x : b) {
    s += d[x >> 4];
    s += d[x & 15];
  }
  return s;
}

MacKey test_key() {
  MacKey k;
  for (int i = 0; i < 32; ++i) k.bytes[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i);
  k.present = true;
  return k;
}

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

TEST_F(Wire, GoldenSampleWithoutKey) {
  const std::size_t n = encode_sample(sample_header(), sample(), {}, buf);
  ASSERT_EQ(n, kHeaderSize + payload_size(MsgType::kSample, 3));
  EXPECT_EQ(hex({buf.data(), n}),
            "53504c54010400030700000008070605040302012a00000000000000cb04fb711f01000040420f00000000"
            "0000000000000000e03f000000000000f4bf00000000000000400000000000000000000000000000f83f00"
            "000000000008c0");
}

TEST_F(Wire, GoldenSampleWithKey) {
  const std::size_t n = encode_sample(sample_header(), sample(), test_key(), buf);
  EXPECT_EQ(hex({buf.data(), n}),
            "53504c54010401030700000008070605040302012a00000000000000cb04fb711f01000040420f00000000"
            "0000000000000000e03f000000000000f4bf00000000000000400000000000000000000000000000f83f00"
            "000000000008c0beef9b3dd096f1ac2c2d943f205df69b");
}

TEST_F(Wire, GoldenModelTermAndHello) {
  Header h = sample_header();
  h.seq = 43;
  h.send_time = -5;
  Command c;
  c.kind = CommandKind::kModelTerm;
  c.sample_seq = 41;
  c.t_sample = 999000;
  c.values = Vec3(10.0, -20.5, 0.125);
  std::size_t n = encode_command(h, c, test_key(), buf);
  EXPECT_EQ(hex({buf.data(), n}),
            "53504c54010501030700000008070605040302012b00000000000000fbffffffffffffff29000000000000"
            "00583e0f0000000000000000000000244000000000008034c0000000000000c03fbdeb019f4a33a3f8ac60"
            "1b52efd84e8d");
  Header hh;
  hh.type = MsgType::kHello;
  hh.joints = 3;
  hh.robot_id = 7;
  hh.seq = 1;
  hh.send_time = 77;
  Hello hello;
  hello.placement = static_cast<std::uint8_t>(Placement8::kSplit);
  hello.period_us = 1000;
  for (int i = 0; i < 16; ++i)
    hello.nonce[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(16 + i);
  n = encode_hello(hh, hello, {}, buf);
  EXPECT_EQ(hex({buf.data(), n}),
            "53504c540101000307000000000000000000000001000000000000004d0000000000000002e80300001011"
            "12131415161718191a1b1c1d1e1f");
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

  Reject r{RejectReason::kJoints, 3, 7}, rd;
  n = encode_reject(h, r, key, buf);
  ASSERT_EQ(decode_header({buf.data(), n}, d), WireError::kNone);
  ASSERT_EQ(decode_reject({buf.data(), n}, rd), WireError::kNone);
  EXPECT_EQ(rd.reason, RejectReason::kJoints);
  EXPECT_EQ(rd.found, 7u);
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
  copy[4] = 2;
  EXPECT_EQ(decode({copy.data(), n}), WireError::kBadVersion);
  EXPECT_EQ(d.version, 2);  // read, so the caller can name it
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

TEST(ReplayWindow, FreshLateReplayTooOld) {
  ReplayWindow w;
  using V = ReplayWindow::Verdict;
  EXPECT_EQ(w.check_and_mark(100), V::kFresh);
  EXPECT_EQ(w.check_and_mark(100), V::kReplay);
  EXPECT_EQ(w.check_and_mark(98), V::kLate);
  EXPECT_EQ(w.check_and_mark(98), V::kReplay);
  EXPECT_EQ(w.check_and_mark(101), V::kFresh);
  EXPECT_EQ(w.check_and_mark(38), V::kLate);  // 64 wide: 38 .. 101
  EXPECT_EQ(w.check_and_mark(37), V::kTooOld);
  EXPECT_EQ(w.check_and_mark(500), V::kFresh);  // a jump clears the window
  EXPECT_EQ(w.check_and_mark(101), V::kTooOld);
  EXPECT_EQ(w.check_and_mark(499), V::kLate);
  w.reset();
  EXPECT_EQ(w.check_and_mark(1), V::kFresh);
}

TEST(Keys, SessionKeysDifferPerSessionAndRobot) {
  crypto_init();
  const MacKey psk = test_key();
  std::array<std::uint8_t, kNonceSize> a{}, b{};
  b[0] = 1;
  const MacKey k1 = session_key(psk, 7, a, b, 1);
  EXPECT_NE(k1.bytes, session_key(psk, 7, a, b, 2).bytes);
  EXPECT_NE(k1.bytes, session_key(psk, 8, a, b, 1).bytes);
  EXPECT_NE(k1.bytes, session_key(psk, 7, b, a, 1).bytes);
  EXPECT_EQ(k1.bytes, session_key(psk, 7, a, b, 1).bytes);
  EXPECT_NE(hello_key(psk, 7).bytes, hello_key(psk, 8).bytes);
  EXPECT_NE(hello_key(psk, 7).bytes, psk.bytes);
}

}  // namespace
}  // namespace splitloop::net
