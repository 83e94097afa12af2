#include "splitloop/link/handover.hpp"

namespace splitloop::link {

HandoverMachine::HandoverMachine(bool standby, TimeNs after) : standby_(standby), after_(after) {
  records_.reserve(kRecords);
}

bool HandoverMachine::period(TimeNs now, TimeNs experiment_t, bool running, bool safe) noexcept {
  if (!standby_ || !running || safe || handing_over_ || last_command_ < 0 ||
      now - last_command_ <= after_)
    return false;
  handing_over_ = true;
  started_ = now;
  hello_mc_ = 1 - session_mc_;
  attempts_ = 0;
  if (records_.size() < records_.capacity())
    records_.push_back({experiment_t, now - last_command_, -1, -1, hello_mc_ == 1, false});
  return true;
}

void HandoverMachine::hello_sent() noexcept {
  if (standby_ && attempts_++ > 0) hello_mc_ = 1 - hello_mc_;  // unanswered: the other MC next
}

bool HandoverMachine::command(TimeNs now) noexcept {
  last_command_ = now;
  if (!records_.empty()) {
    HandoverRecord& last = records_.back();
    if (last.session >= 0 && last.first_command < 0) last.first_command = now - started_;
  }
  if (!handing_over_) return false;
  handing_over_ = false;  // the session's MC answers again: stay with it
  hello_mc_ = session_mc_;
  attempts_ = 0;
  if (!records_.empty()) records_.back().cancelled = true;
  return true;
}

void HandoverMachine::session(TimeNs now, int mc) noexcept {
  const bool moved = mc != session_mc_;
  if (handing_over_ && !records_.empty()) {
    HandoverRecord& last = records_.back();
    if (moved)
      last.session = now - started_;
    else
      last.cancelled = true;  // the same MC again (it restarted): no hand-over happened
  }
  handing_over_ = false;
  session_mc_ = hello_mc_ = mc;
  attempts_ = 0;
  last_command_ = now;
}

}  // namespace splitloop::link
