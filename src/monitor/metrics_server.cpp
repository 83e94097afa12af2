#include "splitloop/monitor/metrics_server.hpp"

#include <httplib.h>

#include <atomic>
#include <thread>

#include "splitloop/core/error.hpp"
#include "splitloop/monitor/prometheus.hpp"

namespace splitloop::monitor {

struct MetricsServer::Impl {
  httplib::Server server;
  std::thread thread;
  net::Endpoint bound;
  std::atomic<std::uint64_t> requests{0};
  std::atomic<bool> done{false};  // listen_after_bind returned
};

MetricsServer::MetricsServer(const std::string& bind, std::function<std::string()> render)
    : impl_(std::make_unique<Impl>()) {
  const net::Endpoint at = net::resolve(bind);  // names the text if it is not host:port
  const std::string text = at.text();
  const std::size_t colon = text.rfind(':');
  std::string host = text.substr(0, colon);
  if (host.size() > 2 && host.front() == '[') host = host.substr(1, host.size() - 2);
  const int port = std::stoi(text.substr(colon + 1));
  httplib::Server& s = impl_->server;
  // one scrape at a time is plenty; a flood of connections waits its turn
  s.new_task_queue = [] { return new httplib::ThreadPool(1); };
  // SO_REUSEADDR (a restarted MC gets its port back at once), but not
  // cpp-httplib's default SO_REUSEPORT: a second server on a port in use
  // must fail, not share its scrapes
  s.set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  s.set_read_timeout(2, 0);
  s.set_write_timeout(2, 0);
  s.set_keep_alive_max_count(10);
  s.Get("/metrics", [this, render](const httplib::Request&, httplib::Response& res) {
    res.set_content(render(), kPrometheusContentType);
    impl_->requests.fetch_add(1, std::memory_order_relaxed);
  });
  s.Get("/", [](const httplib::Request&, httplib::Response& res) {
    res.set_content("splitloop: metrics at /metrics (Prometheus text format)\n", "text/plain");
  });
  const int got = port == 0 ? s.bind_to_any_port(host) : (s.bind_to_port(host, port) ? port : -1);
  if (got <= 0)
    throw Error(cat("metrics: cannot listen on ", bind, " (address in use, or not this host's)"));
  impl_->bound = net::resolve(text.substr(0, colon + 1) + std::to_string(got));
  impl_->thread = std::thread([this] {
    impl_->server.listen_after_bind();
    impl_->done.store(true);
  });
}

MetricsServer::~MetricsServer() {
  // stop() is only heard once the server runs: wait for that (or for a
  // listen that ended by itself), then stop it once
  while (!impl_->done.load()) {
    if (impl_->server.is_running()) {
      impl_->server.stop();
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (impl_->thread.joinable()) impl_->thread.join();
}

net::Endpoint MetricsServer::local() const { return impl_->bound; }

std::uint64_t MetricsServer::requests() const noexcept {
  return impl_->requests.load(std::memory_order_relaxed);
}

}  // namespace splitloop::monitor
