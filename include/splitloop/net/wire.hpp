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
#include <optional>
#include <span>
#include <string_view>
#include <variant>

#include "splitloop/core/time.hpp"
#include "splitloop/core/types.hpp"
#include "splitloop/net/messages.hpp"

namespace splitloop::net {

inline constexpr std::uint32_t kMagic = 0x544C5053;  // "SPLT" as little-endian bytes
inline constexpr std::uint8_t kVersion = 2;
inline constexpr std::size_t kHeaderSize = 36;
inline constexpr std::size_t kTagSize = 16;
inline constexpr std::size_t kNonceSize = 16;
inline constexpr std::size_t kCookieSize = 16;
inline constexpr std::size_t kKeySize = 32;
inline constexpr std::size_t kMaxDatagram = 512;

enum class MsgType : std::uint8_t {
  kHello = 1,       // RC -> MC: open a session (first without a cookie, then with it)
  kWelcome = 2,     // MC -> RC: session accepted
  kReject = 3,      // MC -> RC: session refused (version, joints, placement, period, key)
  kSample = 4,      // RC -> MC: q, q'
  kModelTerm = 5,   // MC -> RC: n^ (split)
  kTorque = 6,      // MC -> RC: u (central)
  kCookie = 7,      // MC -> RC: prove you receive at your address: HELLO again with this
  kGoal = 8,        // commander -> node: move, stop, or ask (docs/motion.md)
  kGoalStatus = 9,  // node -> commander: the verdict and the robot's state
};

/// Which side sends a type (the other side is the only one that takes it).
/// Goals come from a commander to the node that generates the reference
/// (docs/motion.md): a separate port, a key of their own.
enum class Side : std::uint8_t { kRc, kMc, kCommander, kNode };

/// One message type of the protocol: its name (as the document and the
/// counters spell it), who sends it, and its payload's size, `fixed` bytes
/// plus `per_joint` bytes per joint.
struct MessageType {
  MsgType type;
  std::string_view name;
  Side from;
  std::size_t fixed, per_joint;
};

/// The one list of the protocol's message types. Everything else follows it:
/// payload_size, known types in decode_header, the generic codec
/// (encode_payload / decode_payload), which side takes which type, and, out
/// of the code, the document's payload table, tools/wire_golden.py and the
/// fuzzer's seeds; tests/net/message_types_test.cpp fails when any of them
/// lacks a type of this list.
inline constexpr std::array<MessageType, 9> kMessageTypes{{
    {MsgType::kHello, "HELLO", Side::kRc, 1 + 4 + kNonceSize + kCookieSize, 0},
    {MsgType::kWelcome, "WELCOME", Side::kMc, 2 * kNonceSize, 0},
    {MsgType::kReject, "REJECT", Side::kMc, 1 + 4 + 4 + kNonceSize, 0},
    {MsgType::kSample, "SAMPLE", Side::kRc, 8 + 1, 16},
    {MsgType::kModelTerm, "MODEL_TERM", Side::kMc, 8 + 8, 8},
    {MsgType::kTorque, "TORQUE", Side::kMc, 8 + 8, 8},
    {MsgType::kCookie, "COOKIE", Side::kMc, kNonceSize + kCookieSize, 0},
    {MsgType::kGoal, "GOAL", Side::kCommander, 1 + 1 + 8, 8},
    {MsgType::kGoalStatus, "GOAL_STATUS", Side::kNode, 1 + 1 + 4 + 8 + 8, 16},
}};
inline constexpr int kMsgTypeCount = static_cast<int>(kMessageTypes.size());

/// The entry of a type byte, or nullptr for a type this version lacks.
constexpr const MessageType* message_type(std::uint8_t type) noexcept {
  for (const MessageType& m : kMessageTypes)
    if (static_cast<std::uint8_t>(m.type) == type) return &m;
  return nullptr;
}
constexpr const MessageType& message_type(MsgType type) noexcept {
  return *message_type(static_cast<std::uint8_t>(type));
}

inline constexpr std::uint8_t kFlagAuthenticated = 0x01;  // bit 0, in every version
inline constexpr std::uint8_t kFlagsReserved = 0xFE;      // must be 0 in version 2

struct Header {
  std::uint8_t version = kVersion;
  MsgType type = MsgType::kSample;
  std::uint8_t flags = 0;
  std::uint8_t joints = 0;
  std::uint32_t robot_id = 0;
  std::uint64_t session = 0;  // 0 before the handshake completes
  std::uint64_t seq = 0;      // see docs/wire-protocol.md, "Sequence numbers"
  TimeNs send_time = 0;       // sender's monotonic clock [ns]
};

enum class Placement8 : std::uint8_t { kCentral = 1, kSplit = 2 };

using Nonce = std::array<std::uint8_t, kNonceSize>;
using CookieBytes = std::array<std::uint8_t, kCookieSize>;

/// HELLO's payload. Its first 21 bytes (placement, period, nonce) keep their
/// offsets in every version, so an MC can answer any version's HELLO.
struct Hello {
  std::uint8_t placement = 0;   // Placement8
  std::uint32_t period_us = 0;  // the RC's control period [us]
  Nonce nonce{};
  CookieBytes cookie{};  // all zero in the first HELLO; then the MC's COOKIE, echoed
};

struct Cookie {
  Nonce rc_nonce{};  // echo of the HELLO's
  CookieBytes cookie{};
};

struct Welcome {
  Nonce rc_nonce{};  // echo of the HELLO's
  Nonce mc_nonce{};
};

enum class RejectReason : std::uint8_t {
  kVersionMismatch = 1,  // expected = MC's version, found = the HELLO's
  kJoints = 2,           // expected = MC's joint count for this robot, found = the HELLO's
  kPlacement = 3,        // expected = MC's placement, found = the HELLO's
  kBusy = 4,             // the MC has no room for another session (not sent by this MC)
  kPeriod = 5,           // expected = the RC period [us] the MC serves, found = the HELLO's
  kUnauthenticated = 6,  // the MC cannot verify the HELLO: expected = 1 if it has a key for
                         // the robot, found = 1 if the HELLO carried a tag. Never tagged.
};

struct Reject {
  RejectReason reason = RejectReason::kVersionMismatch;
  std::uint32_t expected = 0;
  std::uint32_t found = 0;
  Nonce rc_nonce{};  // echo of the HELLO's (not in version 1's REJECT)
};

/// Why a datagram was refused. Every refusal is counted by its reason.
enum class WireError : std::uint8_t {
  kNone = 0,
  kTooShort,  // shorter than a header (+ tag)
  kBadMagic,
  kBadVersion,  // header.version != kVersion (the header is still filled in)
  kBadType,
  kBadFlags,         // a reserved header flag bit is set
  kBadJoints,        // joint count 0, above capacity, or not the robot's
  kBadSize,          // the datagram's size does not match its type, joint count and tag flag
  kBadField,         // a payload field out of its range (placement, reason, sample flags)
  kNotFinite,        // a NaN or Inf in the values
  kUnauthenticated,  // tag missing where a key is required, or wrong
  kUnexpectedTag,    // a tag where no key is configured
};
const char* to_string(WireError e) noexcept;
inline constexpr int kWireErrorCount = 12;

/// Payload size of a type with n joints (0 for an unknown type).
constexpr std::size_t payload_size(MsgType type, int n) noexcept {
  const MessageType* m = message_type(static_cast<std::uint8_t>(type));
  return m ? m->fixed + m->per_joint * static_cast<std::size_t>(n) : 0;
}

/// A MAC key (keyed BLAKE2b, 16-byte tags), or none. A prepared key
/// (prepare_mac) also holds the hash state after its key block, so that a tag
/// costs one BLAKE2b compression of the datagram instead of two: the same
/// tags, ~40 % cheaper. Keys derived by net::hello_key and net::session_key
/// come prepared; change `bytes` of a prepared key and prepare it again.
struct MacKey {
  std::array<std::uint8_t, kKeySize> bytes{};
  bool present = false;
  bool prepared = false;
  alignas(64) std::array<std::uint8_t, 384> keyed_state{};  // crypto_generichash_blake2b_state
};
/// Computes `key.keyed_state` from `key.bytes` (real time: no allocation).
void prepare_mac(MacKey& key) noexcept;

/// Encoders: write the datagram into `out` and return its size, or 0 if it
/// does not fit. With `key.present` the tag is appended and the
/// authenticated flag set.
std::size_t encode_hello(const Header& h, const Hello& p, const MacKey& key,
                         std::span<std::uint8_t> out) noexcept;
std::size_t encode_cookie(const Header& h, const Cookie& p, const MacKey& key,
                          std::span<std::uint8_t> out) noexcept;
std::size_t encode_welcome(const Header& h, const Welcome& p, const MacKey& key,
                           std::span<std::uint8_t> out) noexcept;
std::size_t encode_reject(const Header& h, const Reject& p, const MacKey& key,
                          std::span<std::uint8_t> out) noexcept;
/// Version 1's REJECT (reason, expected, found: no nonce), the one answer a
/// version-1 RC can read: it tells that RC which version this MC speaks.
std::size_t encode_reject_v1(const Header& h, const Reject& p, const MacKey& key,
                             std::span<std::uint8_t> out) noexcept;
std::size_t encode_sample(const Header& h, const Sample& p, const MacKey& key,
                          std::span<std::uint8_t> out) noexcept;
/// kModelTerm or kTorque, from c.kind.
std::size_t encode_command(const Header& h, const Command& c, const MacKey& key,
                           std::span<std::uint8_t> out) noexcept;
std::size_t encode_goal(const Header& h, const Goal& g, const MacKey& key,
                        std::span<std::uint8_t> out) noexcept;
std::size_t encode_goal_status(const Header& h, const GoalStatus& g, const MacKey& key,
                               std::span<std::uint8_t> out) noexcept;

/// Step 1 of decoding: the header alone, in this order: size >= a header,
/// magic, version, type, reserved flags, joint count, total size (header +
/// payload of the type + tag if flagged). On kBadVersion every header field
/// is still filled in, so that the receiver can answer a HELLO of another
/// version (hello_prefix_size) or read a REJECT of one (reject_size). The
/// receiver then picks the key from the robot id and session, and verifies.
WireError decode_header(std::span<const std::uint8_t> in, Header& h) noexcept;
/// Step 2: the tag, over every byte before it, against `key`
/// (kUnauthenticated if it fails or is missing while a key is given;
/// kUnexpectedTag if present without a key).
WireError verify(std::span<const std::uint8_t> in, const Header& h, const MacKey& key) noexcept;
/// Step 3: the payload (call only after decode_header and verify).
WireError decode_hello(std::span<const std::uint8_t> in, Hello& p) noexcept;
WireError decode_cookie(std::span<const std::uint8_t> in, Cookie& p) noexcept;
WireError decode_welcome(std::span<const std::uint8_t> in, Welcome& p) noexcept;
WireError decode_reject(std::span<const std::uint8_t> in, Reject& p) noexcept;
WireError decode_sample(std::span<const std::uint8_t> in, const Header& h, Sample& p) noexcept;
WireError decode_command(std::span<const std::uint8_t> in, const Header& h, Command& c) noexcept;
WireError decode_goal(std::span<const std::uint8_t> in, const Header& h, Goal& g) noexcept;
WireError decode_goal_status(std::span<const std::uint8_t> in, const Header& h,
                             GoalStatus& g) noexcept;

/// Any decoded payload (MODEL_TERM and TORQUE are a Command of that kind).
using Payload = std::variant<Hello, Welcome, Reject, Sample, Command, Cookie, Goal, GoalStatus>;
/// The payload a type carries, all zero (n joints where it has them), or
/// nullopt for a type the codec does not know: for tests and tools.
std::optional<Payload> blank_payload(MsgType type, int n);
/// Encodes any payload under header `h` (whose type it must fit; 0 if not).
std::size_t encode_payload(const Header& h, const Payload& p, const MacKey& key,
                           std::span<std::uint8_t> out) noexcept;
/// Decodes any type's payload (after decode_header and verify).
WireError decode_payload(std::span<const std::uint8_t> in, const Header& h, Payload& p) noexcept;

/// The parts of a HELLO that keep their place in every version (placement,
/// period, nonce), from a datagram of any version at least that long
/// (kBadSize otherwise). For answering an RC of another version.
WireError decode_hello_prefix(std::span<const std::uint8_t> in, const Header& h, Hello& p) noexcept;
/// The size a version-2 REJECT has, with or without a tag (how a REJECT of
/// another version, which keeps this layout, is recognised).
std::size_t reject_size(bool tagged) noexcept;

/// Keyed BLAKE2b: 16-byte tag of `data` under `key`.
void mac(const MacKey& key, std::span<const std::uint8_t> data,
         std::array<std::uint8_t, kTagSize>& tag) noexcept;

}  // namespace splitloop::net
