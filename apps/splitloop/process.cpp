#include "process.hpp"

#include <atomic>
#include <csignal>
#include <iostream>

namespace splitloop::app {
namespace {

std::function<void()>& stop_function() {
  static std::function<void()> f;
  return f;
}
std::atomic<bool> g_stop_requested{false};

extern "C" void handle_stop(int) {
  g_stop_requested.store(true);
  // only the runtime's atomic store happens here (async-signal-safe)
  if (stop_function()) stop_function()();
}

}  // namespace

void on_stop_signal(std::function<void()> stop) {
  stop_function() = std::move(stop);
  std::signal(SIGINT, handle_stop);
  std::signal(SIGTERM, handle_stop);
}

void warn_unauthenticated(const char* who) {
  std::cerr << "\n*** WARNING: the " << who << " runs WITHOUT authentication (key: none).\n"
            << "*** Anyone who can send a datagram to it can command the robot.\n"
            << "*** Lab use only: create a key with `splitloop keygen FILE`.\n\n";
}

}  // namespace splitloop::app
