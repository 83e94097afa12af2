#pragma once
// A man in the middle for the fault tests: a UDP relay between an RC and
// the MC (the RC is configured with the relay's address as its MC), on its
// own thread, that can cut the link for a while (a partition), and duplicate,
// hold back (reorder) or corrupt the session's datagrams. It counts what it
// did, so that a test can check that the two ends counted the same.
//
// Only SAMPLE, MODEL_TERM and TORQUE are impaired: every datagram then has
// exactly one fate at its receiver (a duplicate is a replay, a corrupted one
// fails its checks), which keeps the accounting exact.

#include <atomic>
#include <mutex>
#include <thread>

#include "splitloop/core/random.hpp"
#include "splitloop/net/udp.hpp"
#include "splitloop/net/wire.hpp"
#include "splitloop/rt/periodic.hpp"

namespace splitloop::test {

struct ProxySpec {
  double duplicate = 0.0, reorder = 0.0, corrupt = 0.0;  // probabilities per datagram
  TimeNs partition_from = -1, partition_to = -1;         // since start(), both ways [ns]
  std::uint64_t seed = 1;
};

struct ProxyCounts {
  // per direction: [0] RC -> MC, [1] MC -> RC
  std::array<std::uint64_t, 2> intact{}, duplicated{}, reordered{}, corrupted{}, cut{};
};

class Proxy {
 public:
  Proxy(net::Endpoint mc, ProxySpec spec)
      : mc_(mc),
        spec_(spec),
        rng_(spec.seed),
        front_(net::UdpSocket::bind("127.0.0.1:0")),
        back_(net::UdpSocket::bind("127.0.0.1:0")) {}
  ~Proxy() { stop(); }
  /// Where the RC sends.
  net::Endpoint address() const { return front_.local(); }
  void start() {
    start_ = rt::now();
    thread_ = std::thread([this] { run(); });
  }
  void stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  ProxyCounts counts() {
    std::lock_guard<std::mutex> lock(mutex_);
    return counts_;
  }

 private:
  static bool session_traffic(std::span<const std::uint8_t> d) {
    net::Header h;
    if (net::decode_header(d, h) != net::WireError::kNone) return false;
    return h.type == net::MsgType::kSample || h.type == net::MsgType::kModelTerm ||
           h.type == net::MsgType::kTorque;
  }

  void relay(int dir, std::span<const std::uint8_t> d, net::UdpSocket& out, const net::Endpoint& to,
             std::vector<std::uint8_t>& held) {
    std::lock_guard<std::mutex> lock(mutex_);
    const TimeNs t = rt::now() - start_;
    if (t >= spec_.partition_from && t < spec_.partition_to) {
      ++counts_.cut[dir];
      return;
    }
    const bool impair = session_traffic(d);
    const double u = impair ? rng_.uniform() : 1.0;
    if (u < spec_.corrupt) {
      std::vector<std::uint8_t> bad(d.begin(), d.end());
      bad[rng_.next() % bad.size()] ^= static_cast<std::uint8_t>(1u << (rng_.next() % 8));
      out.send_to(bad, to);
      ++counts_.corrupted[dir];
      return;
    }
    if (u < spec_.corrupt + spec_.reorder && held.empty()) {
      held.assign(d.begin(), d.end());  // goes out after the next one (or 2 ms later)
      held_since_[dir] = rt::now();
      ++counts_.reordered[dir];
      ++counts_.intact[dir];
      return;
    }
    out.send_to(d, to);
    ++counts_.intact[dir];
    if (u < spec_.corrupt + spec_.reorder + spec_.duplicate) {
      out.send_to(d, to);
      ++counts_.duplicated[dir];
    }
    if (!held.empty()) {
      out.send_to(held, to);
      held.clear();
    }
  }

  void run() {
    std::array<std::uint8_t, net::kMaxDatagram + 1> buf{};
    std::vector<std::uint8_t> held_up, held_down;
    while (!stop_.load()) {
      bool any = false;
      net::Endpoint from;
      for (long n; (n = front_.receive(buf, from)) > 0;) {
        rc_ = from;
        relay(0, {buf.data(), static_cast<std::size_t>(n)}, back_, mc_, held_up);
        any = true;
      }
      for (long n; (n = back_.receive(buf, from)) > 0;) {
        if (rc_.valid())
          relay(1, {buf.data(), static_cast<std::size_t>(n)}, front_, rc_, held_down);
        any = true;
      }
      // a held datagram with nothing after it goes out late rather than never
      for (int dir = 0; dir < 2; ++dir) {
        std::vector<std::uint8_t>& held = dir == 0 ? held_up : held_down;
        if (!held.empty() && rt::now() - held_since_[dir] > 2 * kNsPerMs &&
            (dir == 0 || rc_.valid())) {
          (dir == 0 ? back_ : front_).send_to(held, dir == 0 ? mc_ : rc_);
          held.clear();
        }
      }
      if (!any) rt::sleep_until(rt::now() + 20 * kNsPerUs);
    }
  }

  net::Endpoint mc_, rc_;
  ProxySpec spec_;
  Rng rng_;
  net::UdpSocket front_, back_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::mutex mutex_;
  ProxyCounts counts_;
  TimeNs start_ = 0;
  std::array<TimeNs, 2> held_since_{};
};

}  // namespace splitloop::test
