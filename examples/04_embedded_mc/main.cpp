// 04: a Main Controller inside your own program.
//
//   embedded_mc --bind HOST:PORT --key FILE [--robots N] [--scenario FILE] [--seconds S]
//
// The MC runtime on a thread of this program, serving robots 1..N (each
// running the scenario's controller) while the program goes on with its
// own work; then it stops the MC and reports what it served. Point
// `splitloop rc` (or example 02 or 03) at it with the same key.
#include <iostream>
#include <splitloop/core/error.hpp>
#include <splitloop/net/auth.hpp>
#include <splitloop/runtime/mc_runtime.hpp>
#include <splitloop/scenario/scenario.hpp>
#include <splitloop/scenario/system.hpp>
#include <thread>

namespace sl = splitloop;

int main(int argc, char** argv) {
  std::string bind = "127.0.0.1:47000", key,
              scenario =
                  std::string(SPLITLOOP_DATA_DIR) + "/config/experiments/split_sin_30ms.yaml";
  int robots = 1;
  double seconds = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--bind")
      bind = argv[i + 1];
    else if (a == "--key")
      key = argv[i + 1];
    else if (a == "--robots")
      robots = std::atoi(argv[i + 1]);
    else if (a == "--scenario")
      scenario = argv[i + 1];
    else if (a == "--seconds")
      seconds = std::atof(argv[i + 1]);
  }
  if (key.empty() || robots < 1) {
    std::cerr << "usage: embedded_mc --bind HOST:PORT --key FILE [--robots N] [--scenario FILE] "
                 "[--seconds S]\n";
    return 2;
  }
  try {
    sl::net::crypto_init();
    const sl::scenario::Scenario sc = sl::scenario::load_scenario(scenario);
    const sl::net::MacKey psk = sl::net::load_key_file(key);
    sl::runtime::McRuntimeConfig cfg;
    cfg.bind = bind;
    cfg.period = sc.timing.mc_period;
    for (int id = 1; id <= robots; ++id) {
      cfg.robots.push_back(sl::scenario::mc_robot_setup(sc, static_cast<std::uint32_t>(id)));
      cfg.robots.back().psk = psk;
    }
    sl::runtime::McRuntime mc(cfg);
    std::cout << "MC listening on " << mc.local().text() << " for " << robots << " robot(s)"
              << std::endl;
    sl::runtime::McRunResult r;
    std::thread server([&] { r = mc.run(); });  // run() = begin(), cycle() until stopped, finish()

    // the program's own work goes on meanwhile
    for (int s = 0; s < static_cast<int>(seconds); ++s) {
      std::this_thread::sleep_for(std::chrono::seconds(1));
      std::cout << "(the program's own work, " << s + 1 << " s)" << std::endl;
    }
    mc.stop();  // from any thread
    server.join();
    std::uint64_t samples = 0, commands = 0, sessions = 0;
    for (const auto& x : r.robots) {
      samples += x.counters.samples;
      commands += x.counters.commands_sent;
      sessions += x.link.sessions;
    }
    std::cout << "served " << sessions << " session(s): " << samples << " samples in, " << commands
              << " commands out\n";
    return 0;
  } catch (const sl::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}
