#pragma once
// The RC's hand-over between its primary MC and a standby, as a pure state
// machine: no socket, no clock of its own, no link. RcRuntime tells it what
// happened (a period passed, a command was accepted, a WELCOME opened a
// session) and does what it answers (start a handshake with the other MC,
// abandon it); the record of every hand-over is written by the same
// transitions, so what the record says and what the RC did cannot differ.
//
//   in session with MC k ──(no command for handover_after)──► handing over to 1 - k
//   handing over ──(a command from k)──► in session with k    [cancelled; the
//                                         handshake is abandoned: a COOKIE or
//                                         WELCOME that answers it is ignored]
//   handing over ──(a WELCOME from m)──► in session with m    [m != k: handed
//                                         over; m == k: cancelled, k restarted]
//
// Where HELLOs go: while handing over, to the other MC; an attempt that went
// unanswered (a second HELLO of the same handshake) tries the other MC next,
// so a RC whose MC restarted finds whichever of the two answers.

#include <array>
#include <cstdint>
#include <vector>

#include "splitloop/core/time.hpp"

namespace splitloop::link {

/// One hand-over, as the record (summary.json) keeps it.
struct HandoverRecord {
  TimeNs t = 0;               // experiment clock: when the RC gave up on its MC
  TimeNs quiet = 0;           // how long no command had come then
  TimeNs session = -1;        // after t: the other MC's WELCOME (-1: none came)
  TimeNs first_command = -1;  // after t: its first command accepted (-1: none)
  bool to_standby = true;     // false: back to the primary
  bool cancelled = false;     // the session's MC answered again first: no hand-over happened
};

class HandoverMachine {
 public:
  static constexpr std::size_t kRecords = 64;  // the first 64 are kept
  /// `standby`: a second MC is configured; `after`: how long the session's MC
  /// may stay quiet before the RC turns to the other [ns].
  HandoverMachine(bool standby, TimeNs after);

  int session_mc() const noexcept { return session_mc_; }  // where samples go (0: primary)
  int hello_mc() const noexcept { return hello_mc_; }      // where HELLOs go
  bool handing_over() const noexcept { return handing_over_; }
  const std::vector<HandoverRecord>& records() const noexcept { return records_; }

  /// A period while running; `safe`: the RC's guard holds (no hand-over then:
  /// a safe RC is already saying HELLO to both). True: a hand-over starts now,
  /// the link must restart its handshake (a fresh nonce, HELLO at once).
  bool period(TimeNs now, TimeNs experiment_t, bool running, bool safe) noexcept;
  /// The link sent a HELLO: the second and later of one handshake try the
  /// other MC (with a standby).
  void hello_sent() noexcept;
  /// A command accepted in the open session. True: a hand-over under way was
  /// cancelled, the link must abandon its handshake (a fresh nonce, no HELLO).
  bool command(TimeNs now) noexcept;
  /// A WELCOME from MC `mc` opened a session (the first, or a new one).
  void session(TimeNs now, int mc) noexcept;

 private:
  bool standby_;
  TimeNs after_;
  int session_mc_ = 0, hello_mc_ = 0;
  bool handing_over_ = false;
  int attempts_ = 0;                     // HELLOs of this handshake
  TimeNs started_ = 0;                   // monotonic: when the hand-over under way began
  TimeNs last_command_ = -1;             // monotonic: the last command (or the session's start)
  std::vector<HandoverRecord> records_;  // reserved once: kRecords
};

}  // namespace splitloop::link
