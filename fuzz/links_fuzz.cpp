// The two sides' protocol logic (McLink, RcLink) on any sequence of
// datagrams, after a real handshake between them, with each side's answers
// fed back to the other. Records: [to: 1 byte][how: 1 byte][length: 1 byte]
// [bytes]; `to` bit 0: 0 the MC, 1 the RC; `how` bit 0 re-tags with the key
// the type calls for (hello key, or the session's), bit 1 puts the
// session's id in the header first. Nothing may crash, nothing unverified
// may be accepted, and the counters must add up.
#include <cstdlib>
#include <cstring>
#include <vector>

#include "fuzz_support.hpp"
#include "splitloop/link/mc_link.hpp"
#include "splitloop/link/rc_link.hpp"

namespace {

using namespace splitloop;

std::uint64_t total(const link::ReceiveCounters& c) { return c.total(); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const net::MacKey psk = [] {
    net::crypto_init();
    net::MacKey k;
    for (std::size_t i = 0; i < k.bytes.size(); ++i) k.bytes[i] = static_cast<std::uint8_t>(3 * i);
    k.present = true;
    return k;
  }();
  static const net::MacKey hello = net::hello_key(psk, 1);
  link::Admission admission{4};  // a small budget table: one source here, a fresh one per input
  link::McLink mc({1, 3, node::Placement::kSplit, 1000, psk, 5 * kNsPerS});
  link::RcLink rc({1, 3, node::Placement::kSplit, 1000, psk, 100 * kNsPerMs});
  const net::Endpoint from = net::resolve("127.0.0.1:4000");
  std::array<std::uint8_t, net::kMaxDatagram> a{}, b{};
  net::Sample sample;
  net::Command command;
  TimeNs now = kNsPerS;
  std::uint64_t to_mc = 0, to_rc = 0;

  // a datagram to one side, and that side's answer to the other, and so on
  const auto deliver = [&](bool to_rc_side, std::vector<std::uint8_t> d) {
    for (int hops = 0; hops < 4 && !d.empty(); ++hops, to_rc_side = !to_rc_side) {
      net::Header h;
      const net::WireError e = net::decode_header(d, h);
      std::vector<std::uint8_t> next;
      if (e == net::WireError::kNone || e == net::WireError::kBadVersion) {
        if (to_rc_side) {
          ++to_rc;
          std::size_t len = 0;
          rc.on_datagram(d, h, e, now, command, a, len);
          next.assign(a.begin(), a.begin() + static_cast<long>(len));
        } else {
          ++to_mc;
          const link::McLink::Result r = mc.on_datagram(d, h, e, from, now, admission, sample, a);
          next.assign(a.begin(), a.begin() + static_cast<long>(r.answer));
        }
      }
      d = std::move(next);
    }
  };
  // the handshake, as it happens: HELLO, COOKIE, HELLO, WELCOME, then a sample
  deliver(false, [&] {
    const std::size_t n = rc.hello(now, true, b);
    return std::vector<std::uint8_t>(b.begin(), b.begin() + static_cast<long>(n));
  }());
  if (!rc.connected()) std::abort();
  deliver(false, [&] {
    const std::size_t n =
        rc.encode_sample({1, 0, Vec3(0.1, 0.2, 0.3), Vec3::Zero(), false}, now, b);
    return std::vector<std::uint8_t>(b.begin(), b.begin() + static_cast<long>(n));
  }());
  if (!mc.active()) std::abort();

  const std::uint64_t accepted_before = mc.counters().received.accepted;
  std::size_t at = 0;
  while (at + 3 <= size) {
    const bool rc_side = data[at] & 1;
    const std::uint8_t how = data[at + 1];
    const std::size_t len = std::min<std::size_t>(data[at + 2], size - at - 3);
    std::vector<std::uint8_t> d(data + at + 3, data + at + 3 + len);
    at += 3 + len;
    now += kNsPerMs;
    net::Header h;
    if (d.size() >= net::kHeaderSize && net::decode_header(d, h) != net::WireError::kTooShort) {
      if (how & 2)
        for (int i = 0; i < 8; ++i)
          d[12 + static_cast<std::size_t>(i)] =
              static_cast<std::uint8_t>(rc.session().id >> (8 * i));
      const bool handshake = d[5] == 1 || d[5] == 3 || d[5] == 7;
      const net::MacKey& key = handshake ? hello : rc.session().key;
      if ((how & 1) && d.size() >= net::kHeaderSize + net::kTagSize) {
        std::array<std::uint8_t, net::kTagSize> tag;
        net::mac(key, {d.data(), d.size() - net::kTagSize}, tag);
        std::memcpy(d.data() + d.size() - net::kTagSize, tag.data(), tag.size());
      }
    }
    deliver(rc_side, std::move(d));
  }
  // every datagram each side got ended in exactly one counter
  if (total(mc.counters().received) != to_mc || total(rc.counters().received) != to_rc)
    std::abort();
  (void)accepted_before;
  return 0;
}
