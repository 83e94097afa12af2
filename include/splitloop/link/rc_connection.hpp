#pragma once
// One robot's RC side towards its MCs: the link (handshake, session, the
// checks of every datagram) and the hand-over between a primary and a
// standby, glued together as RcRuntime runs them, with no socket and no
// clock: the caller passes datagrams in with the index of the MC they came
// from (0 primary, 1 standby, -1 neither) and sends what comes out to the MC
// index it is told. Tests drive exactly this over every ordering of events.

#include <span>

#include "splitloop/link/handover.hpp"
#include "splitloop/link/rc_link.hpp"

namespace splitloop::link {

class RcConnection {
 public:
  RcConnection(const RcLinkConfig& link, bool standby, TimeNs handover_after);

  struct Received {
    RcLink::Event event = RcLink::Event::kNone;
    std::size_t reply = 0;  // bytes to send at once (the HELLO answering a COOKIE)
    int reply_to = 0;       // to this MC (the one that sent the COOKIE)
  };
  /// A datagram for this robot from MC `from_mc`.
  Received on_datagram(std::span<const std::uint8_t> d, const net::Header& h, net::WireError e,
                       int from_mc, TimeNs now, net::Command& command,
                       std::span<std::uint8_t> reply) noexcept;
  /// Once a period: starts a hand-over when the session's MC has been quiet
  /// too long, and writes the HELLO due now, if any (`hello_wanted`: the
  /// robot is connecting, or safe because commands went stale); its size,
  /// the MC to send it to in `to`.
  std::size_t period(TimeNs now, TimeNs experiment_t, bool running, bool safe, bool hello_wanted,
                     std::span<std::uint8_t> out, int& to) noexcept;
  /// A sample in the session (0: none open) and the MC it goes to.
  std::size_t encode_sample(const net::Sample& s, TimeNs now, std::span<std::uint8_t> out,
                            int& to) noexcept;

  const RcLink& link() const noexcept { return link_; }
  RcLink& link() noexcept { return link_; }
  const HandoverMachine& handover() const noexcept { return handover_; }

 private:
  RcLink link_;
  HandoverMachine handover_;
};

}  // namespace splitloop::link
