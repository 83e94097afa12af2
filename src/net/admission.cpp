#include "splitloop/net/admission.hpp"

#include <sodium.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

namespace splitloop::net {

// sodium_init() is idempotent and thread-safe: whichever comes first initialises
CookieJar::CookieJar() noexcept {
  if (sodium_init() < 0) std::abort();  // no randomness: nothing here can be safe
  randombytes_buf(secret_.data(), secret_.size());
}

CookieBytes CookieJar::at(std::uint32_t robot_id, const Nonce& nonce, const Endpoint& from,
                          std::int64_t second) const noexcept {
  // robot id, nonce, source address and the second, each at a fixed place
  std::array<std::uint8_t, 4 + kNonceSize + Endpoint::kMaxBytes + 8> msg{};
  for (int i = 0; i < 4; ++i)
    msg[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(robot_id >> (8 * i));
  std::memcpy(&msg[4], nonce.data(), kNonceSize);
  std::array<std::uint8_t, Endpoint::kMaxBytes> addr{};
  from.bytes(addr);
  std::memcpy(&msg[4 + kNonceSize], addr.data(), addr.size());
  for (int i = 0; i < 8; ++i)
    msg[4 + kNonceSize + Endpoint::kMaxBytes + static_cast<std::size_t>(i)] =
        static_cast<std::uint8_t>(static_cast<std::uint64_t>(second) >> (8 * i));
  CookieBytes out;
  crypto_generichash(out.data(), out.size(), msg.data(), msg.size(), secret_.data(),
                     secret_.size());
  return out;
}

CookieBytes CookieJar::make(std::uint32_t robot_id, const Nonce& nonce, const Endpoint& from,
                            TimeNs now) const noexcept {
  return at(robot_id, nonce, from, now / kNsPerS);
}

bool CookieJar::valid(const CookieBytes& cookie, std::uint32_t robot_id, const Nonce& nonce,
                      const Endpoint& from, TimeNs now) const noexcept {
  for (const std::int64_t second : {now / kNsPerS, now / kNsPerS - 1}) {
    const CookieBytes expected = at(robot_id, nonce, from, second);
    if (sodium_memcmp(expected.data(), cookie.data(), cookie.size()) == 0) return true;
  }
  return false;
}

SourceLimiter::SourceLimiter(double rate, double burst, std::size_t sets)
    : rate_(rate), burst_(burst), sets_(std::max<std::size_t>(sets, 1)), table_(sets_ * kWays) {
  if (sodium_init() < 0) std::abort();  // no randomness: nothing here can be safe
  randombytes_buf(hash_key_.data(), hash_key_.size());
}

bool SourceLimiter::allow(const Endpoint& from, std::uint32_t robot_id, TimeNs now) noexcept {
  std::array<std::uint8_t, kKeyBytes> key{};
  const std::size_t addr =
      from.bytes(std::span<std::uint8_t, Endpoint::kMaxBytes>(key.data(), Endpoint::kMaxBytes));
  for (int i = 0; i < 4; ++i)
    key[addr + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(robot_id >> (8 * i));
  const auto len = static_cast<std::uint8_t>(addr + 4);
  std::uint64_t h = 0;
  crypto_shorthash(reinterpret_cast<unsigned char*>(&h), key.data(), len, hash_key_.data());
  Entry* set = &table_[(h % sets_) * kWays];
  Entry* entry = nullptr;
  for (std::size_t w = 0; w < kWays && !entry; ++w)
    if (set[w].len == len && std::memcmp(set[w].key.data(), key.data(), len) == 0) entry = &set[w];
  if (entry) {
    entry->tokens = std::min(
        burst_, entry->tokens + rate_ * to_seconds(std::max<TimeNs>(0, now - entry->last)));
  } else {  // a free place, else the least recently used source's: with a full budget
    entry = set;
    for (std::size_t w = 0; w < kWays; ++w) {
      if (set[w].len == 0) {
        entry = &set[w];
        break;
      }
      if (set[w].last < entry->last) entry = &set[w];
    }
    if (entry->len != 0) ++evictions_;
    entry->key = key;
    entry->len = len;
    entry->tokens = burst_;
  }
  entry->last = now;
  if (entry->tokens < 1.0) return false;
  entry->tokens -= 1.0;
  return true;
}

}  // namespace splitloop::net
