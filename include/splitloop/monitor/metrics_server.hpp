#pragma once
// An HTTP endpoint for Prometheus: GET /metrics answers with what `render`
// returns at that moment (prometheus_text of a runtime's live figures). It
// runs on threads of its own on the normal scheduler, never on a real-time
// loop; the loop does not know it is watched. Built on cpp-httplib, which
// no public header includes.

#include <functional>
#include <memory>
#include <string>

#include "splitloop/net/udp.hpp"

namespace splitloop::monitor {

class MetricsServer {
 public:
  /// Binds `bind` ("127.0.0.1:9100", "[::1]:9100"; port 0 picks a free one)
  /// and starts serving. Throws splitloop::Error naming the address if it
  /// cannot be bound.
  MetricsServer(const std::string& bind, std::function<std::string()> render);
  /// Stops serving and joins its threads.
  ~MetricsServer();
  MetricsServer(const MetricsServer&) = delete;
  MetricsServer& operator=(const MetricsServer&) = delete;

  /// The address actually bound.
  net::Endpoint local() const;
  /// Requests answered so far.
  std::uint64_t requests() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace splitloop::monitor
