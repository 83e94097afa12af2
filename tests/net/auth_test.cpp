// Keys, tags and the replay window: the derivations against golden values
// (tools/wire_golden.py, written from docs/wire-protocol.md alone), session
// keys that differ per session and robot, prepared keys that tag as the
// plain keyed hash, and the window's fresh / late / replayed / too-old.

#include <cstdint>
#include <string>
#include <vector>

#include "splitloop/net/auth.hpp"
#include "splitloop/net/wire.hpp"
#include "support/test_support.hpp"
#include "wire_support.hpp"

namespace splitloop::net {
namespace {

using namespace test_wire;

TEST(Keys, GoldenDerivations) {
  crypto_init();
  const MacKey hk = hello_key(test_key(), 7);
  EXPECT_EQ(hex(hk.bytes), "ac1ebb56ac1465a3e8966e6a7a279f2d3855fec56e674308c03659eb84127258");
  Nonce mc;
  for (int i = 0; i < 16; ++i)
    mc[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(0x40 + i);
  EXPECT_EQ(hex(session_key(test_key(), 7, nonce_16_31(), mc, 0x0102030405060708ULL).bytes),
            "c58df4c1c4783da839856a6b73e52804cbd21f2c3251ad919ec07e57f69f6c81");
  EXPECT_EQ(hex(goal_key(test_key(), 7).bytes),
            "2123bf961c1dcd5402efa6dd9f91a1305c3815d0f72efb20b751a1f24924e9dc");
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

// A prepared key (the state after BLAKE2b's key block, kept) tags exactly
// as the plain keyed hash does, for every length across block boundaries;
// a key whose bytes changed and were prepared again tags as the new key.
TEST(Keys, PreparedKeysTagExactlyAsThePlainKeyedHash) {
  crypto_init();
  std::vector<std::uint8_t> data(400);
  random_bytes(data);
  for (int trial = 0; trial < 20; ++trial) {
    MacKey plain;
    random_bytes(plain.bytes);
    plain.present = true;
    MacKey prepared = plain;
    prepare_mac(prepared);
    ASSERT_TRUE(prepared.prepared);
    for (std::size_t len : {0ul, 1ul, 63ul, 64ul, 93ul, 127ul, 128ul, 129ul, 256ul, 400ul}) {
      std::array<std::uint8_t, kTagSize> a{}, b{};
      mac(plain, {data.data(), len}, a);
      mac(prepared, {data.data(), len}, b);
      ASSERT_EQ(a, b) << "length " << len;
    }
    prepared.bytes[trial % kKeySize] ^= 1;
    prepare_mac(prepared);
    plain.bytes[trial % kKeySize] ^= 1;
    std::array<std::uint8_t, kTagSize> a{}, b{};
    mac(plain, {data.data(), 93}, a);
    mac(prepared, {data.data(), 93}, b);
    EXPECT_EQ(a, b);
  }
  // derived keys come prepared
  MacKey psk;
  psk.present = true;
  EXPECT_TRUE(hello_key(psk, 1).prepared);
  EXPECT_TRUE(session_key(psk, 1, {}, {}, 2).prepared);
}

}  // namespace
}  // namespace splitloop::net
