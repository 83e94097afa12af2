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
// robot (token buckets in a fixed table, indexed by a keyed hash so that no
// one can aim at another's bucket), so the MC never reflects a flood at full
// rate, while a flood from one address leaves every other address's budget
// intact, and one RC process driving a fleet gets a budget per robot.
//
// Everything here is allocation-free after construction and noexcept.

#include <array>
#include <cstdint>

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
  /// `rate` answers per second per source and robot, in bursts of up to `burst`.
  SourceLimiter(double rate, double burst) noexcept;
  /// Takes one answer from the budget of (`from`, `robot_id`) at monotonic
  /// time `now` [ns]; false if it has none left.
  bool allow(const Endpoint& from, std::uint32_t robot_id, TimeNs now) noexcept;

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

}  // namespace splitloop::net
