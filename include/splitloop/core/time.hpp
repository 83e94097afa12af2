#pragma once
// Time is an integer count of nanoseconds everywhere the controller or the
// co-simulation can see it: event ordering is exact and runs are bit-for-bit
// reproducible. Conversions to seconds happen at the edges (integrators, logs).

#include <cstdint>

namespace splitloop {

/// Nanoseconds since the start of a run (virtual or real).
using TimeNs = std::int64_t;

inline constexpr TimeNs kNsPerUs = 1'000;
inline constexpr TimeNs kNsPerMs = 1'000'000;
inline constexpr TimeNs kNsPerS = 1'000'000'000;

constexpr double to_seconds(TimeNs t) noexcept { return static_cast<double>(t) * 1e-9; }
constexpr TimeNs from_seconds(double s) noexcept {
  return static_cast<TimeNs>(s * 1e9 + (s >= 0 ? 0.5 : -0.5));
}
constexpr TimeNs from_ms(double ms) noexcept { return from_seconds(ms * 1e-3); }

}  // namespace splitloop
