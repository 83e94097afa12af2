#include "splitloop/runtime/path_inbox.hpp"

namespace splitloop::runtime {

PathInbox::PathInbox() {
  for (auto& s : slots_) s = std::make_unique<Slot>();
}

void PathInbox::post(const motion::TimedPath& path, TimeNs start_realtime) noexcept {
  Slot& s = *slots_[back_];
  s.path.assign(path);
  s.start_realtime = start_realtime;
  // release: the slot's contents before its index; acquire: the slot handed back is free
  const std::uint32_t before = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel);
  if (before & kFresh) bump(replaced_);
  back_ = before & ~kFresh;
}

const motion::TimedPath* PathInbox::take(TimeNs& start_realtime) noexcept {
  if (!(middle_.load(std::memory_order_relaxed) & kFresh)) return nullptr;
  front_ = middle_.exchange(front_, std::memory_order_acq_rel) & ~kFresh;
  const Slot& s = *slots_[front_];
  start_realtime = s.start_realtime;
  return &s.path;
}

PathCounters PathInbox::counters() const noexcept {
  PathCounters c;
  c.received = received_.load(std::memory_order_relaxed);
  c.invalid = invalid_.load(std::memory_order_relaxed);
  c.replaced = replaced_.load(std::memory_order_relaxed);
  for (std::size_t i = 0; i < c.verdicts.size(); ++i)
    c.verdicts[i] = verdicts_[i].load(std::memory_order_relaxed);
  return c;
}

}  // namespace splitloop::runtime
