#pragma once
// The MC's side of one robot's link: the handshake (HELLO, COOKIE, WELCOME,
// REJECT), the active and the pending session, and the checks of every
// sample. No socket and no clock: it takes a datagram and the time, and
// returns what to answer; McRuntime sends it. docs/wire-protocol.md is the
// specification this implements, section by section.
//
// A session is opened only by a HELLO whose tag verifies, whose cookie was
// made for its nonce and source address in the last two seconds
// (net::CookieJar), and whose nonce has not opened a session before. It
// becomes the active one only when the first valid SAMPLE arrives under it:
// until then the running session is untouched. So a replayed HELLO, from
// anywhere, can neither create nor replace a session; the worst it gets is
// a rate-limited COOKIE it cannot use.

#include <array>
#include <cstdint>

#include "splitloop/core/counters.hpp"
#include "splitloop/link/session.hpp"
#include "splitloop/net/admission.hpp"
#include "splitloop/node/nodes.hpp"

namespace splitloop::link {

struct McLinkConfig {
  std::uint32_t robot_id = 1;
  int joints = 0;
  node::Placement placement = node::Placement::kSplit;
  std::uint32_t period_us =
      1000;         // the RC period its HELLO must name (HELLO period_us, RcLinkConfig::period_us)
  net::MacKey psk;  // absent: no authentication (lab only)
  TimeNs session_timeout = 5 * kNsPerS;
};

/// What the MC does with handshakes from strangers, shared by every robot it serves.
struct Admission {
  /// `sets`: of the answer budgets' table (net::SourceLimiter; a test's few sources need few)
  explicit Admission(std::size_t sets = net::SourceLimiter::kSets) : answers(20.0, 20.0, sets) {}
  net::CookieJar cookies;
  net::SourceLimiter answers;  // per source address and robot: 20 answers/s, bursts of 20
};

struct McLinkCounters {
  ReceiveCounters received;
  std::uint64_t sessions = 0;          // sessions activated (by their first valid sample)
  std::uint64_t sessions_expired = 0;  // closed after session_timeout without a valid sample
  std::uint64_t cookies = 0, welcomes = 0, rejects = 0;  // answers sent
  std::uint64_t answers_limited = 0;  // answers not sent: the source's budget was spent
  std::uint64_t hellos_repeated = 0;  // cookie-valid HELLOs whose nonce was already used
};

}  // namespace splitloop::link

namespace splitloop {
template <>
struct CounterTable<link::McLinkCounters> {
  using S = link::McLinkCounters;
  static constexpr std::string_view group = "";
  static constexpr std::array<CounterRow<S>, 7> rows{{
      {"sessions", "sessions", "Sessions activated (by their first valid sample).", &S::sessions},
      {"sessions_expired", "sessions",
       "Sessions closed after session_timeout_s without a valid sample.", &S::sessions_expired},
      {"cookies", "datagrams", "COOKIEs sent.", &S::cookies},
      {"welcomes", "datagrams", "WELCOMEs sent.", &S::welcomes},
      {"rejects", "datagrams", "REJECTs sent.", &S::rejects},
      {"answers_limited", "datagrams", "Handshake answers not sent: the source's budget was spent.",
       &S::answers_limited},
      {"hellos_repeated", "datagrams", "Cookie-valid HELLOs whose nonce was already used.",
       &S::hellos_repeated},
  }};
};
}  // namespace splitloop

namespace splitloop::link {

class McLink {
 public:
  explicit McLink(const McLinkConfig& config);

  struct Result {
    std::size_t answer = 0;    // bytes in `out` to send to the datagram's source
    bool sample = false;       // `sample` holds a sample accepted in the active session
    bool new_session = false;  // ... and it is the first of a new session
  };
  /// A datagram for this robot (`e`: kNone or kBadVersion from decode_header).
  Result on_datagram(std::span<const std::uint8_t> d, const net::Header& h, net::WireError e,
                     const net::Endpoint& from, TimeNs now, Admission& admission,
                     net::Sample& sample, std::span<std::uint8_t> out) noexcept;
  /// A command in the active session, into `out`: its size, 0 without a session.
  std::size_t encode_command(const net::Command& c, TimeNs now,
                             std::span<std::uint8_t> out) noexcept;
  /// Closes the active (and a pending) session silent for longer than the timeout.
  void expire(TimeNs now) noexcept;

  bool active() const noexcept { return active_.open(); }
  /// The active session (id, key, window): for diagnostics, tests and fuzzers.
  const Session& session() const noexcept { return active_; }
  /// Where commands go: the source of the newest valid sample.
  const net::Endpoint& peer() const noexcept { return active_.peer; }
  /// When the newest valid sample of the active session arrived (monotonic).
  TimeNs last_heard() const noexcept { return active_.last_heard; }
  const McLinkCounters& counters() const noexcept { return counters_; }

 private:
  Result on_hello(std::span<const std::uint8_t> d, const net::Header& h, net::WireError e,
                  const net::Endpoint& from, TimeNs now, Admission& admission,
                  std::span<std::uint8_t> out) noexcept;
  Result on_sample(std::span<const std::uint8_t> d, const net::Header& h, const net::Endpoint& from,
                   TimeNs now, net::Sample& sample) noexcept;
  std::size_t answer(std::size_t len, const net::Endpoint& to, TimeNs now, Admission& admission,
                     std::uint64_t& sent) noexcept;
  std::size_t reject(const net::Header& hello, const net::Nonce& nonce, net::RejectReason why,
                     std::uint32_t expected, std::uint32_t found, const net::Endpoint& from,
                     TimeNs now, Admission& admission, std::span<std::uint8_t> out) noexcept;
  std::size_t welcome(const net::Header& hello, const net::Endpoint& from, TimeNs now,
                      Admission& admission, std::span<std::uint8_t> out) noexcept;
  bool used(const net::Nonce& nonce) const noexcept;

  McLinkConfig config_;
  net::MacKey hello_key_;
  std::uint8_t placement8_;
  Session active_, pending_;
  net::Nonce mc_nonce_{};  // the pending session's, for answering its HELLO again
  // nonces that opened sessions lately (longer ago than a cookie lives is
  // enough: an older HELLO no longer carries a valid cookie)
  static constexpr std::size_t kUsedNonces = 16;
  std::array<net::Nonce, kUsedNonces> used_{};
  std::size_t used_count_ = 0;
  McLinkCounters counters_;
};

}  // namespace splitloop::link
