#include "splitloop/net/udp.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <linux/filter.h>
#include <netdb.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "splitloop/core/error.hpp"

namespace splitloop::net {

std::string Endpoint::text() const {
  char host[INET6_ADDRSTRLEN] = "?";
  int port = 0;
  if (addr.ss_family == AF_INET) {
    const auto* a = reinterpret_cast<const sockaddr_in*>(&addr);
    ::inet_ntop(AF_INET, &a->sin_addr, host, sizeof host);
    port = ntohs(a->sin_port);
    return cat(host, ":", port);
  }
  if (addr.ss_family == AF_INET6) {
    const auto* a = reinterpret_cast<const sockaddr_in6*>(&addr);
    ::inet_ntop(AF_INET6, &a->sin6_addr, host, sizeof host);
    port = ntohs(a->sin6_port);
    return cat("[", host, "]:", port);
  }
  return "(none)";
}

bool Endpoint::operator==(const Endpoint& o) const noexcept {
  if (addr.ss_family != o.addr.ss_family) return false;
  if (addr.ss_family == AF_INET) {
    const auto* a = reinterpret_cast<const sockaddr_in*>(&addr);
    const auto* b = reinterpret_cast<const sockaddr_in*>(&o.addr);
    return a->sin_port == b->sin_port && a->sin_addr.s_addr == b->sin_addr.s_addr;
  }
  if (addr.ss_family == AF_INET6) {
    const auto* a = reinterpret_cast<const sockaddr_in6*>(&addr);
    const auto* b = reinterpret_cast<const sockaddr_in6*>(&o.addr);
    return a->sin6_port == b->sin6_port && std::memcmp(&a->sin6_addr, &b->sin6_addr, 16) == 0;
  }
  return false;
}

std::size_t Endpoint::bytes(std::span<std::uint8_t, kMaxBytes> out) const noexcept {
  if (addr.ss_family == AF_INET) {
    const auto* a = reinterpret_cast<const sockaddr_in*>(&addr);
    out[0] = 4;
    std::memcpy(&out[1], &a->sin_port, 2);
    std::memcpy(&out[3], &a->sin_addr, 4);
    return 7;
  }
  if (addr.ss_family == AF_INET6) {
    const auto* a = reinterpret_cast<const sockaddr_in6*>(&addr);
    out[0] = 6;
    std::memcpy(&out[1], &a->sin6_port, 2);
    std::memcpy(&out[3], &a->sin6_addr, 16);
    return 19;
  }
  return 0;
}

Endpoint resolve(const std::string& text, bool names) {
  std::string host, port;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':')
      throw Error(expected_found("address", "[ipv6]:port", cat("'", text, "'")));
    host = text.substr(1, close - 1);
    port = text.substr(close + 2);
  } else {
    const auto colon = text.rfind(':');
    if (colon == std::string::npos || text.find(':') != colon)
      throw Error(expected_found("address", "host:port or [ipv6]:port", cat("'", text, "'")));
    host = text.substr(0, colon);
    port = text.substr(colon + 1);
  }
  if (port.empty() || port.find_first_not_of("0123456789") != std::string::npos ||
      port.size() > 5 || std::stoul(port) > 65535)
    throw Error(
        expected_found(cat("address '", text, "' port"), "a number 0..65535", cat("'", port, "'")));
  // digits and dots are an IPv4 address or nothing: never a name to look up
  const bool dotted = !host.empty() && host.find_first_not_of("0123456789.") == std::string::npos;
  in_addr v4{};
  if (dotted && ::inet_pton(AF_INET, host.c_str(), &v4) != 1)
    throw Error(
        expected_found(cat("address '", text, "' host"),
                       "an IPv4 address (four numbers 0..255, no leading zeros) or a host name",
                       cat("'", host, "'")));
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_flags = AI_NUMERICSERV | (names ? 0 : AI_NUMERICHOST);
  addrinfo* res = nullptr;
  const int rc = ::getaddrinfo(host.empty() ? nullptr : host.c_str(), port.c_str(), &hints, &res);
  if (rc != 0 || res == nullptr)
    throw Error(names ? cat("cannot resolve '", text, "': ", ::gai_strerror(rc))
                      : expected_found(cat("address '", text, "' host"),
                                       "a numeric address (host names are not looked up here)",
                                       cat("'", host, "'")));
  Endpoint e;
  std::memcpy(&e.addr, res->ai_addr, res->ai_addrlen);
  e.len = static_cast<socklen_t>(res->ai_addrlen);
  ::freeaddrinfo(res);
  return e;
}

// ---------------------------------------------------------------- batches

RecvBatch::RecvBatch() : msgs_(new mmsghdr[kCapacity]), iov_(new iovec[kCapacity]) {
  auto* iov = static_cast<iovec*>(iov_);
  for (int i = 0; i < kCapacity; ++i) {
    const auto k = static_cast<std::size_t>(i);
    iov[i] = {bufs_[k].data(), bufs_[k].size()};
    std::memset(&msgs_[i], 0, sizeof(mmsghdr));
    msgs_[i].msg_hdr.msg_iov = &iov[i];
    msgs_[i].msg_hdr.msg_iovlen = 1;
    msgs_[i].msg_hdr.msg_name = &sources_[k].addr;
    msgs_[i].msg_hdr.msg_namelen = sizeof(sockaddr_storage);
    msgs_[i].msg_hdr.msg_control = controls_[k].data();
    msgs_[i].msg_hdr.msg_controllen = controls_[k].size();
  }
}

namespace {

/// The SO_TIMESTAMPNS arrival time in a received message's control data, or 0.
TimeNs arrival_time(msghdr& h) noexcept {
  for (cmsghdr* c = CMSG_FIRSTHDR(&h); c != nullptr; c = CMSG_NXTHDR(&h, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec ts;
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      return static_cast<TimeNs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
    }
  }
  return 0;
}

}  // namespace
RecvBatch::~RecvBatch() {
  delete[] msgs_;
  delete[] static_cast<iovec*>(iov_);
}
std::span<const std::uint8_t> RecvBatch::datagram(int i) const noexcept {
  const auto k = static_cast<std::size_t>(i);
  return {bufs_[k].data(), lengths_[k]};
}

SendBatch::SendBatch() : msgs_(new mmsghdr[kCapacity]), iov_(new iovec[kCapacity]) {}
SendBatch::~SendBatch() {
  delete[] msgs_;
  delete[] static_cast<iovec*>(iov_);
}
std::span<std::uint8_t> SendBatch::next() noexcept {
  if (count_ >= kCapacity) return {};
  return bufs_[static_cast<std::size_t>(count_)];
}
void SendBatch::commit(std::size_t size, const Endpoint& to) noexcept {
  if (count_ >= kCapacity || size == 0) return;
  const auto k = static_cast<std::size_t>(count_);
  lengths_[k] = size;
  dests_[k] = to;
  ++count_;
}

// ---------------------------------------------------------------- socket

UdpSocket UdpSocket::bind(const std::string& host_port, bool reuse_port) {
  const Endpoint e = resolve(host_port);
  UdpSocket s;
  s.fd_ = ::socket(e.addr.ss_family, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (s.fd_ < 0)
    throw Error(cat("cannot open a UDP socket for '", host_port, "': ", std::strerror(errno)));
  const int buf = 4 << 20;
  ::setsockopt(s.fd_, SOL_SOCKET, SO_RCVBUF, &buf, sizeof buf);
  ::setsockopt(s.fd_, SOL_SOCKET, SO_SNDBUF, &buf, sizeof buf);
  const int yes = 1;
  if (reuse_port && ::setsockopt(s.fd_, SOL_SOCKET, SO_REUSEPORT, &yes, sizeof yes) != 0)
    throw Error(cat("cannot share UDP '", host_port, "' (SO_REUSEPORT): ", std::strerror(errno)));
  if (::bind(s.fd_, reinterpret_cast<const sockaddr*>(&e.addr), e.len) != 0)
    throw Error(cat("cannot bind UDP '", host_port, "': ", std::strerror(errno)));
  return s;
}

void UdpSocket::steer_by_robot_id(std::uint32_t shards) {
  if (shards == 0) throw Error("steer_by_robot_id: expected at least 1 shard, found 0");
  // the program sees the UDP payload from offset 0: A = robot id (LE) % shards
  sock_filter code[] = {
      BPF_STMT(BPF_LD | BPF_B | BPF_ABS, 11),
      BPF_STMT(BPF_ALU | BPF_LSH | BPF_K, 24),
      BPF_STMT(BPF_MISC | BPF_TAX, 0),
      BPF_STMT(BPF_LD | BPF_B | BPF_ABS, 10),
      BPF_STMT(BPF_ALU | BPF_LSH | BPF_K, 16),
      BPF_STMT(BPF_ALU | BPF_OR | BPF_X, 0),
      BPF_STMT(BPF_MISC | BPF_TAX, 0),
      BPF_STMT(BPF_LD | BPF_B | BPF_ABS, 9),
      BPF_STMT(BPF_ALU | BPF_LSH | BPF_K, 8),
      BPF_STMT(BPF_ALU | BPF_OR | BPF_X, 0),
      BPF_STMT(BPF_MISC | BPF_TAX, 0),
      BPF_STMT(BPF_LD | BPF_B | BPF_ABS, 8),
      BPF_STMT(BPF_ALU | BPF_OR | BPF_X, 0),
      BPF_STMT(BPF_ALU | BPF_MOD | BPF_K, shards),
      BPF_STMT(BPF_RET | BPF_A, 0),
  };
  sock_fprog prog{static_cast<unsigned short>(sizeof code / sizeof code[0]), code};
  if (::setsockopt(fd_, SOL_SOCKET, SO_ATTACH_REUSEPORT_CBPF, &prog, sizeof prog) != 0)
    throw Error(cat("cannot steer datagrams by robot id (SO_ATTACH_REUSEPORT_CBPF): ",
                    std::strerror(errno)));
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}
UdpSocket::UdpSocket(UdpSocket&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
UdpSocket& UdpSocket::operator=(UdpSocket&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

Endpoint UdpSocket::local() const {
  Endpoint e;
  e.len = sizeof(e.addr);
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&e.addr), &e.len) != 0)
    throw Error(cat("getsockname: ", std::strerror(errno)));
  return e;
}

bool UdpSocket::send_to(std::span<const std::uint8_t> data, const Endpoint& to) noexcept {
  const ssize_t n = ::sendto(fd_, data.data(), data.size(), MSG_DONTWAIT,
                             reinterpret_cast<const sockaddr*>(&to.addr), to.len);
  return n == static_cast<ssize_t>(data.size());
}

long UdpSocket::receive(std::span<std::uint8_t> buf, Endpoint& from) noexcept {
  from.len = sizeof(from.addr);
  const ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), MSG_DONTWAIT | MSG_TRUNC,
                               reinterpret_cast<sockaddr*>(&from.addr), &from.len);
  if (n < 0) return -1;
  return n > static_cast<ssize_t>(buf.size()) ? static_cast<long>(buf.size()) + 1
                                              : static_cast<long>(n);
}

long UdpSocket::receive(std::span<std::uint8_t> buf, Endpoint& from, TimeNs& arrival) noexcept {
  iovec iov{buf.data(), buf.size()};
  char control[64];
  msghdr h{};
  h.msg_name = &from.addr;
  h.msg_namelen = sizeof(from.addr);
  h.msg_iov = &iov;
  h.msg_iovlen = 1;
  h.msg_control = control;
  h.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &h, MSG_DONTWAIT | MSG_TRUNC);
  if (n < 0) return -1;
  from.len = h.msg_namelen;
  arrival = arrival_time(h);
  return n > static_cast<ssize_t>(buf.size()) ? static_cast<long>(buf.size()) + 1
                                              : static_cast<long>(n);
}

void UdpSocket::enable_timestamps() {
  const int on = 1;
  if (::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) != 0)
    throw Error(cat("SO_TIMESTAMPNS: ", std::strerror(errno)));
}

int UdpSocket::receive_batch(RecvBatch& b) noexcept {
  for (int i = 0; i < RecvBatch::kCapacity; ++i) {
    b.msgs_[i].msg_hdr.msg_namelen = sizeof(sockaddr_storage);
    b.msgs_[i].msg_hdr.msg_controllen = b.controls_[static_cast<std::size_t>(i)].size();
    b.msgs_[i].msg_hdr.msg_flags = 0;
  }
  const int n = ::recvmmsg(fd_, b.msgs_, RecvBatch::kCapacity, MSG_DONTWAIT, nullptr);
  b.count_ = n > 0 ? n : 0;
  for (int i = 0; i < b.count_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const std::size_t len = b.msgs_[i].msg_len;
    b.truncated_[k] = (b.msgs_[i].msg_hdr.msg_flags & MSG_TRUNC) != 0 || len > kMaxDatagram;
    b.lengths_[k] = std::min(len, kMaxDatagram);
    b.sources_[k].len = b.msgs_[i].msg_hdr.msg_namelen;
    b.arrivals_[k] = arrival_time(b.msgs_[i].msg_hdr);
  }
  return b.count_;
}

int UdpSocket::send_batch(SendBatch& b) noexcept {
  auto* iov = static_cast<iovec*>(b.iov_);
  for (int i = 0; i < b.count_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    iov[i] = {b.bufs_[k].data(), b.lengths_[k]};
    std::memset(&b.msgs_[i], 0, sizeof(mmsghdr));
    b.msgs_[i].msg_hdr.msg_iov = &iov[i];
    b.msgs_[i].msg_hdr.msg_iovlen = 1;
    b.msgs_[i].msg_hdr.msg_name = &b.dests_[k].addr;
    b.msgs_[i].msg_hdr.msg_namelen = b.dests_[k].len;
  }
  int sent = 0;
  while (sent < b.count_) {
    const int n =
        ::sendmmsg(fd_, b.msgs_ + sent, static_cast<unsigned>(b.count_ - sent), MSG_DONTWAIT);
    if (n <= 0) break;
    sent += n;
  }
  b.count_ = 0;
  return sent;
}

}  // namespace splitloop::net
