#pragma once
// Who may start a handshake, decided without keeping state for strangers.
//
// A HELLO is authenticated (hello key), but a captured one can be replayed
// by anyone, from anywhere, forever: a tag proves who wrote a HELLO, not who
// sends it now. So the MC answers a HELLO without a valid cookie with a
// COOKIE and nothing else (no session, no state): the cookie is a MAC, under
// a secret only this MC process knows, of the robot, the HELLO's nonce, the
// address it came from and the current second. Only an RC that receives at
// that address gets it, and only a holder of the key can send it back inside
// a new tagged HELLO. This is DTLS's HelloVerifyRequest and WireGuard's
// cookie reply, without the load switch: cookies are cheap, so they are
// always asked for. A replayed HELLO from another address gets a cookie it
// cannot use; a session is opened only by a HELLO that carries a cookie made
// for its own address in the last two seconds.
//
// Answers (COOKIE, REJECT, WELCOME) are rate limited per source address and
// robot, so the MC never reflects a flood at full rate, while every other
// (address, robot) keeps its own budget, and one RC process driving a fleet
// gets a budget per robot. The budgets are token buckets in a fixed table
// (bounded memory, whatever the number of senders), each under its exact
// key: two sources never share one, whoever chose the addresses. The table
// is set-associative (a keyed hash picks a set of 8, so no one can aim at a
// set); a source not in its set takes a free place or the least recently
// used one, with a full budget. So a flood from many addresses (10^4, or
// spoofed ones) can at worst push a source out of the table, which then
// starts again with a full budget: it can never leave a legitimate source
// without an answer. (What a spoofed flood can make the MC reflect at one
// victim address is bounded by its budget each time the flood pushes it out:
// a COOKIE is no larger than the HELLO that asked for it; docs/wire-protocol.md.)
//
// Everything here is allocation-free after construction and noexcept.

#include <array>
#include <cstdint>
#include <vector>

#include "splitloop/core/time.hpp"
#include "splitloop/net/udp.hpp"
#include "splitloop/net/wire.hpp"

namespace splitloop::net {

class CookieJar {
 public:
  /// A fresh random secret.
  CookieJar() noexcept;
  /// The cookie for a HELLO with `nonce` for `robot_id` from `from`, at
  /// monotonic time `now` [ns].
  CookieBytes make(std::uint32_t robot_id, const Nonce& nonce, const Endpoint& from,
                   TimeNs now) const noexcept;
  /// True if `cookie` was made for these by make() within the current or the
  /// previous second (constant-time comparison).
  bool valid(const CookieBytes& cookie, std::uint32_t robot_id, const Nonce& nonce,
             const Endpoint& from, TimeNs now) const noexcept;

 private:
  CookieBytes at(std::uint32_t robot_id, const Nonce& nonce, const Endpoint& from,
                 std::int64_t second) const noexcept;
  std::array<std::uint8_t, kKeySize> secret_{};
};

class SourceLimiter {
 public:
  static constexpr std::size_t kSets = 2048, kWays = 8;  // 16384 sources remembered
  /// `rate` answers per second per source and robot, in bursts of up to `burst`.
  /// Allocates its table (`sets` of kWays: about 0.6 MB by default) once.
  SourceLimiter(double rate, double burst, std::size_t sets = kSets);
  /// Takes one answer from the budget of (`from`, `robot_id`) at monotonic
  /// time `now` [ns]; false if it has none left.
  bool allow(const Endpoint& from, std::uint32_t robot_id, TimeNs now) noexcept;
  /// Sources pushed out of the table to make room for another (each came
  /// back, if it did, with a full budget).
  std::uint64_t evictions() const noexcept { return evictions_; }

 private:
  static constexpr std::size_t kKeyBytes = Endpoint::kMaxBytes + 4;
  struct Entry {
    std::array<std::uint8_t, kKeyBytes> key{};  // the address bytes, then the robot id
    std::uint8_t len = 0;                       // 0: free
    double tokens = 0.0;
    TimeNs last = 0;
  };
  double rate_, burst_;
  std::array<std::uint8_t, 16> hash_key_{};
  std::size_t sets_;
  std::vector<Entry> table_;  // sets_ * kWays, sized once
  std::uint64_t evictions_ = 0;
};

}  // namespace splitloop::net
