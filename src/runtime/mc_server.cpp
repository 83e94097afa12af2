#include "splitloop/runtime/mc_server.hpp"

#include <algorithm>

#include "splitloop/core/error.hpp"

namespace splitloop::runtime {
namespace {

void add(link::ReceiveCounters& to, const link::ReceiveCounters& c) {
  to.accepted += c.accepted;
  for (std::size_t i = 0; i < to.refused.size(); ++i) to.refused[i] += c.refused[i];
  to.truncated += c.truncated;
  to.unknown_robot += c.unknown_robot;
  to.wrong_session += c.wrong_session;
  to.wrong_type += c.wrong_type;
  to.replayed += c.replayed;
  to.too_old += c.too_old;
  to.handshakes += c.handshakes;
  to.late += c.late;
}

}  // namespace

McServer::McServer(McRuntimeConfig config, int shards) {
  if (shards < 1 || shards > 64) throw Error(expected_found("MC shards", "1 to 64", cat(shards)));
  if (shards > 1 && !config.command.listen.empty())
    throw Error(expected_found("MC shards with a command port (mc.yaml `command`)", "shards: 1",
                               cat("shards: ", shards)));
  if (shards == 1) {
    shards_.push_back(std::make_unique<McRuntime>(std::move(config)));
    return;
  }
  std::vector<McRuntimeConfig> parts(static_cast<std::size_t>(shards), config);
  for (auto& p : parts) p.robots.clear();
  for (McRobotSetup& r : config.robots)
    parts[static_cast<std::size_t>(shard_of(r.robot_id, shards))].robots.push_back(std::move(r));
  for (int k = 0; k < shards; ++k) {
    McRuntimeConfig& p = parts[static_cast<std::size_t>(k)];
    if (p.robots.empty())
      throw Error(expected_found(cat("MC shard ", k, " of ", shards),
                                 "at least one robot (shard = robot id % shards)", "none"));
    p.share_port = true;
    // the first shard picks the port (0: any free one), the others join it
    if (k > 0) p.bind = shards_.front()->local().text();
    if (config.rt.cpu >= 0) p.rt.cpu = config.rt.cpu + k;
    shards_.push_back(std::make_unique<McRuntime>(std::move(p)));
  }
  shards_.front()->socket().steer_by_robot_id(static_cast<std::uint32_t>(shards));
}

McServer::~McServer() = default;

PathInbox* McServer::paths(std::uint32_t robot_id) {
  for (auto& s : shards_)
    if (PathInbox* p = s->paths(robot_id)) return p;
  return nullptr;
}

void McServer::stop() noexcept {
  for (auto& s : shards_) s->stop();
}

McRunResult McServer::run() {
  if (shards_.size() == 1) return shards_.front()->run();
  std::vector<McRunResult> results(shards_.size());
  std::vector<std::thread> threads;
  for (std::size_t k = 1; k < shards_.size(); ++k)
    threads.emplace_back([this, k, &results] { results[k] = shards_[k]->run(); });
  results[0] = shards_[0]->run();
  for (auto& t : threads) t.join();
  McRunResult out = std::move(results[0]);
  for (std::size_t k = 1; k < results.size(); ++k) {
    McRunResult& r = results[k];
    for (auto& robot : r.robots) out.robots.push_back(std::move(robot));
    add(out.unrouted, r.unrouted);
    out.cycles.merge(r.cycles);
    out.send_failures += r.send_failures;
    for (auto& w : r.rt.warnings) out.rt.warnings.push_back(cat("shard ", k, ": ", w));
  }
  std::sort(out.robots.begin(), out.robots.end(),
            [](const McRobotResult& a, const McRobotResult& b) { return a.robot_id < b.robot_id; });
  return out;
}

}  // namespace splitloop::runtime
