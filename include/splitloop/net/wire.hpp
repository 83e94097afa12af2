#pragma once
// The wire protocol between RC and MC (docs/wire-protocol.md has the byte
// tables). Every datagram: a 36-byte little-endian header, a payload that
// depends on the type, and (when authenticated) a 16-byte keyed BLAKE2b tag
// over everything before it.
//
// Encoding and decoding are explicit byte by byte (no struct casts), bounds
// checked, noexcept and allocation-free: they run in the 1 kHz loops.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "splitloop/core/time.hpp"
#include "splitloop/core/types.hpp"
#include "splitloop/net/messages.hpp"

namespace splitloop::net {

inline constexpr std::uint32_t kMagic = 0x544C5053;  // "SPLT" as little-endian bytes
inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::size_t kHeaderSize = 36;
inline constexpr std::size_t kTagSize = 16;
inline constexpr std::size_t kNonceSize = 16;
inline constexpr std::size_t kKeySize = 32;
inline constexpr std::size_t kMaxDatagram = 512;

enum class MsgType : std::uint8_t {
  kHello = 1,      // RC -> MC: open a session
  kWelcome = 2,    // MC -> RC: session accepted
  kReject = 3,     // MC -> RC: session refused (version, joint count, placement)
  kSample = 4,     // RC -> MC: q, q'
  kModelTerm = 5,  // MC -> RC: n^ (split)
  kTorque = 6,     // MC -> RC: u (central)
};

inline constexpr std::uint8_t kFlagAuthenticated = 0x01;

struct Header {
  std::uint8_t version = kVersion;
  MsgType type = MsgType::kSample;
  std::uint8_t flags = 0;
  std::uint8_t joints = 0;
  std::uint32_t robot_id = 0;
  std::uint64_t session = 0;  // 0 before the handshake completes
  std::uint64_t seq = 0;      // per sender and session, +1 per datagram of its type
  TimeNs send_time = 0;       // sender's monotonic clock [ns]
};

enum class Placement8 : std::uint8_t { kCentral = 1, kSplit = 2 };

struct Hello {
  std::uint8_t placement = 0;   // Placement8
  std::uint32_t period_us = 0;  // the RC's control period
  std::array<std::uint8_t, kNonceSize> nonce{};
};

struct Welcome {
  std::array<std::uint8_t, kNonceSize> rc_nonce{};  // echo of the HELLO's
  std::array<std::uint8_t, kNonceSize> mc_nonce{};
};

enum class RejectReason : std::uint8_t {
  kVersionMismatch = 1,  // expected = MC's version, found = RC's
  kJoints = 2,           // expected = MC's joint count for this robot, found = RC's
  kPlacement = 3,        // expected = MC's placement, found = RC's
  kBusy = 4,             // the MC has no room for another session
};

struct Reject {
  RejectReason reason = RejectReason::kVersionMismatch;
  std::uint32_t expected = 0;
  std::uint32_t found = 0;
};

/// Why a datagram was refused. Every refusal is counted by its reason.
enum class WireError : std::uint8_t {
  kNone = 0,
  kTooShort,  // shorter than a header (+ tag)
  kBadMagic,
  kBadVersion,  // header.version != kVersion (the caller may answer with a Reject)
  kBadType,
  kBadJoints,        // joint count 0, above capacity, or not the expected one
  kBadSize,          // the payload size does not match the type and joint count
  kNotFinite,        // a NaN or Inf in the values
  kUnauthenticated,  // tag missing where a key is required, or wrong
  kUnexpectedTag,    // a tag where no key is configured
};
const char* to_string(WireError e) noexcept;
inline constexpr int kWireErrorCount = 10;

/// Payload size of a type with n joints (0 for an unknown type).
std::size_t payload_size(MsgType type, int n) noexcept;

/// A MAC key (keyed BLAKE2b, 16-byte tags), or none.
struct MacKey {
  std::array<std::uint8_t, kKeySize> bytes{};
  bool present = false;
};

/// Encoders: write the datagram into `out` and return its size, or 0 if it
/// does not fit. With `key.present` the tag is appended and the
/// authenticated flag set.
std::size_t encode_hello(const Header& h, const Hello& p, const MacKey& key,
                         std::span<std::uint8_t> out) noexcept;
std::size_t encode_welcome(const Header& h, const Welcome& p, const MacKey& key,
                           std::span<std::uint8_t> out) noexcept;
std::size_t encode_reject(const Header& h, const Reject& p, const MacKey& key,
                          std::span<std::uint8_t> out) noexcept;
std::size_t encode_sample(const Header& h, const Sample& p, const MacKey& key,
                          std::span<std::uint8_t> out) noexcept;
/// kModelTerm or kTorque, from c.kind.
std::size_t encode_command(const Header& h, const Command& c, const MacKey& key,
                           std::span<std::uint8_t> out) noexcept;

/// Step 1 of decoding: the header alone (magic, version, type, joint count
/// within capacity, size consistent with type and flags). On kBadVersion the
/// header fields are still filled in: the header and the HELLO and REJECT
/// payloads keep their layout in every version, so the two sides can still
/// say which versions they speak. The receiver then
/// picks the key from the robot id and session, and verifies.
WireError decode_header(std::span<const std::uint8_t> in, Header& h) noexcept;
/// Step 2: the tag, against `key` (kUnauthenticated if it fails or is
/// missing while a key is given; kUnexpectedTag if present without a key).
WireError verify(std::span<const std::uint8_t> in, const Header& h, const MacKey& key) noexcept;
/// Step 3: the payload (call only after verify). Values must be finite.
WireError decode_hello(std::span<const std::uint8_t> in, Hello& p) noexcept;
WireError decode_welcome(std::span<const std::uint8_t> in, Welcome& p) noexcept;
WireError decode_reject(std::span<const std::uint8_t> in, Reject& p) noexcept;
WireError decode_sample(std::span<const std::uint8_t> in, const Header& h, Sample& p) noexcept;
WireError decode_command(std::span<const std::uint8_t> in, const Header& h, Command& c) noexcept;

/// Keyed BLAKE2b: 16-byte tag of `data` under `key`.
void mac(const MacKey& key, std::span<const std::uint8_t> data,
         std::array<std::uint8_t, kTagSize>& tag) noexcept;

}  // namespace splitloop::net
