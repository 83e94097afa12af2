#pragma once
// The MC's answer budget as it was before 2026-12-18, kept only so that
// admission_bench can measure the new one beside it: 4096 token buckets
// indexed by a keyed hash of (source, robot), shared by every pair that
// collides. Not used by splitloop itself.

#include <sodium.h>

#include <algorithm>
#include <array>
#include <cstdint>

#include "splitloop/core/time.hpp"
#include "splitloop/net/udp.hpp"

namespace splitloop::bench {

class HashedBucketLimiter {
 public:
  HashedBucketLimiter(double rate, double burst) noexcept : rate_(rate), burst_(burst) {
    if (sodium_init() < 0) std::abort();
    randombytes_buf(hash_key_.data(), hash_key_.size());
  }
  bool allow(const net::Endpoint& from, std::uint32_t robot_id, TimeNs now) noexcept {
    std::array<std::uint8_t, net::Endpoint::kMaxBytes + 4> key{};
    const std::size_t len = from.bytes(
        std::span<std::uint8_t, net::Endpoint::kMaxBytes>(key.data(), net::Endpoint::kMaxBytes));
    for (int i = 0; i < 4; ++i)
      key[len + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(robot_id >> (8 * i));
    std::uint64_t h = 0;
    crypto_shorthash(reinterpret_cast<unsigned char*>(&h), key.data(), len + 4, hash_key_.data());
    Bucket& b = buckets_[h % kBuckets];
    if (!b.used)
      b = {burst_, now, true};
    else {
      b.tokens = std::min(burst_, b.tokens + rate_ * to_seconds(std::max<TimeNs>(0, now - b.last)));
      b.last = now;
    }
    if (b.tokens < 1.0) return false;
    b.tokens -= 1.0;
    return true;
  }

 private:
  static constexpr std::size_t kBuckets = 4096;
  struct Bucket {
    double tokens = 0.0;
    TimeNs last = 0;
    bool used = false;
  };
  double rate_, burst_;
  std::array<std::uint8_t, 16> hash_key_{};
  std::array<Bucket, kBuckets> buckets_{};
};

}  // namespace splitloop::bench
