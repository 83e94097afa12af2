// The channel model: delays within [base, base + T_max], the loss rate,
// Gilbert-Elliott bursts, determinism for a seed; and newest-wins receiving
// under reordering and bursts.

#include "splitloop/net/channel.hpp"

#include "splitloop/core/error.hpp"
#include "splitloop/net/messages.hpp"
#include "support/test_support.hpp"

namespace splitloop::net {
namespace {

TEST(Channel, UniformDelayWithinBounds) {
  ChannelSpec s;
  s.base_latency_ms = 0.2;
  s.t_max_ms = 30;
  ChannelModel ch(s, 1);
  double lo = 1e9, hi = 0, sum = 0;
  const int N = 100000;
  for (int i = 0; i < N; ++i) {
    const auto f = ch.next();
    ASSERT_FALSE(f.lost);
    const double ms = static_cast<double>(f.delay) * 1e-6;
    lo = std::min(lo, ms);
    hi = std::max(hi, ms);
    sum += ms;
  }
  EXPECT_GE(lo, 0.2);
  EXPECT_LE(hi, 30.2);
  EXPECT_LT(lo, 0.3);
  EXPECT_GT(hi, 30.1);
  EXPECT_NEAR(sum / N, 15.2, 0.2);
}

TEST(Channel, ConstantDelay) {
  ChannelSpec s;
  s.base_latency_ms = 0;
  s.t_max_ms = 12;
  s.distribution = DelayDistribution::kConstant;
  ChannelModel ch(s, 1);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(ch.next().delay, 12 * kNsPerMs);
}

TEST(Channel, LossRateAndDeterminism) {
  ChannelSpec s;
  s.loss = 0.2;
  s.t_max_ms = 5;
  ChannelModel a(s, 42), b(s, 42), c(s, 43);
  int lost = 0, differ = 0;
  for (int i = 0; i < 50000; ++i) {
    const auto fa = a.next(), fb = b.next(), fc = c.next();
    ASSERT_EQ(fa.lost, fb.lost);
    ASSERT_EQ(fa.delay, fb.delay);
    differ += fa.delay != fc.delay;
    lost += fa.lost;
  }
  EXPECT_NEAR(lost / 50000.0, 0.2, 0.01);
  EXPECT_GT(differ, 40000);
}

TEST(Channel, GilbertElliottLosesInBursts) {
  ChannelSpec s;
  s.burst = {true, 0.01, 0.2, 0.0, 1.0};  // bad state: everything lost, mean stay 5 messages
  ChannelModel ch(s, 3);
  int lost = 0, bursts = 0, longest = 0, run = 0;
  const int N = 200000;
  for (int i = 0; i < N; ++i) {
    if (ch.next().lost) {
      ++lost;
      if (run++ == 0) ++bursts;
      longest = std::max(longest, run);
    } else {
      run = 0;
    }
  }
  // stationary share of the bad state: p_gb / (p_gb + p_bg) = 0.01 / 0.21
  EXPECT_NEAR(static_cast<double>(lost) / N, 0.01 / 0.21, 0.01);
  EXPECT_NEAR(static_cast<double>(lost) / bursts, 5.0, 0.6);  // mean burst length 1 / p_bg
  EXPECT_GT(longest, 15);
}

TEST(Channel, RefusesBadSpecs) {
  ChannelSpec s;
  s.loss = 1.5;
  EXPECT_THROW(ChannelModel(s, 1), Error);
  s = {};
  s.t_max_ms = -1;
  EXPECT_THROW(validate(s, "network"), Error);
}

TEST(NewestWins, KeepsTheHighestSequenceUnderReordering) {
  Latest<Sample> slot;
  EXPECT_FALSE(slot.has());
  Rng rng(test::test_seed());
  std::vector<std::uint64_t> order(200);
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i + 1;
  // reorder with bursts: shuffle within windows of 20, as a 20 ms jitter would
  for (std::size_t w = 0; w < order.size(); w += 20)
    for (std::size_t i = w + 19; i > w; --i)
      std::swap(order[i], order[w + rng.next() % (i - w + 1)]);
  std::uint64_t newest = 0, fresh = 0, stale = 0;
  for (std::uint64_t seq : order) {
    Sample s;
    s.seq = seq;
    const bool took = slot.offer(s);
    EXPECT_EQ(took, seq > newest);
    if (seq > newest) {
      newest = seq;
      ++fresh;
    } else {
      ++stale;
    }
    EXPECT_EQ(slot.get().seq, newest);
  }
  EXPECT_EQ(slot.fresh(), fresh);
  EXPECT_EQ(slot.stale(), stale);
  EXPECT_GT(stale, 0u);
  Sample dup;
  dup.seq = newest;  // a duplicate of the newest is stale too
  EXPECT_FALSE(slot.offer(dup));
}

}  // namespace
}  // namespace splitloop::net
