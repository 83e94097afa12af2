#include "splitloop/link/receive_counters.hpp"

namespace splitloop::link {

std::uint64_t ReceiveCounters::total() const noexcept {
  std::uint64_t t = 0;
  for_each_counter(*this, [&](const CounterRow<ReceiveCounters>&, std::uint64_t v) { t += v; });
  for (const std::uint64_t r : refused) t += r;
  return t;
}

std::uint64_t ReceiveCounters::refused_total() const noexcept {
  std::uint64_t t = 0;
  for_each_counter(*this, [&](const CounterRow<ReceiveCounters>& row, std::uint64_t v) {
    if (row.kind == CounterKind::kRefusal) t += v;
  });
  for (const std::uint64_t r : refused) t += r;
  return t;
}

}  // namespace splitloop::link
