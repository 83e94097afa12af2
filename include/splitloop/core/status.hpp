#pragma once
// Outcome of a real-time call. Real-time paths never throw; they return one of
// these and the caller counts or acts on it.

#include <cstdint>
#include <string_view>

namespace splitloop {

/// [[nodiscard]]: a status that is dropped is a failure nobody saw.
enum class [[nodiscard]] Status : std::uint8_t{
    kOk = 0,
    kNotFinite,    // an input or result held NaN or Inf; nothing was applied
    kBadSize,      // a vector did not have the model's joint count
    kNotPositive,  // a matrix that must be positive definite was not
    kSaturated,    // a limit clipped the value (the clipped value was applied)
    kNoData,       // nothing valid has arrived yet
    kStale,        // the newest valid input is older than allowed
    kInvalid,      // malformed, unauthenticated or out-of-range input; dropped
};

constexpr std::string_view to_string(Status s) noexcept {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kNotFinite:
      return "not-finite";
    case Status::kBadSize:
      return "bad-size";
    case Status::kNotPositive:
      return "not-positive-definite";
    case Status::kSaturated:
      return "saturated";
    case Status::kNoData:
      return "no-data";
    case Status::kStale:
      return "stale";
    case Status::kInvalid:
      return "invalid";
  }
  return "unknown";
}

constexpr bool ok(Status s) noexcept { return s == Status::kOk || s == Status::kSaturated; }

}  // namespace splitloop
