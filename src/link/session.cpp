#include "splitloop/link/session.hpp"

#include "splitloop/core/error.hpp"

namespace splitloop::link {

std::uint8_t wire_placement(node::Placement p, const char* who, std::uint32_t robot_id) {
  if (p == node::Placement::kLocal)
    throw Error(expected_found(cat(who, " robot ", robot_id, " placement"), "central or split",
                               "local (nothing to talk to an MC about)"));
  return static_cast<std::uint8_t>(p == node::Placement::kCentral ? net::Placement8::kCentral
                                                                  : net::Placement8::kSplit);
}

net::Header header_for(net::MsgType type, int joints, std::uint32_t robot_id, std::uint64_t session,
                       std::uint64_t seq, TimeNs now) noexcept {
  net::Header h;
  h.type = type;
  h.joints = static_cast<std::uint8_t>(joints);
  h.robot_id = robot_id;
  h.session = session;
  h.seq = seq;
  h.send_time = now;
  return h;
}

}  // namespace splitloop::link
