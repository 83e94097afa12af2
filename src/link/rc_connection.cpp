#include "splitloop/link/rc_connection.hpp"

namespace splitloop::link {

RcConnection::RcConnection(const RcLinkConfig& link, bool standby, TimeNs handover_after)
    : link_(link), handover_(standby, handover_after) {}

RcConnection::Received RcConnection::on_datagram(std::span<const std::uint8_t> d,
                                                 const net::Header& h, net::WireError e,
                                                 int from_mc, TimeNs now, net::Command& command,
                                                 std::span<std::uint8_t> reply) noexcept {
  Received r;
  r.event = link_.on_datagram(d, h, e, now, command, reply, r.reply);
  switch (r.event) {
    case RcLink::Event::kCommand:
      // the session's MC answers: a hand-over under way is cancelled, and
      // whatever the other MC still answers to it is ignored
      if (handover_.command(now)) link_.abandon_handshake();
      break;
    case RcLink::Event::kSession:
      // samples go to the MC that opened it (a WELCOME is bound to our nonce,
      // so it came from an MC holding the key)
      handover_.session(now, from_mc == 0 || from_mc == 1 ? from_mc : handover_.hello_mc());
      break;
    default:
      break;
  }
  // the HELLO answering a COOKIE goes back to the MC that made the cookie
  // (HELLOs may have moved on to the other MC since)
  r.reply_to = from_mc == 0 || from_mc == 1 ? from_mc : handover_.hello_mc();
  return r;
}

std::size_t RcConnection::period(TimeNs now, TimeNs experiment_t, bool running, bool safe,
                                 bool hello_wanted, std::span<std::uint8_t> out, int& to) noexcept {
  if (handover_.period(now, experiment_t, running, safe)) link_.restart_handshake();
  const std::size_t len = link_.hello(now, hello_wanted || handover_.handing_over(), out);
  if (len > 0) handover_.hello_sent();  // an attempt that went unanswered tries the other MC next
  to = handover_.hello_mc();
  return len;
}

std::size_t RcConnection::encode_sample(const net::Sample& s, TimeNs now,
                                        std::span<std::uint8_t> out, int& to) noexcept {
  to = handover_.session_mc();
  return link_.encode_sample(s, now, out);
}

}  // namespace splitloop::link
