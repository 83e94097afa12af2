#pragma once
// Helpers for the real-process tests: a scratch folder, keys, MC and RC
// configuration files, free ports, and reading the results back.

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "splitloop/net/auth.hpp"
#include "splitloop/net/udp.hpp"
#include "support/process.hpp"
#include "support/test_support.hpp"

namespace splitloop::test {

/// Built with address or thread sanitizer (the `asan` preset): everything runs
/// ~3x slower, so the tests that measure timing scale down or skip.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif

#ifdef SPLITLOOP_BIN
/// The `splitloop` program under test.
inline const std::string kBin = SPLITLOOP_BIN;
#endif

struct Scratch {
  std::string dir;
  explicit Scratch(const std::string& name) {
    dir = (std::filesystem::temp_directory_path() /
           ("splitloop_" + name + "_" + std::to_string(::getpid())))
              .string();
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~Scratch() {
    if (!::testing::Test::HasFailure())
      std::filesystem::remove_all(dir);
    else
      std::cout << "[ kept     ] " << dir << "\n";
  }
  std::string path(const std::string& f) const { return dir + "/" + f; }
  void write(const std::string& f, const std::string& text) const {
    std::ofstream(path(f)) << text;
  }
  std::string key() const {
    const std::string k = path("robot.key");
    if (!std::filesystem::exists(k)) net::write_key_file(k);
    return k;
  }
};

/// The SCHED_FIFO priority the real-process tests give their loops: 80 where
/// this machine permits real-time scheduling (root, CAP_SYS_NICE or
/// RLIMIT_RTPRIO), 0 (the normal scheduler) where it does not. A deployment
/// runs its loops this way; without it any other load on the machine starves
/// them, and the timing assertions would measure the scheduler, not splitloop.
inline int rt_priority() {
  static const int priority = [] {
    bool permitted = false;
    std::thread([&] {
      sched_param sp{};
      sp.sched_priority = 1;
      permitted = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &sp) == 0;
    }).join();
    std::cout << "[ realtime ] MC and RC loops "
              << (permitted ? "at SCHED_FIFO priority 80"
                            : "on the normal scheduler (SCHED_FIFO not permitted here)")
              << "\n";
    return permitted ? 80 : 0;
  }();
  return priority;
}

inline std::string rt_yaml() {
  return "realtime: {priority: " + std::to_string(rt_priority()) + "}\n";
}

inline std::string rt_flag() { return " --priority " + std::to_string(rt_priority()); }

/// A UDP port free right now on 127.0.0.1.
inline int free_port() {
  net::UdpSocket s = net::UdpSocket::bind("127.0.0.1:0");
  const std::string t = s.local().text();
  return std::stoi(t.substr(t.rfind(':') + 1));
}

/// The watchdog for runs whose subject is not the watchdog. A kernel without
/// real-time guarantees may not run a loop for tens of ms, and with the
/// paper's 50 ms such a stall on top of a few ms of command age trips the
/// safe state, as it must. 200 ms keeps a stall from turning a test of
/// something else into a test of the machine; the tests of the watchdog
/// itself keep 50 ms (fault_test.cpp, standby_test.cpp).
inline constexpr double kWideStaleMs = 200.0;
inline const std::string kWideWatchdog = "safety.stale_ms=200";

inline std::string scenario_file(const std::string& name) {
  return source_path("config/experiments/" + name);
}

/// mc.yaml serving robots id..id+count-1 running `scenario` with `overrides` (k=v;k=v).
inline std::string mc_yaml(const Scratch& s, int port, const std::string& scenario,
                           const std::string& overrides, int count = 1,
                           const std::string& extra = "") {
  return "bind: 127.0.0.1:" + std::to_string(port) + "\naddress_file: mc.address\nout: mc\n" +
         extra + rt_yaml() + "robots:\n  - id: 1\n    count: " + std::to_string(count) +
         "\n    key: " + s.key() + "\n    scenario: " + scenario + "\n    scenario_set: \"" +
         overrides + "\"\n";
}

inline std::string rc_yaml(const Scratch& s, int mc_port, int rc_port, const std::string& scenario,
                           const std::string& overrides, int robots = 1,
                           const std::string& extra = "") {
  return "scenario: " + scenario + "\nrobot_id: 1\nrobots: " + std::to_string(robots) +
         "\nmc: 127.0.0.1:" + std::to_string(mc_port) +
         "\nbind: 127.0.0.1:" + std::to_string(rc_port) + "\nkey: " + s.key() +
         "\nout: rc\nscenario_set: \"" + overrides + "\"\n" + extra + rt_yaml();
}

inline bool wait_for_file(const std::string& path, double seconds) {
  for (int i = 0; i < seconds * 100; ++i) {
    if (std::filesystem::exists(path)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

inline nlohmann::json read_json(const std::string& path) {
  std::ifstream f(path);
  return f ? nlohmann::json::parse(f) : nlohmann::json();
}

inline std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace splitloop::test
