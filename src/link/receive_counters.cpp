#include "splitloop/link/receive_counters.hpp"

namespace splitloop::link {

std::uint64_t ReceiveCounters::total() const noexcept {
  std::uint64_t t = accepted + truncated + unknown_robot + wrong_session + wrong_type + replayed +
                    too_old + handshakes + late;
  for (std::uint64_t r : refused) t += r;
  return t;
}

}  // namespace splitloop::link
