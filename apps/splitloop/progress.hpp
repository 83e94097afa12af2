#pragma once
// A progress bar on stderr (redrawn in place on a terminal, a line per 10 %
// otherwise: CI logs).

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

}  // namespace splitloop::app
