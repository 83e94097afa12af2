#include "splitloop/rt/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstring>

#include "splitloop/core/error.hpp"

extern char** environ;

namespace splitloop::rt {

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const std::string& log,
                           const std::string& program) {
  if (argv.empty()) throw Error("ChildProcess: expected a command line, found none");
  const std::string path = program.empty() ? argv[0] : program;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const int rc = ::posix_spawn(&pid_, path.c_str(), &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    pid_ = -1;
    throw Error(cat("cannot start ", path, ": ", std::strerror(rc)));
  }
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    wait();
  }
}

void ChildProcess::signal(int sig) const noexcept {
  if (pid_ > 0) ::kill(pid_, sig);
}

int ChildProcess::reap(int status) noexcept {
  pid_ = -1;
  status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return status_;
}

int ChildProcess::wait() noexcept {
  if (pid_ <= 0) return status_;
  int status = 0;
  if (::waitpid(pid_, &status, 0) != pid_) return -1;
  return reap(status);
}

bool ChildProcess::exited() noexcept {
  if (pid_ <= 0) return true;
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) != pid_) return false;
  reap(status);
  return true;
}

}  // namespace splitloop::rt
