// The sender-side impairment of the real-time runtimes, over real sockets on
// 127.0.0.1: an unimpaired link sends at once and has no thread; an impaired
// one releases each datagram no earlier than its fate says and in due order,
// loses what the channel loses, and its thread can be raised to SCHED_FIFO
// (the runtimes do so, just below their loop, wherever they run real-time).

#include <pthread.h>
#include <sched.h>

#include <thread>
#include <vector>

#include "splitloop/rt/periodic.hpp"
#include "splitloop/runtime/transport.hpp"
#include "support/test_support.hpp"

namespace splitloop::node {
namespace {

struct Pair {
  net::UdpSocket tx = net::UdpSocket::bind("127.0.0.1:0");
  net::UdpSocket rx = net::UdpSocket::bind("127.0.0.1:0");
  net::Endpoint to = rx.local();

  /// Waits up to `seconds` for one datagram; returns its first byte and when
  /// it arrived (-1 if none did).
  std::pair<int, TimeNs> receive(double seconds) {
    std::array<std::uint8_t, 64> buf{};
    net::Endpoint from;
    const TimeNs until = rt::now() + from_seconds(seconds);
    while (rt::now() < until) {
      if (rx.receive(buf, from) > 0) return {buf[0], rt::now()};
      std::this_thread::sleep_for(std::chrono::microseconds(20));
    }
    return {-1, rt::now()};
  }
};

std::array<std::uint8_t, 8> datagram(std::uint8_t tag) { return {tag, 1, 2, 3, 4, 5, 6, 7}; }

TEST(Sender, UnimpairedSendsAtOnceWithoutAThread) {
  Pair p;
  net::ChannelSpec spec;  // 0.1 ms base latency: loopback's own
  runtime::Sender s(p.tx, spec, 1);
  EXPECT_FALSE(s.impaired());
  s.send(datagram(7), p.to, rt::now());
  EXPECT_EQ(s.sent(), 1u);  // synchronously
  EXPECT_EQ(p.receive(1.0).first, 7);
  EXPECT_FALSE(s.set_fifo_priority(10));
  EXPECT_EQ(s.fifo_priority(), 0);
}

TEST(Sender, ReleasesEachDatagramAtItsDueTimeInDueOrder) {
  Pair p;
  net::ChannelSpec spec;
  spec.base_latency_ms = 20.0;  // constant: every datagram due 20 ms after it is sent
  runtime::Sender s(p.tx, spec, 1);
  ASSERT_TRUE(s.impaired());
  const TimeNs t0 = rt::now();
  s.send(datagram(1), p.to, t0);
  s.send(datagram(2), p.to, t0 + 5 * kNsPerMs);  // as if sent 5 ms later
  // queued, not sent, while neither is due (asked before the clock, so that
  // a stall of this thread past the due time cannot make it fail)
  const std::uint64_t sent_early = s.sent();
  if (rt::now() < t0 + 20 * kNsPerMs) {
    EXPECT_EQ(sent_early, 0u);
  }
  const auto [first, t1] = p.receive(2.0);
  const auto [second, t2] = p.receive(2.0);
  EXPECT_EQ(first, 1);
  EXPECT_EQ(second, 2);
  // never before its due time (how soon after it is the scheduler's)
  EXPECT_GE(t1 - t0, 20 * kNsPerMs);
  EXPECT_GE(t2 - t0, 25 * kNsPerMs);
  // the sender thread counts a datagram after the kernel took it: the
  // receiver may be faster than that count
  for (int k = 0; k < 2000 && s.sent() < 2; ++k)
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  EXPECT_EQ(s.sent(), 2u);
}

TEST(Sender, DatagramsDueTogetherLeaveInTheOrderSent) {
  Pair p;
  net::ChannelSpec spec;
  spec.base_latency_ms = 20.0;
  runtime::Sender s(p.tx, spec, 1);
  // 100 datagrams: the odd ones as if sent 1 ms earlier than the even ones,
  // so due first; all held by the sender before any is due
  constexpr int kCount = 100;
  const TimeNs t0 = rt::now();
  for (int k = 0; k < kCount; ++k)
    s.send(datagram(static_cast<std::uint8_t>(k)), p.to, t0 + (k % 2 == 0 ? kNsPerMs : 0));
  const TimeNs took = rt::now() - t0;
  std::vector<int> order;
  for (int k = 0; k < kCount; ++k) order.push_back(p.receive(2.0).first);
  if (took > 15 * kNsPerMs)  // a stall while sending: some were due before the rest existed
    GTEST_SKIP() << "sending took " << took * 1e-6 << " ms, past the first due time";
  // every odd one (due at t0 + 20 ms), in the order sent, then every even one
  std::vector<int> want;
  for (int k = 1; k < kCount; k += 2) want.push_back(k);
  for (int k = 0; k < kCount; k += 2) want.push_back(k);
  EXPECT_EQ(order, want);
}

TEST(Sender, LosesWhatTheChannelLoses) {
  Pair p;
  net::ChannelSpec spec;
  spec.loss = 1.0;
  runtime::Sender s(p.tx, spec, 1);
  for (int i = 0; i < 100; ++i) s.send(datagram(1), p.to, rt::now());
  EXPECT_EQ(s.injected_losses(), 100u);
  EXPECT_EQ(p.receive(0.05).first, -1);
  EXPECT_EQ(s.sent(), 0u);
}

TEST(Sender, ThreadRunsAtTheGivenFifoPriority) {
  Pair p;
  net::ChannelSpec spec;
  spec.t_max_ms = 5.0;
  runtime::Sender s(p.tx, spec, 1);
  EXPECT_EQ(s.fifo_priority(), 0);  // inherits this normal-scheduler test thread's policy
  if (!s.set_fifo_priority(42)) GTEST_SKIP() << "SCHED_FIFO is not permitted on this machine";
  EXPECT_EQ(s.fifo_priority(), 42);
  s.send(datagram(9), p.to, rt::now());
  EXPECT_EQ(p.receive(2.0).first, 9);  // and still delivers
}

}  // namespace
}  // namespace splitloop::node
