#pragma once
// A real `splitloop mc` serving robot 1 of the split sinusoid scenario, and
// a hand-written RC holding its key: what the protocol tests talk to.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "process/peer.hpp"
#include "process/realtime_support.hpp"

namespace splitloop::test {

/// A real MC serving robot 1 of the split sinusoid scenario (overrides `set`).
struct RealMc {
  Scratch& s;
  int port = free_port();
  std::unique_ptr<Child> child;
  RealMc(Scratch& scratch, const std::string& set, const std::string& extra = "") : s(scratch) {
    s.write("mc.yaml", mc_yaml(s, port, scenario_file("split_sin_30ms.yaml"), set, 1, extra));
    child = std::make_unique<Child>(
        std::vector<std::string>{kBin, "mc", "--config", s.path("mc.yaml")}, s.path("mc.log"));
    EXPECT_TRUE(wait_for_file(s.path("mc.address"), 5)) << read_text(s.path("mc.log"));
  }
  net::Endpoint endpoint() const { return net::resolve("127.0.0.1:" + std::to_string(port)); }
  nlohmann::json all;  // mc.json, once stopped
  /// Stops the MC and returns its robot 1's section of mc.json.
  nlohmann::json stop() {
    child->signal(SIGTERM);
    child->wait();
    all = read_json(s.path("mc/mc.json"));
    return all.contains("robots") ? all["robots"][0] : nlohmann::json();
  }
};

inline HandRc hand_rc(const Scratch& s) {
  HandRc rc;
  rc.psk = net::load_key_file(s.key());
  return rc;
}

}  // namespace splitloop::test
