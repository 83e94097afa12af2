#include "splitloop/results/plots.hpp"

#include <sys/wait.h>

#include <chrono>
#include <cstdio>

#include "splitloop/scenario/paths.hpp"

namespace splitloop::results {
namespace {

/// `s` as one word of a POSIX shell command line.
std::string quoted(const std::string& s) {
  std::string out(1, '\'');
  for (char c : s) {
    if (c == '\'') {
      out.append("'\\''");  // close, an escaped quote, reopen
    } else {
      out.push_back(c);
    }
  }
  out.push_back('\'');
  return out;
}

}  // namespace

PlotOutcome run_plot(const std::string& script, const std::vector<std::string>& args) {
  const auto t0 = std::chrono::steady_clock::now();
  PlotOutcome out;
  out.command = "/usr/bin/python3";
  out.command.append(" ").append(quoted(scenario::data_path(std::string("plots/").append(script))));
  for (const std::string& a : args) out.command.append(" ").append(quoted(a));
  if (FILE* p = ::popen((out.command + " 2>&1").c_str(), "r")) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) out.output += buf;
    const int status = ::pclose(p);
    out.ok = status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace splitloop::results
