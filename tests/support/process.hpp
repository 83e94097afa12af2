#pragma once
// Runs a real process through the shell and captures its output and exit code.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace splitloop::test {

struct ProcessResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr, interleaved
};

inline ProcessResult run(const std::string& command) {
  ProcessResult r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf;
  std::size_t got;
  while ((got = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), got);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace splitloop::test

#include "splitloop/rt/child_process.hpp"

namespace splitloop::test {

/// A child process with its output in a log file (killed if not waited for).
using Child = rt::ChildProcess;

}  // namespace splitloop::test
