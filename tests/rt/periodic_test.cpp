// The real-time primitives on their own: the latency histogram's buckets
// and percentiles, periodic tasks on absolute deadlines (wake-ups, overruns,
// skipped periods, the poll-driven start), and child processes.

#include "splitloop/rt/periodic.hpp"

#include <signal.h>

#include <chrono>
#include <thread>

#include "splitloop/rt/child_process.hpp"
#include "support/test_support.hpp"

namespace splitloop::rt {
namespace {

TEST(Histogram, PercentilesOfAKnownDistribution) {
  Histogram h;
  EXPECT_EQ(h.percentile(0.5), 0);                                               // empty
  for (int us = 1; us <= 1000; ++us) h.add(static_cast<TimeNs>(us) * 1000 - 1);  // 1 us buckets
  EXPECT_EQ(h.count(), 1000u);
  // the upper edge of the bucket holding the quantile, 1 us wide below 1 ms
  EXPECT_EQ(h.percentile(0.5), 500 * 1000);
  EXPECT_EQ(h.percentile(0.99), 990 * 1000);
  EXPECT_EQ(h.percentile(1.0), h.max());
  EXPECT_NEAR(h.mean_ns(), 500.5 * 1000 - 1, 1e-6);
}

TEST(Histogram, WiderBucketsAndTheOverflowUseTheMaximum) {
  Histogram h;
  h.add(5'432'100);                         // 5.4 ms: 10 us buckets
  EXPECT_EQ(h.percentile(0.5), 5'432'100);  // a bucket edge beyond the max reports the max
  Histogram g;
  for (int k = 0; k < 99; ++k) g.add(20'000'000);  // 20 ms: 100 us buckets
  g.add(3'000'000'000);                            // 3 s: beyond every bucket
  EXPECT_EQ(g.percentile(0.5), 20'100'000);
  EXPECT_EQ(g.percentile(1.0), 3'000'000'000);
  EXPECT_EQ(g.max(), 3'000'000'000);
  Histogram n;
  n.add(-5);  // a clock that stepped back counts as 0
  EXPECT_EQ(n.percentile(0.5), 0);
}

TEST(PeriodicTask, WakesOnAbsoluteDeadlinesAndSkipsThoseMissed) {
  // The kernel (and the other tests running beside this one) may stall the
  // thread by milliseconds at any point: what is checked holds whatever
  // stalls come on top of the one injected.
  const TimeNs period = 2 * kNsPerMs;
  PeriodicTask task(period);
  const TimeNs first = task.wait();
  EXPECT_GE(now(), first);
  task.done();
  const TimeNs second = task.wait();
  // the deadline, not the wake-up, advances: by whole periods (one, unless stalled)
  EXPECT_GE(second - first, period);
  EXPECT_EQ((second - first) % period, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(7));  // an overrun of ~3 periods
  task.done();
  const TimeNs third = task.wait();
  task.done();
  const CycleStats& s = task.stats();
  EXPECT_EQ(s.cycles, 3u);
  EXPECT_GE(s.overruns, 1u);  // the injected one, and any stall's
  // the phase is kept: the next deadline is a whole number of periods on
  EXPECT_EQ((third - first) % period, 0);
  EXPECT_GE(s.missed_periods, 2u);
  EXPECT_EQ(s.wakeup.count(), 3u);
}

TEST(PeriodicTask, StartsOnlyWhenDueForAPollingLoop) {
  PeriodicTask task(50 * kNsPerMs);
  EXPECT_FALSE(task.start_if_due(task.deadline() - 1));
  EXPECT_EQ(task.stats().wakeup.count(), 0u);
  EXPECT_TRUE(task.start_if_due(task.deadline() + 1000));
  task.done();
  EXPECT_EQ(task.stats().cycles, 1u);
  EXPECT_EQ(task.stats().wakeup.max(), 1000);
}

TEST(ChildProcess, ExitCodesSignalsAndOwnership) {
  ChildProcess ok({"/bin/sh", "-c", "exit 3"}, "/dev/null");
  EXPECT_EQ(ok.wait(), 3);
  EXPECT_EQ(ok.wait(), 3);  // reaped once, remembered
  ChildProcess sleeper({"/bin/sleep", "30"}, "/dev/null");
  EXPECT_FALSE(sleeper.exited());
  sleeper.signal(SIGKILL);
  EXPECT_EQ(sleeper.wait(), 128 + SIGKILL);
  EXPECT_TRUE(sleeper.exited());
  EXPECT_THROW(ChildProcess({"/nonexistent/program"}, "/dev/null"), Error);
  { ChildProcess orphan({"/bin/sleep", "30"}, "/dev/null"); }  // killed on destruction
}

}  // namespace
}  // namespace splitloop::rt
