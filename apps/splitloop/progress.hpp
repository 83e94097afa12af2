#pragma once
// A progress bar on stderr (redrawn in place on a terminal, a line per 10 %
// otherwise: CI logs), and where the program finds its own data files.

#include <unistd.h>

#include <cstdio>
#include <string>

namespace splitloop::app {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label) : label_(std::move(label)), tty_(::isatty(2) == 1) {}

  void update(std::size_t done, std::size_t total) {
    if (total == 0) return;
    const int pct = static_cast<int>(100 * done / total);
    if (tty_) {
      const int width = 30, filled = static_cast<int>(width * done / total);
      std::fprintf(stderr, "\r%s [%s%s] %zu/%zu runs", label_.c_str(),
                   std::string(filled, '#').c_str(), std::string(width - filled, ' ').c_str(), done,
                   total);
      if (done == total) std::fprintf(stderr, "\n");
    } else if (pct / 10 > last_decile_ || done == total) {
      last_decile_ = pct / 10;
      std::fprintf(stderr, "%s: %zu/%zu runs (%d %%)\n", label_.c_str(), done, total, pct);
    }
    std::fflush(stderr);
  }

 private:
  std::string label_;
  bool tty_;
  int last_decile_ = -1;
};

/// Finds one of splitloop's own files (a scenario, a robot, a plot script):
/// as given; else in the installed tree (<prefix>/share/splitloop, beside
/// the program's <prefix>/bin); else in the source tree it was built from.
inline std::string data_path(const std::string& relative) {
  if (::access(relative.c_str(), R_OK) == 0) return relative;
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    std::string dir(exe, static_cast<std::size_t>(n));
    dir = dir.substr(0, dir.rfind('/'));
    const std::string installed = dir + "/../share/splitloop/" + relative;
    if (::access(installed.c_str(), R_OK) == 0) return installed;
  }
  const std::string built = std::string(SPLITLOOP_SOURCE_DIR) + "/" + relative;
  if (::access(built.c_str(), R_OK) == 0) return built;
  return relative;
}

}  // namespace splitloop::app
