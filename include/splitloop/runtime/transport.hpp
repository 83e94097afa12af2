#pragma once
// What the real-time runtimes share about the link: counters of every
// datagram by fate, the sender-side impairment (the paper delayed each
// message on sending; splitloop uses the co-simulation's channel model), and
// the transport both the RC and the MC send and receive through.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "splitloop/link/receive_counters.hpp"
#include "splitloop/net/auth.hpp"
#include "splitloop/net/channel.hpp"
#include "splitloop/net/udp.hpp"
#include "splitloop/net/wire.hpp"
#include "splitloop/rt/periodic.hpp"

namespace splitloop::runtime {

/// Sends datagrams, through the channel model when it impairs anything (an
/// outage window counts from the Sender's creation, about the run's start): a
/// fixed ring carries them from the real-time thread (which never blocks) to
/// a sender thread that releases each at its due time (within ~50 us).
class Sender {
 public:
  /// `mirror` (tests, "tap"): every datagram actually sent is also sent there.
  Sender(net::UdpSocket& socket, const net::ChannelSpec& spec, std::uint64_t seed,
         net::Endpoint mirror = {});
  ~Sender();
  Sender(const Sender&) = delete;
  Sender& operator=(const Sender&) = delete;

  /// From the real-time thread. Direct when unimpaired; otherwise lost or
  /// queued by the channel's fate for a message sent now.
  void send(std::span<const std::uint8_t> bytes, const net::Endpoint& to, TimeNs now) noexcept;

  std::uint64_t sent() const noexcept { return sent_.load(std::memory_order_relaxed); }
  std::uint64_t injected_losses() const noexcept { return lost_; }
  std::uint64_t overflows() const noexcept { return overflow_; }
  std::uint64_t send_failures() const noexcept { return failed_.load(std::memory_order_relaxed); }
  bool impaired() const noexcept { return impaired_; }

  /// Runs the sender thread at SCHED_FIFO `priority` (the loop calls this
  /// once its own real-time settings are in place: a delayed datagram
  /// released late is extra delay the scenario did not ask for). False where
  /// not permitted or when there is no sender thread.
  bool set_fifo_priority(int priority) noexcept;
  /// The sender thread's SCHED_FIFO priority; 0 when it has another policy
  /// or there is no thread.
  int fifo_priority() const noexcept;

 private:
  struct Slot {
    TimeNs due;
    std::size_t len;
    net::Endpoint to;
    std::array<std::uint8_t, net::kMaxDatagram> bytes;
  };
  void put(std::span<const std::uint8_t> bytes, const net::Endpoint& to) noexcept;
  void run() noexcept;

  net::UdpSocket& socket_;
  net::ChannelModel channel_;
  TimeNs created_;  // outage windows count from here
  net::Endpoint mirror_;
  bool impaired_;
  // single-producer single-consumer ring
  static constexpr std::size_t kRing = 4096;
  std::vector<Slot> ring_;
  std::atomic<std::size_t> head_{0}, tail_{0};
  std::vector<Slot> pending_;  // the sender thread's own
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::atomic<std::uint64_t> sent_{0}, failed_{0};
  std::uint64_t lost_ = 0, overflow_ = 0;
};

/// One UDP socket and what sends through it: batched direct sends, one
/// Sender per robot for impaired links, a mirror for tests, and the batched
/// receive with the header decoded and routed by robot id. The RC and the MC
/// runtimes both run on it.
class Transport {
 public:
  /// Binds (port 0: any free one). `mirror` (tests): every datagram sent is
  /// copied there. `share_port`: SO_REUSEPORT, for the shards of one MC.
  Transport(const std::string& bind, net::Endpoint mirror = {}, bool share_port = false);
  /// The socket (to steer a shared port's datagrams: UdpSocket::steer_by_robot_id).
  net::UdpSocket& socket() noexcept { return socket_; }
  Transport(const Transport&) = delete;
  Transport& operator=(const Transport&) = delete;

  net::Endpoint local() const { return socket_.local(); }
  int fd() const noexcept { return socket_.fd(); }

  /// A sender for one robot's datagrams, impaired as `spec` says (kept here).
  Sender& add_sender(const net::ChannelSpec& spec, std::uint64_t seed);
  /// Sends `bytes` to `to` now (batched; flush() sends) or through the
  /// sender's impairment. Real time: never blocks, never allocates.
  void send(Sender& sender, std::span<const std::uint8_t> bytes, const net::Endpoint& to,
            TimeNs now) noexcept;
  /// Sends what is batched.
  void flush() noexcept;
  /// Datagrams the kernel did not take from a batch.
  std::uint64_t batch_failures() const noexcept { return batch_failures_; }

  /// Once the loop runs SCHED_FIFO at `loop_priority`: every impairment
  /// thread one priority below it (a starved sender adds delay the scenario
  /// never asked for); a warning in `report` for each that cannot be raised.
  void raise_senders(int loop_priority, rt::RtReport& report);

  /// Receives every waiting datagram. Each is refused into `unrouted` when it
  /// is truncated, its header does not decode (other than a version
  /// mismatch) or `route(robot_id)` finds no robot (-1); otherwise
  /// `handle(index, datagram, header, header_error, source, arrival)` gets it
  /// (header_error is kNone or kBadVersion).
  template <typename Route, typename Handle>
  void drain(link::ReceiveCounters& unrouted, Route&& route, Handle&& handle) noexcept {
    for (int got; (got = socket_.receive_batch(*rbatch_)) > 0;) {
      for (int i = 0; i < got; ++i) {
        if (rbatch_->truncated(i)) {
          ++unrouted.truncated;
          continue;
        }
        const std::span<const std::uint8_t> d = rbatch_->datagram(i);
        net::Header h;
        const net::WireError e = net::decode_header(d, h);
        const bool routable = e == net::WireError::kNone || e == net::WireError::kBadVersion;
        const int index = routable ? route(h.robot_id) : -1;
        if (index < 0) {
          if (e == net::WireError::kNone)
            ++unrouted.unknown_robot;
          else
            ++unrouted.refused[static_cast<std::size_t>(e)];
          continue;
        }
        handle(index, d, h, e, rbatch_->source(i), rbatch_->arrival(i));
      }
      if (got < net::RecvBatch::kCapacity) break;
    }
  }

 private:
  net::UdpSocket socket_;
  net::Endpoint mirror_;
  std::vector<std::unique_ptr<Sender>> senders_;
  std::unique_ptr<net::RecvBatch> rbatch_;
  net::SendBatch sbatch_;
  std::uint64_t batch_failures_ = 0;
};

}  // namespace splitloop::runtime
