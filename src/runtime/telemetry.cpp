#include "splitloop/runtime/telemetry.hpp"

#include "splitloop/runtime/transport.hpp"

namespace splitloop::runtime {

void LiveHistogram::publish(const rt::Histogram& h) noexcept {
  std::array<std::uint64_t, kBounds.size()> below{};
  h.cumulative(kBounds, below);
  for (std::size_t i = 0; i < kBounds.size(); ++i)
    below_[i].store(below[i], std::memory_order_relaxed);
  count_.set(h.count());
  sum_ns_.store(h.sum_ns(), std::memory_order_relaxed);
}

void LiveReceive::publish(const link::ReceiveCounters& c) noexcept {
  counters.publish(c);
  for (std::size_t i = 0; i < refused.size(); ++i) refused[i].set(c.refused[i]);
}

std::uint64_t LiveReceive::refused_total() const noexcept {
  std::uint64_t n = 0;
  const auto& rows = CounterTable<link::ReceiveCounters>::rows;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i].kind == CounterKind::kRefusal) n += counters.get(i);
  for (const LiveValue& v : refused) n += v.get();
  return n;
}

void LiveLoop::publish(const rt::CycleStats& s) noexcept {
  cycles.set(s.cycles);
  overruns.set(s.overruns);
  missed_periods.set(s.missed_periods);
  wakeup.publish(s.wakeup);
  compute.publish(s.compute);
}

// A sequence lock without fences (which the thread sanitizer cannot follow):
// every data store is a release, so the odd sequence number stored before
// it is visible to whoever sees the data; every data load is an acquire, so
// the second read of the sequence number cannot move before them. A reader
// that saw any value of a write under way sees the number move, and retries.
// On x86 these are plain moves.
void LiveState::publish(const StateSnapshot& s) noexcept {
  constexpr auto rel = std::memory_order_release;
  const std::uint32_t seq = seq_.load(std::memory_order_relaxed);
  seq_.store(seq + 1, std::memory_order_relaxed);
  t_.store(s.t, rel);
  age_.store(s.command_age_ms, rel);
  n_.store(s.n, rel);
  safe_.store(s.safe, rel);
  has_u_.store(s.has_u, rel);
  for (int i = 0; i < s.n && i < kMaxJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    q_[k].store(s.q[k], rel);
    v_[k].store(s.v[k], rel);
    q_ref_[k].store(s.q_ref[k], rel);
    u_[k].store(s.u[k], rel);
  }
  seq_.store(seq + 2, rel);
}

bool LiveState::read(StateSnapshot& out) const noexcept {
  constexpr auto acq = std::memory_order_acquire;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const std::uint32_t before = seq_.load(acq);
    if (before == 0) return false;  // nothing published yet
    if (before & 1u) continue;      // a write is under way
    out.t = t_.load(acq);
    out.command_age_ms = age_.load(acq);
    out.n = n_.load(acq);
    out.safe = safe_.load(acq);
    out.has_u = has_u_.load(acq);
    for (int i = 0; i < out.n && i < kMaxJoints; ++i) {
      const auto k = static_cast<std::size_t>(i);
      out.q[k] = q_[k].load(acq);
      out.v[k] = v_[k].load(acq);
      out.q_ref[k] = q_ref_[k].load(acq);
      out.u[k] = u_[k].load(acq);
    }
    if (seq_.load(std::memory_order_relaxed) == before) return true;
  }
  return false;
}

}  // namespace splitloop::runtime
