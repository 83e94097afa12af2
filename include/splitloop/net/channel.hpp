#pragma once
// The network between MC and RC, one direction at a time, as the paper
// injected it (section 6.1): every message is delayed by a random value
// bounded by T_max on top of a base latency, and may be lost. Beyond the
// paper: Gilbert-Elliott burst loss and occasional extra delay (reordering
// beyond what random delays already cause). Used by the co-simulation and,
// on the sending side, by the real UDP runtime: the same model in both.

#include <cstdint>

#include "splitloop/core/names.hpp"
#include "splitloop/core/random.hpp"
#include "splitloop/core/time.hpp"

namespace splitloop::net {

enum class DelayDistribution : std::uint8_t {
  kUniform,   // uniform in [0, T_max] (the paper)
  kConstant,  // exactly T_max
};
inline constexpr Names<DelayDistribution, 2> kDelayDistributionNames{
    {{DelayDistribution::kUniform, "uniform"}, {DelayDistribution::kConstant, "constant"}}};

struct GilbertElliott {
  bool enabled = false;
  double p_good_to_bad = 0.01;  // per message
  double p_bad_to_good = 0.3;   // per message
  double loss_good = 0.0;
  double loss_bad = 0.5;
};

struct ChannelSpec {
  double base_latency_ms = 0.1;  // always added [ms]
  double t_max_ms = 0.0;         // bound of the random part [ms]
  DelayDistribution distribution = DelayDistribution::kUniform;
  double loss = 0.0;                 // independent loss probability, in [0, 1]
  GilbertElliott burst;              // burst loss on top of `loss`
  double reorder_probability = 0.0;  // chance of an extra delay...
  double reorder_extra_ms = 0.0;     // ...of this much [ms]
  /// Everything sent in [outage_start_ms, outage_end_ms) is lost: a cable
  /// pulled, or the sender dead (start < 0: no outage).
  double outage_start_ms = -1.0;
  double outage_end_ms = -1.0;
};

/// Throws splitloop::Error naming the field if a spec is out of range.
void validate(const ChannelSpec& spec, const char* where);

/// Decides each message's fate. Deterministic for a seed; allocation-free.
class ChannelModel {
 public:
  ChannelModel() = default;
  ChannelModel(const ChannelSpec& spec, std::uint64_t seed);

  struct Fate {
    bool lost = false;
    TimeNs delay = 0;  // from send to arrival [ns]
  };
  Fate next() noexcept;
  /// The same, for a message sent at time t (outages apply).
  Fate next(TimeNs t) noexcept;
  const ChannelSpec& spec() const noexcept { return spec_; }

 private:
  ChannelSpec spec_;
  Rng rng_;
  bool bad_ = false;
};

/// Newest-wins receiving slot: keeps the message with the highest sequence
/// number seen so far and counts the ones that arrive too late.
template <typename Message>
class Latest {
 public:
  /// Offers an arrived message; true if it became the newest.
  bool offer(const Message& m) noexcept {
    if (have_ && numbered_ && m.seq <= value_.seq) {
      ++stale_;
      return false;
    }
    value_ = m;
    have_ = true;
    numbered_ = true;
    ++fresh_;
    return true;
  }
  bool has() const noexcept { return have_; }
  const Message& get() const noexcept { return value_; }
  std::uint64_t fresh() const noexcept { return fresh_; }
  std::uint64_t stale() const noexcept { return stale_; }
  void clear() noexcept { have_ = false; }
  /// Keeps the held message, but the next offer wins whatever its number: a
  /// new sender (a standby MC's session) numbers from 1 again.
  void renumber() noexcept { numbered_ = false; }

 private:
  Message value_{};
  bool have_ = false;
  bool numbered_ = true;  // offers compare with the held message's number
  std::uint64_t fresh_ = 0, stale_ = 0;
};

}  // namespace splitloop::net
