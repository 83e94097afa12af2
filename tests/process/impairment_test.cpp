// The real runtimes' injected impairment (runtime::Sender) measured as the
// co-simulation's generators are (tests/net/netem_test.cpp), over a real UDP
// socket on 127.0.0.1: the Sender draws from the same channel model with the
// same seed, so each datagram's fate is known; the losses and the longest
// burst of them are the model's exactly, no datagram arrives before its
// fate's delay, and the delays measured at the receiver have the model's
// p50 / p99 / p99.9 within what releasing and receiving add (the scheduler's
// wake-ups; statistics with tolerance, the datagrams a VM stall delayed
// counted apart).
// In the process tier: it times real sockets, serially.

#include <poll.h>

#include <algorithm>
#include <cstring>
#include <thread>
#include <vector>

#include "splitloop/net/channel.hpp"
#include "splitloop/rt/periodic.hpp"
#include "splitloop/runtime/transport.hpp"
#include "support/test_support.hpp"

namespace splitloop {
namespace {

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

std::size_t longest_run(const std::vector<bool>& lost) {
  std::size_t best = 0, run = 0;
  for (bool l : lost) best = std::max(best, run = l ? run + 1 : 0);
  return best;
}

TEST(RealImpairment, DelaysAndLossesAreTheChannelModels) {
  net::ChannelSpec spec;
  spec.base_latency_ms = 0;
  spec.netem = true;
  spec.delay_ms = 20;
  spec.jitter_ms = 5;
  spec.correlation = 0.25;
  spec.distribution = net::DelayDistribution::kNormal;
  spec.table = net::load_delay_table(spec.distribution);
  spec.loss = 0.01;
  spec.burst = {true, 0.01, 0.2, 0.0, 1.0};  // bursts of 5 datagrams on average
  constexpr std::uint64_t kSeed = 7;
  constexpr int kCount = 10000;
  constexpr TimeNs kSpacing = 300'000;  // 0.3 ms apart: 3 s

  // the fates the Sender will draw
  net::ChannelModel model(spec, kSeed);
  std::vector<bool> lost(kCount);
  std::vector<double> due_ms;  // of the delivered, in order
  for (int k = 0; k < kCount; ++k) {
    const net::ChannelModel::Fate f = model.next();
    lost[static_cast<std::size_t>(k)] = f.lost;
    if (!f.lost) due_ms.push_back(static_cast<double>(f.delay) * 1e-6);
  }

  net::UdpSocket tx = net::UdpSocket::bind("127.0.0.1:0");
  net::UdpSocket rx = net::UdpSocket::bind("127.0.0.1:0");
  std::vector<TimeNs> sent_at(kCount, 0), arrived(kCount, -1);
  std::atomic<bool> done{false};
  std::thread receiver([&] {
    std::array<std::uint8_t, 16> buf{};
    net::Endpoint from;
    pollfd pfd{rx.fd(), POLLIN, 0};
    while (!done.load()) {
      if (::poll(&pfd, 1, 20) <= 0) continue;
      const TimeNs now = rt::now();
      while (rx.receive(buf, from) > 0) {
        std::uint32_t k = 0;
        std::memcpy(&k, buf.data(), sizeof k);
        if (k < static_cast<std::uint32_t>(kCount)) arrived[k] = now;
      }
    }
  });
  {
    runtime::Sender sender(tx, spec, kSeed);
    ASSERT_TRUE(sender.impaired());
    const TimeNs t0 = rt::now() + 10 * kNsPerMs;
    for (int k = 0; k < kCount; ++k) {
      const TimeNs at = t0 + k * kSpacing;
      while (rt::now() < at) std::this_thread::sleep_for(std::chrono::microseconds(50));
      std::array<std::uint8_t, 16> d{};
      const auto u = static_cast<std::uint32_t>(k);
      std::memcpy(d.data(), &u, sizeof u);
      sent_at[static_cast<std::size_t>(k)] = rt::now();
      sender.send(d, rx.local(), sent_at[static_cast<std::size_t>(k)]);
    }
    // every delivered one in (the last ones' delays, and any stall), at most 2 s
    const auto expected = static_cast<std::size_t>(std::count(lost.begin(), lost.end(), false));
    for (int w = 0; w < 2000; ++w) {
      std::size_t in = 0;
      for (const TimeNs a : arrived) in += a >= 0;
      if (in >= expected) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    EXPECT_EQ(sender.injected_losses(),
              static_cast<std::uint64_t>(std::count(lost.begin(), lost.end(), true)));
    EXPECT_EQ(sender.overflows(), 0u);
  }
  done = true;
  receiver.join();

  // the losses: exactly the model's, the longest burst too
  std::vector<bool> missing(kCount);
  std::vector<double> measured;  // delivered: arrival - send [ms]
  std::size_t early = 0;
  for (std::size_t k = 0; k < static_cast<std::size_t>(kCount); ++k) {
    missing[k] = arrived[k] < 0;
    if (!missing[k]) measured.push_back(static_cast<double>(arrived[k] - sent_at[k]) * 1e-6);
  }
  EXPECT_EQ(missing, lost);
  EXPECT_EQ(longest_run(missing), longest_run(lost));
  // never early: each arrives no sooner than its own delay
  for (std::size_t k = 0, d = 0; k < static_cast<std::size_t>(kCount); ++k) {
    if (lost[k]) continue;
    if (!missing[k] && static_cast<double>(arrived[k] - sent_at[k]) * 1e-6 < due_ms[d] - 1e-3)
      ++early;
    ++d;
  }
  EXPECT_EQ(early, 0u);
  ASSERT_EQ(measured.size(), due_ms.size());
  // the distribution: what the release and the receiver's wake-up add is
  // small beside 5 ms of jitter. A stall of the machine delays the datagrams
  // due while it lasts: those more than 3 ms late are a stall's, left out of
  // the comparison and counted (how many is the machine's: half at least
  // must be judged, or the run says nothing)
  std::vector<double> on_time, model_on_time;
  for (std::size_t d = 0; d < measured.size(); ++d)
    if (measured[d] - due_ms[d] <= 3.0) {
      on_time.push_back(measured[d]);
      model_on_time.push_back(due_ms[d]);
    }
  const std::size_t stalled = measured.size() - on_time.size();
  std::cout << "[ measured ] " << stalled << " of " << measured.size()
            << " datagrams more than 3 ms late (a stall's)\n";
  EXPECT_GE(2 * on_time.size(), measured.size()) << "the machine stalled through most of the run";
  for (const auto& [p, slack_ms] : {std::pair{0.5, 1.0}, {0.99, 2.0}, {0.999, 2.5}}) {
    const double want = percentile(model_on_time, p), got = percentile(on_time, p);
    std::cout << "[ measured ] p" << p * 100 << ": " << got << " ms at the receiver, the model's "
              << want << " ms (all: " << percentile(measured, p) << " and " << percentile(due_ms, p)
              << ")\n";
    EXPECT_GE(got, want - 1e-3);
    EXPECT_LE(got, want + slack_ms);
  }
}

}  // namespace
}  // namespace splitloop
