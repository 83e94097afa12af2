#pragma once
// A protocol peer for the tests, built from the codec and the derivations
// alone (docs/wire-protocol.md), not from RcLink or McLink: it sends what a
// test asks, byte for byte, and reads back what the real process answered.

#include <chrono>
#include <optional>
#include <thread>
#include <vector>

#include "splitloop/net/auth.hpp"
#include "splitloop/net/udp.hpp"
#include "splitloop/net/wire.hpp"

namespace splitloop::test {

struct Datagram {
  std::vector<std::uint8_t> bytes;
  net::Header header;
  net::WireError error = net::WireError::kNone;
  net::Endpoint from;
  std::span<const std::uint8_t> span() const { return bytes; }
};

class Peer {
 public:
  net::UdpSocket sock = net::UdpSocket::bind("127.0.0.1:0");
  net::Endpoint to;

  explicit Peer(net::Endpoint target = {}) : to(target) {}

  void send(std::span<const std::uint8_t> d) { sock.send_to(d, to); }
  void send(const std::vector<std::uint8_t>& d) { sock.send_to(d, to); }

  /// The next datagram within `ms` (its header decoded), or none.
  std::optional<Datagram> receive(int ms = 500) {
    std::array<std::uint8_t, net::kMaxDatagram + 1> buf{};
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
    while (std::chrono::steady_clock::now() < until) {
      Datagram d;
      const long n = sock.receive(buf, d.from);
      if (n > 0) {
        d.bytes.assign(buf.begin(), buf.begin() + n);
        d.error = net::decode_header(d.bytes, d.header);
        return d;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return std::nullopt;
  }
  /// The next datagram of `type` within `ms`, skipping others.
  std::optional<Datagram> receive(net::MsgType type, int ms = 500) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
    while (std::chrono::steady_clock::now() < until) {
      auto d = receive(5);
      if (d && d->header.type == type) return d;
    }
    return std::nullopt;
  }
  /// Throws away whatever is waiting now, without waiting.
  void drain() {
    std::array<std::uint8_t, net::kMaxDatagram + 1> buf{};
    net::Endpoint from;
    while (sock.receive(buf, from) >= 0) {
    }
  }
};

inline std::vector<std::uint8_t> bytes_of(std::span<const std::uint8_t> b) {
  return {b.begin(), b.end()};
}

inline net::Header header(net::MsgType type, std::uint8_t joints, std::uint32_t robot,
                          std::uint64_t session, std::uint64_t seq) {
  net::Header h;
  h.type = type;
  h.joints = joints;
  h.robot_id = robot;
  h.session = session;
  h.seq = seq;
  return h;
}

/// An RC's side of a session, by hand: HELLO, COOKIE, HELLO, WELCOME.
struct HandRc {
  net::MacKey psk;
  std::uint32_t robot = 1;
  std::uint8_t joints = 3;
  std::uint8_t placement = static_cast<std::uint8_t>(net::Placement8::kSplit);
  std::uint32_t period_us = 1000;
  net::Nonce nonce{};
  std::uint64_t session = 0;
  net::MacKey session_key;
  std::uint64_t seq = 0;

  HandRc() { net::random_bytes(nonce); }
  net::MacKey hello_key() const { return psk.present ? net::hello_key(psk, robot) : psk; }

  std::vector<std::uint8_t> hello(const net::CookieBytes& cookie = {}, std::uint64_t hseq = 1) {
    std::array<std::uint8_t, net::kMaxDatagram> b{};
    const std::size_t n = net::encode_hello(header(net::MsgType::kHello, joints, robot, 0, hseq),
                                            {placement, period_us, nonce, cookie}, hello_key(), b);
    return bytes_of({b.data(), n});
  }
  /// Runs the handshake with `peer`; true once a WELCOME for our nonce verified.
  bool connect(Peer& peer) {
    peer.send(hello());
    const auto c = peer.receive(net::MsgType::kCookie);
    if (!c) return false;
    net::Cookie ck;
    if (net::verify(c->span(), c->header, hello_key()) != net::WireError::kNone) return false;
    net::decode_cookie(c->span(), ck);
    if (ck.rc_nonce != nonce) return false;
    peer.send(hello(ck.cookie, 2));
    const auto w = peer.receive(net::MsgType::kWelcome);
    if (!w) return false;
    net::Welcome wl;
    net::decode_welcome(w->span(), wl);
    const net::MacKey k = psk.present
                              ? net::session_key(psk, robot, nonce, wl.mc_nonce, w->header.session)
                              : net::MacKey{};
    if (net::verify(w->span(), w->header, k) != net::WireError::kNone || wl.rc_nonce != nonce)
      return false;
    session = w->header.session;
    session_key = k;
    return true;
  }
  std::vector<std::uint8_t> sample(const Vec& q, const Vec& v, TimeNs t) {
    std::array<std::uint8_t, net::kMaxDatagram> b{};
    ++seq;
    const std::size_t n =
        net::encode_sample(header(net::MsgType::kSample, joints, robot, session, seq),
                           {seq, t, q, v, false}, session_key, b);
    return bytes_of({b.data(), n});
  }
};

}  // namespace splitloop::test
