#pragma once
// Authentication of the MC-RC link (docs/wire-protocol.md, "Security").
//
// - A pre-shared key (PSK) per robot, 32 random bytes, kept as 64 hex
//   characters in a file only its owner can read.
// - Handshake datagrams are tagged with a key derived from the PSK and the
//   robot id; everything in a session with a key derived from the PSK, the
//   robot id and both sides' fresh nonces: an old session's datagrams fail
//   verification in a new one, and cannot be replayed into it.
// - A 64-wide replay window on sequence numbers per direction and session.

#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "splitloop/net/wire.hpp"

namespace splitloop::net {

/// Initialises libsodium once; throws splitloop::Error if it cannot.
void crypto_init();

/// Reads a PSK file. Throws splitloop::Error naming the file if it is
/// missing, readable by group or others ("chmod 600 FILE"), or not 64 hex
/// characters.
MacKey load_key_file(const std::string& path);
/// Creates a new PSK file (mode 0600) from the system's random source;
/// refuses to overwrite an existing file.
void write_key_file(const std::string& path);

void random_bytes(std::span<std::uint8_t> out) noexcept;
std::uint64_t random_u64() noexcept;

/// Key for HELLO / REJECT of a robot.
MacKey hello_key(const MacKey& psk, std::uint32_t robot_id) noexcept;
/// Key for a session (WELCOME and every SAMPLE and command in it).
MacKey session_key(const MacKey& psk, std::uint32_t robot_id,
                   const std::array<std::uint8_t, kNonceSize>& rc_nonce,
                   const std::array<std::uint8_t, kNonceSize>& mc_nonce,
                   std::uint64_t session_id) noexcept;

/// Key for GOAL / GOAL_STATUS of a robot, from a commander key (a key file
/// of its own, never a robot's PSK; docs/motion.md).
MacKey goal_key(const MacKey& commander_key, std::uint32_t robot_id) noexcept;

/// Sliding replay window over the last 64 sequence numbers.
class ReplayWindow {
 public:
  enum class Verdict : std::uint8_t {
    kFresh,   // newer than anything seen: accepted
    kLate,    // inside the window, not seen before: accepted (newest-wins may still drop it)
    kReplay,  // seen before: refused
    kTooOld,  // older than the window: refused
  };
  Verdict check_and_mark(std::uint64_t seq) noexcept;
  void reset() noexcept {
    highest_ = 0;
    bits_ = 0;
    any_ = false;
  }

 private:
  std::uint64_t highest_ = 0;
  std::uint64_t bits_ = 0;  // bit k: highest_ - k seen
  bool any_ = false;
};

}  // namespace splitloop::net
