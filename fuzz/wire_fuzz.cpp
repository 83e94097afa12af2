// The wire decoder and verifier on any bytes. The first byte chooses how the
// rest is checked: bit 0 re-tags it with the test key first (so the fuzzer
// reaches the payload decoders, past the MAC), bit 1 verifies with that key
// (else with none). A datagram that decodes must encode back to the very
// same bytes.
#include <cstdlib>
#include <cstring>
#include <vector>

#include "fuzz_support.hpp"
#include "splitloop/net/wire.hpp"

namespace {

using namespace splitloop;

net::MacKey test_key() {
  net::MacKey k;
  for (std::size_t i = 0; i < k.bytes.size(); ++i) k.bytes[i] = static_cast<std::uint8_t>(i);
  k.present = true;
  return k;
}

void same(std::span<const std::uint8_t> a, std::size_t n, const std::uint8_t* b) {
  if (n != a.size() || std::memcmp(a.data(), b, n) != 0) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const net::MacKey key = [] {
    net::crypto_init();
    return test_key();
  }();
  const std::uint8_t mode = data[0];
  std::vector<std::uint8_t> d(data + 1, data + size);
  const net::MacKey use = (mode & 2) ? key : net::MacKey{};
  if ((mode & 1) && use.present && d.size() >= net::kHeaderSize + net::kTagSize) {
    std::array<std::uint8_t, net::kTagSize> tag;
    net::mac(use, {d.data(), d.size() - net::kTagSize}, tag);
    std::memcpy(d.data() + d.size() - net::kTagSize, tag.data(), tag.size());
  }
  net::Header h;
  const net::WireError e = net::decode_header(d, h);
  if (e == net::WireError::kBadVersion) {
    net::Hello p;
    (void)net::decode_hello_prefix(d, h, p);
  }
  if (e != net::WireError::kNone || net::verify(d, h, use) != net::WireError::kNone) return 0;
  std::array<std::uint8_t, net::kMaxDatagram> out{};
  switch (h.type) {
    case net::MsgType::kSample: {
      net::Sample s;
      if (net::decode_sample(d, h, s) == net::WireError::kNone)
        same(d, net::encode_sample(h, s, use, out), out.data());
      break;
    }
    case net::MsgType::kModelTerm:
    case net::MsgType::kTorque: {
      net::Command c;
      if (net::decode_command(d, h, c) == net::WireError::kNone)
        same(d, net::encode_command(h, c, use, out), out.data());
      break;
    }
    case net::MsgType::kHello: {
      net::Hello p;
      if (net::decode_hello(d, p) == net::WireError::kNone)
        same(d, net::encode_hello(h, p, use, out), out.data());
      break;
    }
    case net::MsgType::kCookie: {
      net::Cookie p;
      if (net::decode_cookie(d, p) == net::WireError::kNone)
        same(d, net::encode_cookie(h, p, use, out), out.data());
      break;
    }
    case net::MsgType::kWelcome: {
      net::Welcome p;
      if (net::decode_welcome(d, p) == net::WireError::kNone)
        same(d, net::encode_welcome(h, p, use, out), out.data());
      break;
    }
    case net::MsgType::kReject: {
      net::Reject p;
      if (net::decode_reject(d, p) == net::WireError::kNone)
        same(d, net::encode_reject(h, p, use, out), out.data());
      break;
    }
    case net::MsgType::kGoal: {
      net::Goal p;
      if (net::decode_goal(d, h, p) == net::WireError::kNone)
        same(d, net::encode_goal(h, p, use, out), out.data());
      break;
    }
    case net::MsgType::kGoalStatus: {
      net::GoalStatus p;
      if (net::decode_goal_status(d, h, p) == net::WireError::kNone)
        same(d, net::encode_goal_status(h, p, use, out), out.data());
      break;
    }
  }
  return 0;
}
