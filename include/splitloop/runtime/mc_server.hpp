#pragma once
// One MC over several cores: `shards` McRuntimes on one UDP port
// (SO_REUSEPORT), robot r served by shard r % shards. The kernel hands each
// datagram to its robot's shard by the robot id in its header (a classic BPF
// program on the port: net::UdpSocket::steer_by_robot_id), so that shards
// share nothing: each has its own socket, robots, handshake budget and loop,
// on a thread of its own (pinned to CPU rt.cpu + k when rt.cpu is set). With
// one shard it is the McRuntime, on the caller's thread.

#include <memory>
#include <thread>
#include <vector>

#include "splitloop/runtime/mc_runtime.hpp"

namespace splitloop::runtime {

class McServer {
 public:
  /// Throws splitloop::Error when a shard would serve no robot, or the port
  /// cannot be shared or steered.
  McServer(McRuntimeConfig config, int shards);
  ~McServer();

  net::Endpoint local() const { return shards_.front()->local(); }
  int shards() const noexcept { return static_cast<int>(shards_.size()); }
  /// Shard k's live figures (another thread may read them while it runs).
  const McLive& live(int k) const noexcept { return shards_[static_cast<std::size_t>(k)]->live(); }
  /// Timed paths for a central robot (McRuntime::paths, in its shard);
  /// nullptr when no shard serves it.
  PathInbox* paths(std::uint32_t robot_id);
  /// Every shard until stop() or the duration; their results as one (robots
  /// by id, the refusals before a robot was known and the cycles summed).
  McRunResult run();
  void stop() noexcept;

 private:
  std::vector<std::unique_ptr<McRuntime>> shards_;
};

/// The shard that serves `robot_id` among `shards`.
inline int shard_of(std::uint32_t robot_id, int shards) noexcept {
  return static_cast<int>(robot_id % static_cast<std::uint32_t>(shards));
}

}  // namespace splitloop::runtime
