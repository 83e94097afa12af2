#pragma once
// One side's view of a session between an RC and the MC, and the chain of
// checks every datagram inside a session passes on either side: its joint
// count, its tag under the session key, its payload, its sequence number
// against the replay window. The RC's and the MC's links (rc_link.hpp,
// mc_link.hpp) both call accept(), so the two sides refuse and count in the
// same order with the same names (docs/wire-protocol.md, "Receiving").

#include <cstdint>

#include "splitloop/link/receive_counters.hpp"
#include "splitloop/net/auth.hpp"
#include "splitloop/net/udp.hpp"
#include "splitloop/net/wire.hpp"
#include "splitloop/node/nodes.hpp"

namespace splitloop::link {

struct Session {
  std::uint64_t id = 0;  // 0: none
  net::MacKey key;       // session key (absent without authentication)
  net::Nonce rc_nonce{};
  net::Endpoint peer;  // where this side sends (the MC: the newest valid sample's source)
  net::ReplayWindow replay;
  std::uint64_t sent = 0;  // datagrams this side sent in it (its next sequence number - 1)
  TimeNs last_heard = 0;   // monotonic time of the newest datagram accepted in it
  bool open() const noexcept { return id != 0; }
};

/// The placement as HELLO and REJECT carry it (net::Placement8); throws
/// splitloop::Error naming `who` for local, which has nothing to say to an MC.
std::uint8_t wire_placement(node::Placement p, const char* who, std::uint32_t robot_id);

/// The header of a datagram this side sends.
net::Header header_for(net::MsgType type, int joints, std::uint32_t robot_id, std::uint64_t session,
                       std::uint64_t seq, TimeNs now) noexcept;

/// The checks of a datagram of session `s` (its header already decoded and
/// its session id already matched), in order: joint count `n`, tag, payload
/// (`decode(d, h)` returns a WireError), replay window. The first that
/// fails is counted in `c` and false returned; true once all passed (not yet
/// counted as accepted: the caller decides what accepted means).
template <typename Decode>
bool accept(Session& s, std::span<const std::uint8_t> d, const net::Header& h, int n,
            ReceiveCounters& c, Decode&& decode) noexcept {
  const auto refuse = [&](net::WireError e) {
    ++c.refused[static_cast<std::size_t>(e)];
    return false;
  };
  if (h.joints != n) return refuse(net::WireError::kBadJoints);
  if (const net::WireError v = net::verify(d, h, s.key); v != net::WireError::kNone)
    return refuse(v);
  if (const net::WireError p = decode(d, h); p != net::WireError::kNone) return refuse(p);
  switch (s.replay.check_and_mark(h.seq)) {
    case net::ReplayWindow::Verdict::kReplay:
      ++c.replayed;
      return false;
    case net::ReplayWindow::Verdict::kTooOld:
      ++c.too_old;
      return false;
    default:
      return true;
  }
}

}  // namespace splitloop::link
