#pragma once
// UDP over IPv4 or IPv6, non-blocking, with batched receive and send
// (recvmmsg / sendmmsg) into buffers allocated once. Nothing here blocks or
// allocates after construction; setup errors throw splitloop::Error.

#include <netinet/in.h>
#include <sys/socket.h>

#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "splitloop/core/time.hpp"
#include "splitloop/net/wire.hpp"

struct mmsghdr;

namespace splitloop::net {

/// A socket address.
struct Endpoint {
  sockaddr_storage addr{};
  socklen_t len = 0;
  bool valid() const noexcept { return len > 0; }
  std::string text() const;  // "127.0.0.1:47000", "[::1]:47000"
  bool operator==(const Endpoint& o) const noexcept;
  /// The address as bytes (family, port, address: 7 for IPv4, 19 for IPv6;
  /// 0 if neither): what identifies a peer for cookies and rate limits.
  static constexpr std::size_t kMaxBytes = 19;
  std::size_t bytes(std::span<std::uint8_t, kMaxBytes> out) const noexcept;
};

/// Resolves "host:port" ("127.0.0.1:47000", "[::1]:47000", "localhost:0").
/// A host of digits and dots must be an IPv4 address (four numbers 0..255,
/// no leading zeros): it is never looked up as a name. With `names` false
/// only numeric addresses are taken (nothing asks a name server: a loader
/// that must answer at once). Throws splitloop::Error naming the text and
/// what was expected.
Endpoint resolve(const std::string& host_port, bool names = true);

/// Datagrams received in one call, with their sources.
class RecvBatch {
 public:
  static constexpr int kCapacity = 64;
  RecvBatch();
  ~RecvBatch();
  RecvBatch(const RecvBatch&) = delete;
  RecvBatch& operator=(const RecvBatch&) = delete;
  int size() const noexcept { return count_; }
  std::span<const std::uint8_t> datagram(int i) const noexcept;
  const Endpoint& source(int i) const noexcept { return sources_[static_cast<std::size_t>(i)]; }
  bool truncated(int i) const noexcept { return truncated_[static_cast<std::size_t>(i)]; }
  /// Kernel arrival time (CLOCK_REALTIME [ns]) if timestamps are enabled, else 0.
  TimeNs arrival(int i) const noexcept { return arrivals_[static_cast<std::size_t>(i)]; }

 private:
  friend class UdpSocket;
  std::array<std::array<std::uint8_t, kMaxDatagram + 1>, kCapacity> bufs_{};
  std::array<Endpoint, kCapacity> sources_{};
  std::array<std::size_t, kCapacity> lengths_{};
  std::array<bool, kCapacity> truncated_{};
  std::array<TimeNs, kCapacity> arrivals_{};
  std::array<std::array<char, 64>, kCapacity> controls_{};
  mmsghdr* msgs_;
  void* iov_;
  int count_ = 0;
};

/// Datagrams to send in one call.
class SendBatch {
 public:
  static constexpr int kCapacity = 64;
  SendBatch();
  ~SendBatch();
  SendBatch(const SendBatch&) = delete;
  SendBatch& operator=(const SendBatch&) = delete;
  /// A buffer for the next datagram, or an empty span if the batch is full.
  std::span<std::uint8_t> next() noexcept;
  /// Commits the last next() buffer with `size` bytes to `to`.
  void commit(std::size_t size, const Endpoint& to) noexcept;
  int size() const noexcept { return count_; }
  void clear() noexcept { count_ = 0; }

 private:
  friend class UdpSocket;
  std::array<std::array<std::uint8_t, kMaxDatagram>, kCapacity> bufs_{};
  std::array<Endpoint, kCapacity> dests_{};
  std::array<std::size_t, kCapacity> lengths_{};
  mmsghdr* msgs_;
  void* iov_;
  int count_ = 0;
};

class UdpSocket {
 public:
  UdpSocket() = default;
  /// Binds a non-blocking socket to "host:port" (port 0: any free port).
  /// With `reuse_port`, several sockets of this process share the address
  /// (SO_REUSEPORT): the shards of one MC.
  static UdpSocket bind(const std::string& host_port, bool reuse_port = false);
  /// For sockets sharing a port: the kernel hands each datagram to socket
  /// number (robot id % shards) of the group, in the order they were bound,
  /// by a classic BPF program reading the robot id at its header offset (8,
  /// u32 little-endian); a datagram too short to hold one goes to socket 0.
  /// Throws splitloop::Error if the kernel refuses the program.
  void steer_by_robot_id(std::uint32_t shards);
  ~UdpSocket();
  UdpSocket(UdpSocket&& o) noexcept;
  UdpSocket& operator=(UdpSocket&& o) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  int fd() const noexcept { return fd_; }
  Endpoint local() const;

  /// Sends one datagram; false if the kernel would block or refused it.
  bool send_to(std::span<const std::uint8_t> data, const Endpoint& to) noexcept;
  /// Receives one datagram into buf; returns its size, or -1 if none is
  /// waiting. A datagram longer than buf is reported as buf.size() + 1.
  long receive(std::span<std::uint8_t> buf, Endpoint& from) noexcept;
  /// The same, with the kernel's arrival time (CLOCK_REALTIME [ns]; 0 if
  /// timestamps were not enabled with enable_timestamps()).
  long receive(std::span<std::uint8_t> buf, Endpoint& from, TimeNs& arrival) noexcept;
  /// Asks the kernel to timestamp arriving datagrams (SO_TIMESTAMPNS).
  void enable_timestamps();
  /// Receives up to RecvBatch::kCapacity waiting datagrams; returns the count.
  int receive_batch(RecvBatch& batch) noexcept;
  /// Sends the batch; returns how many went out. Clears the batch.
  int send_batch(SendBatch& batch) noexcept;

 private:
  int fd_ = -1;
};

}  // namespace splitloop::net
