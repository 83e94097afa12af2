#include "splitloop/net/channel.hpp"

#include <cmath>

#include "splitloop/core/error.hpp"

namespace splitloop::net {
namespace {

void probability(double p, const char* where, const char* name) {
  if (!(p >= 0.0 && p <= 1.0))
    throw Error(expected_found(cat(where, ".", name), "a probability in [0, 1]", cat(p)));
}

void non_negative(double x, const char* where, const char* name) {
  if (!(x >= 0.0) || !std::isfinite(x))
    throw Error(expected_found(cat(where, ".", name), "a finite value >= 0 [ms]", cat(x)));
}

}  // namespace

void validate(const ChannelSpec& s, const char* where) {
  non_negative(s.base_latency_ms, where, "base_latency_ms");
  non_negative(s.t_max_ms, where, "t_max_ms");
  probability(s.loss, where, "loss");
  probability(s.burst.p_good_to_bad, where, "gilbert_elliott.p_good_to_bad");
  probability(s.burst.p_bad_to_good, where, "gilbert_elliott.p_bad_to_good");
  probability(s.burst.loss_good, where, "gilbert_elliott.loss_good");
  probability(s.burst.loss_bad, where, "gilbert_elliott.loss_bad");
  probability(s.reorder_probability, where, "reorder_probability");
  non_negative(s.reorder_extra_ms, where, "reorder_extra_ms");
  if (s.outage_start_ms >= 0.0 && !(s.outage_end_ms > s.outage_start_ms))
    throw Error(
        expected_found(cat(where, ".outage_end_ms"), "> outage_start_ms", cat(s.outage_end_ms)));
}

ChannelModel::ChannelModel(const ChannelSpec& spec, std::uint64_t seed) : spec_(spec), rng_(seed) {
  validate(spec, "channel");
}

ChannelModel::Fate ChannelModel::next(TimeNs t) noexcept {
  Fate f = next();
  if (spec_.outage_start_ms >= 0.0 && t >= from_ms(spec_.outage_start_ms) &&
      t < from_ms(spec_.outage_end_ms))
    f.lost = true;
  return f;
}

ChannelModel::Fate ChannelModel::next() noexcept {
  Fate f;
  // Draw every random number every time, so a message's delay does not
  // depend on whether an earlier one was lost (comparable runs across loss).
  const double u_delay = rng_.uniform();
  const double u_loss = rng_.uniform();
  const double u_burst = rng_.uniform();
  const double u_transition = rng_.uniform();
  const double u_reorder = rng_.uniform();

  double delay_ms = spec_.base_latency_ms;
  delay_ms +=
      spec_.distribution == DelayDistribution::kUniform ? u_delay * spec_.t_max_ms : spec_.t_max_ms;
  if (u_reorder < spec_.reorder_probability) delay_ms += spec_.reorder_extra_ms;
  f.delay = from_ms(delay_ms);

  f.lost = u_loss < spec_.loss;
  if (spec_.burst.enabled) {
    f.lost = f.lost || u_burst < (bad_ ? spec_.burst.loss_bad : spec_.burst.loss_good);
    bad_ = bad_ ? !(u_transition < spec_.burst.p_bad_to_good)
                : u_transition < spec_.burst.p_good_to_bad;
  }
  return f;
}

}  // namespace splitloop::net
