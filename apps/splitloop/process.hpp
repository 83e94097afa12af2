#pragma once
// Shared by `rc`, `mc` and `loopback`: the signals that stop a runtime and
// the warning of a run without authentication (the summaries themselves are
// the library's: splitloop/results/realtime_results.hpp).

#include <functional>

namespace splitloop::app {

/// SIGINT / SIGTERM call `stop` (once installed, for the life of the process).
void on_stop_signal(std::function<void()> stop);

/// Prints the loud warning of a run without authentication.
void warn_unauthenticated(const char* who);

}  // namespace splitloop::app
