#include "splitloop/rt/periodic.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

#include "splitloop/core/error.hpp"

namespace splitloop::rt {

TimeNs now() noexcept {
  timespec ts;
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

TimeNs realtime_now() noexcept {
  timespec ts;
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

void sleep_until(TimeNs t) noexcept {
  timespec ts{static_cast<time_t>(t / kNsPerS), static_cast<long>(t % kNsPerS)};
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// ---------------------------------------------------------------- histogram

Histogram::Histogram() = default;

int Histogram::bucket(TimeNs d) noexcept {
  if (d < 0) d = 0;
  const TimeNs us = d / 1000;
  if (us < 1000) return static_cast<int>(us);                             // 1 us buckets
  if (us < 10'000) return 1000 + static_cast<int>((us - 1000) / 10);      // 10 us
  if (us < 100'000) return 1900 + static_cast<int>((us - 10'000) / 100);  // 100 us
  return kBuckets - 1;
}

TimeNs Histogram::upper_edge(int b) noexcept {
  if (b < 1000) return static_cast<TimeNs>(b + 1) * 1000;
  if (b < 1900) return (1000 + static_cast<TimeNs>(b - 1000 + 1) * 10) * 1000;
  if (b < 2800) return (10'000 + static_cast<TimeNs>(b - 1900 + 1) * 100) * 1000;
  return 0;  // overflow: the caller uses max()
}

void Histogram::add(TimeNs d) noexcept {
  ++counts_[static_cast<std::size_t>(bucket(d))];
  ++count_;
  sum_ += d;
  if (d > max_) max_ = d;
}

void Histogram::cumulative(std::span<const TimeNs> bounds,
                           std::span<std::uint64_t> out) const noexcept {
  // bucket b holds values below upper_edge(b); a bound on a bucket edge
  // counts the buckets before the one it starts
  std::uint64_t seen = 0;
  int b = 0;
  for (std::size_t i = 0; i < bounds.size(); ++i) {
    if (bounds[i] > 100 * kNsPerMs) {  // beyond the resolved range
      out[i] = max_ < bounds[i] ? count_ : seen;
      continue;
    }
    const int end = bounds[i] <= 0 ? 0 : bucket(bounds[i] - 1) + 1;
    for (; b < end && b < kBuckets - 1; ++b) seen += counts_[static_cast<std::size_t>(b)];
    out[i] = seen;
  }
}

void Histogram::merge(const Histogram& o) noexcept {
  for (std::size_t b = 0; b < counts_.size(); ++b) counts_[b] += o.counts_[b];
  count_ += o.count_;
  sum_ += o.sum_;
  max_ = std::max(max_, o.max_);
}

TimeNs Histogram::percentile(double p) const noexcept {
  if (count_ == 0) return 0;
  const auto target = static_cast<std::uint64_t>(p * static_cast<double>(count_ - 1)) + 1;
  std::uint64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += counts_[static_cast<std::size_t>(b)];
    if (seen >= target) {
      const TimeNs edge = upper_edge(b);
      return edge == 0 || edge > max_ ? max_ : edge;
    }
  }
  return max_;
}

// ---------------------------------------------------------------- periodic task

PeriodicTask::PeriodicTask(TimeNs period, TimeNs start)
    : period_(period), deadline_(start > 0 ? start : now() + period) {}

TimeNs PeriodicTask::wait() noexcept {
  sleep_until(deadline_);
  start_if_due(now());
  return deadline_;
}

bool PeriodicTask::start_if_due(TimeNs t) noexcept {
  if (t < deadline_) return false;
  woke_ = t;
  stats_.wakeup.add(woke_ - deadline_);
  return true;
}

void PeriodicTask::done() noexcept {
  const TimeNs end = now();
  stats_.compute.add(end - woke_);
  ++stats_.cycles;
  deadline_ += period_;
  if (end > deadline_) {
    ++stats_.overruns;
    // keep the phase: skip the deadlines already past
    const TimeNs late = (end - deadline_) / period_;
    stats_.missed_periods += static_cast<std::uint64_t>(late);
    deadline_ += late * period_;
  }
}

// ---------------------------------------------------------------- process settings

RtReport apply(const RtSettings& s) {
  RtReport r;
  const auto refuse = [&](const std::string& what) {
    if (s.strict) throw Error(what + " (--strict)");
    r.warnings.push_back(what);
  };
  if (s.lock_memory) {
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0)
      r.locked = true;
    else
      refuse(cat("mlockall failed: ", std::strerror(errno), "; pages may fault in the loop"));
  }
  if (s.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(s.cpu, &set);
    if (::pthread_setaffinity_np(::pthread_self(), sizeof set, &set) == 0)
      r.pinned = true;
    else
      refuse(cat("cannot pin to CPU ", s.cpu, ": ", std::strerror(errno)));
  }
  if (s.priority > 0) {
    if (s.priority > 99)
      throw Error(expected_found("real-time priority", "1..99", cat(s.priority)));
    sched_param sp{};
    sp.sched_priority = s.priority;
    const int rc = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &sp);
    if (rc == 0)
      r.fifo = true;
    else
      refuse(cat("cannot run SCHED_FIFO at priority ", s.priority, ": ", std::strerror(rc),
                 "; the loop runs under the normal scheduler"));
  }
  return r;
}

}  // namespace splitloop::rt
