#include "splitloop/runtime/transport.hpp"

#include <algorithm>

#include <pthread.h>
#include <sched.h>

#include <ctime>

#include "splitloop/core/error.hpp"
#include "splitloop/rt/periodic.hpp"

namespace splitloop::runtime {

Sender::Sender(net::UdpSocket& socket, const net::ChannelSpec& spec, std::uint64_t seed,
               net::Endpoint mirror)
    : socket_(socket), channel_(spec, seed), created_(rt::now()), mirror_(mirror) {
  impaired_ = net::impairs(spec);
  if (impaired_) {
    ring_.resize(kRing);
    pending_.reserve(kRing);
    thread_ = std::thread([this] { run(); });
  }
}

Sender::~Sender() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

bool Sender::set_fifo_priority(int priority) noexcept {
  if (!thread_.joinable()) return false;
  sched_param sp{};
  sp.sched_priority = priority;
  return ::pthread_setschedparam(thread_.native_handle(), SCHED_FIFO, &sp) == 0;
}

int Sender::fifo_priority() const noexcept {
  if (!thread_.joinable()) return 0;
  int policy = 0;
  sched_param sp{};
  if (::pthread_getschedparam(const_cast<std::thread&>(thread_).native_handle(), &policy, &sp) != 0)
    return 0;
  return policy == SCHED_FIFO ? sp.sched_priority : 0;
}

void Sender::put(std::span<const std::uint8_t> bytes, const net::Endpoint& to) noexcept {
  if (socket_.send_to(bytes, to))
    sent_.fetch_add(1, std::memory_order_relaxed);
  else
    failed_.fetch_add(1, std::memory_order_relaxed);
  if (mirror_.valid()) socket_.send_to(bytes, mirror_);
}

void Sender::send(std::span<const std::uint8_t> bytes, const net::Endpoint& to,
                  TimeNs now) noexcept {
  if (!impaired_) {
    put(bytes, to);
    return;
  }
  const net::ChannelModel::Fate f = channel_.next(now - created_);
  if (f.lost) {
    ++lost_;
    return;
  }
  const std::size_t head = head_.load(std::memory_order_relaxed);
  if (head - tail_.load(std::memory_order_acquire) >= kRing || bytes.size() > net::kMaxDatagram) {
    ++overflow_;
    return;
  }
  Slot& s = ring_[head % kRing];
  s.due = now + f.delay;
  s.len = bytes.size();
  s.to = to;
  std::copy(bytes.begin(), bytes.end(), s.bytes.begin());
  head_.store(head + 1, std::memory_order_release);
}

void Sender::run() noexcept {
  while (true) {
    const bool stopping = stop_.load();
    std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t head = head_.load(std::memory_order_acquire);
    // pending_ stays sorted by due time, equal ones in the order sent
    // (inserting within the reserved capacity allocates nothing)
    for (; tail != head && pending_.size() < pending_.capacity(); ++tail) {
      const Slot& slot = ring_[tail % kRing];
      const auto at = std::upper_bound(pending_.begin(), pending_.end(), slot.due,
                                       [](TimeNs due, const Slot& x) { return due < x.due; });
      pending_.insert(at, slot);
    }
    tail_.store(tail, std::memory_order_release);
    const TimeNs now = rt::now();
    std::size_t released = 0;
    while (released < pending_.size() && (pending_[released].due <= now || stopping)) {
      put({pending_[released].bytes.data(), pending_[released].len}, pending_[released].to);
      ++released;
    }
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(released));
    if (stopping) break;
    rt::sleep_until(rt::now() + 50 * kNsPerUs);
  }
}

// ---------------------------------------------------------------- transport

Transport::Transport(const std::string& bind, net::Endpoint mirror, bool share_port)
    : socket_(net::UdpSocket::bind(bind, share_port)),
      mirror_(mirror),
      rbatch_(std::make_unique<net::RecvBatch>()) {
  socket_.enable_timestamps();
}

Sender& Transport::add_sender(const net::ChannelSpec& spec, std::uint64_t seed) {
  senders_.push_back(std::make_unique<Sender>(socket_, spec, seed, mirror_));
  return *senders_.back();
}

void Transport::send(Sender& sender, std::span<const std::uint8_t> bytes, const net::Endpoint& to,
                     TimeNs now) noexcept {
  if (bytes.empty()) return;
  if (sender.impaired()) {
    sender.send(bytes, to, now);
    return;
  }
  std::span<std::uint8_t> slot = sbatch_.next();
  if (slot.empty()) {  // batch full: send what we have first
    flush();
    slot = sbatch_.next();
  }
  std::copy(bytes.begin(), bytes.end(), slot.begin());
  sbatch_.commit(bytes.size(), to);
  if (mirror_.valid()) socket_.send_to(bytes, mirror_);
}

void Transport::flush() noexcept {
  const int queued = sbatch_.size();
  if (queued == 0) return;
  batch_failures_ += static_cast<std::uint64_t>(queued - socket_.send_batch(sbatch_));
}

void Transport::raise_senders(int loop_priority, rt::RtReport& report) {
  if (!report.fifo) return;
  for (std::size_t i = 0; i < senders_.size(); ++i)
    if (senders_[i]->impaired() && !senders_[i]->set_fifo_priority(std::max(1, loop_priority - 1)))
      report.warnings.push_back(cat("impairment thread ", i, " stays off SCHED_FIFO"));
}

}  // namespace splitloop::runtime
