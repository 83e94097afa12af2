#pragma once
// A child process with its stdout and stderr in a log file: how `splitloop
// loopback` runs the MC and the RC as separate processes (and how the
// real-process tests run them too). Owns the process: a ChildProcess that is
// destroyed before it was waited for kills it.

#include <sys/types.h>

#include <string>
#include <vector>

namespace splitloop::rt {

class ChildProcess {
 public:
  /// Starts `program` (default: argv[0]) with `argv`, writing its output to
  /// `log`. Throws splitloop::Error naming the program if it cannot start.
  ChildProcess(const std::vector<std::string>& argv, const std::string& log,
               const std::string& program = "");
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  void signal(int sig) const noexcept;
  /// Waits for the exit; the exit code, or 128 + the signal if killed (the
  /// same again once reaped).
  int wait() noexcept;
  /// True once the process has exited (then wait() returns at once).
  bool exited() noexcept;

 private:
  int reap(int status) noexcept;
  pid_t pid_ = -1;
  int status_ = -1;  // the exit code once reaped
};

}  // namespace splitloop::rt
