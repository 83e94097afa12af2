// The MAC alone, splitloop's beside the alternatives libsodium offers; then
// codec + MAC per datagram, both directions, for the 3-joint sample (RC ->
// MC) and model term (MC -> RC). Peers in the same process: the same codec
// tagged with libsodium's HMAC-SHA-256 instead of keyed BLAKE2b, and a plain
// copy of the bytes (the floor: what moving a datagram costs without any
// codec or MAC).

#include <sodium.h>

#include <array>
#include <cstring>

#include "splitloop/net/auth.hpp"
#include "splitloop/net/wire.hpp"
#include "support/bench_main.hpp"

namespace splitloop::bench {
namespace {

/// HMAC-SHA-256 with its key prepared once, as splitloop prepares its
/// BLAKE2b key (net::prepare_mac): the keyed state (inner and outer pads
/// hashed) is made at setup, and each message costs a copy of it, one update
/// and the final. The fair peer; the unprepared call is a row of its own.
class PreparedHmac {
 public:
  PreparedHmac(const std::uint8_t* key, std::size_t len) {
    crypto_auth_hmacsha256_init(&keyed_, key, len);
  }
  void tag(std::uint8_t* out, const std::uint8_t* msg, std::size_t len) const {
    crypto_auth_hmacsha256_state s = keyed_;
    crypto_auth_hmacsha256_update(&s, msg, len);
    crypto_auth_hmacsha256_final(&s, out);
  }

 private:
  crypto_auth_hmacsha256_state keyed_;
};

struct Fixture {
  net::MacKey key;
  net::Header h;
  net::Sample sample{1, 12345, Vec3(0.1, -0.2, 0.3), Vec3(1.0, 2.0, -3.0)};
  net::Command command{net::CommandKind::kModelTerm, 1, 1, 12345, Vec3(100.0, -20.0, 3.0)};
  std::array<std::uint8_t, crypto_auth_hmacsha256_KEYBYTES> hmac_key = random_key();
  PreparedHmac hmac{hmac_key.data(), hmac_key.size()};
  static std::array<std::uint8_t, crypto_auth_hmacsha256_KEYBYTES> random_key() {
    net::crypto_init();
    std::array<std::uint8_t, crypto_auth_hmacsha256_KEYBYTES> k{};
    randombytes_buf(k.data(), k.size());
    return k;
  }
  Fixture() {
    net::random_bytes(key.bytes);
    key.present = true;
    net::prepare_mac(key);  // as session keys are
    h.joints = 3;
    h.robot_id = 1;
    h.session = 77;
  }
};
Fixture& fx() {
  static Fixture f;
  return f;
}

/// encode (+ tag) then decode (+ verify): one datagram's cost at both ends.
template <bool kSample>
void codec_splitloop(benchmark::State& st) {
  Fixture& f = fx();
  std::array<std::uint8_t, net::kMaxDatagram> buf;
  net::Sample s;
  net::Command c;
  std::uint64_t seq = 0;
  for (auto _ : st) {
    net::Header h = f.h;
    h.seq = ++seq;
    const std::size_t n = kSample ? net::encode_sample(h, f.sample, f.key, buf)
                                  : net::encode_command(h, f.command, f.key, buf);
    net::Header d;
    net::decode_header({buf.data(), n}, d);
    benchmark::DoNotOptimize(net::verify({buf.data(), n}, d, f.key));
    if constexpr (kSample)
      net::decode_sample({buf.data(), n}, d, s);
    else
      net::decode_command({buf.data(), n}, d, c);
    benchmark::DoNotOptimize(buf.data());
  }
}

template <bool kSample>
void codec_hmac_sha256(benchmark::State& st) {
  Fixture& f = fx();
  std::array<std::uint8_t, net::kMaxDatagram> buf;
  std::array<std::uint8_t, crypto_auth_hmacsha256_BYTES> tag;
  net::Sample s;
  net::Command c;
  std::uint64_t seq = 0;
  for (auto _ : st) {
    net::Header h = f.h;
    h.seq = ++seq;
    std::size_t n = kSample ? net::encode_sample(h, f.sample, {}, buf)
                            : net::encode_command(h, f.command, {}, buf);
    f.hmac.tag(tag.data(), buf.data(), n);
    std::memcpy(buf.data() + n, tag.data(), 16);  // truncated to the same 16 bytes
    n += 16;
    net::Header d;
    net::decode_header({buf.data(), n - 16}, d);
    f.hmac.tag(tag.data(), buf.data(), n - 16);
    benchmark::DoNotOptimize(sodium_memcmp(tag.data(), buf.data() + n - 16, 16));
    if constexpr (kSample)
      net::decode_sample({buf.data(), n - 16}, d, s);
    else
      net::decode_command({buf.data(), n - 16}, d, c);
    benchmark::DoNotOptimize(buf.data());
  }
}

template <bool kSample>
void codec_memcpy(benchmark::State& st) {
  Fixture& f = fx();
  std::array<std::uint8_t, net::kMaxDatagram> src{}, dst{};
  const std::size_t n = kSample ? net::encode_sample(f.h, f.sample, f.key, src)
                                : net::encode_command(f.h, f.command, f.key, src);
  for (auto _ : st) {
    std::memcpy(dst.data(), src.data(), n);
    benchmark::DoNotOptimize(dst.data());
    std::memcpy(src.data(), dst.data(), n);
    benchmark::DoNotOptimize(src.data());
  }
}

// ---- the MAC alone, on a sample's 93 bytes before its tag: what libsodium
// offers, for the choice in docs/wire-protocol.md ("Why keyed BLAKE2b").
// Each row produces (or checks the ingredients of) a 16-byte tag per datagram
// under a 32-byte session key; `seq` stands for the per-datagram nonce.

constexpr std::size_t kMacBytes = 93;

struct MacFixture {
  std::array<std::uint8_t, kMacBytes> msg{};
  std::array<std::uint8_t, 32> key{};
  net::MacKey plain, prepared;
  MacFixture() {
    net::crypto_init();
    randombytes_buf(msg.data(), msg.size());
    randombytes_buf(key.data(), key.size());
    std::memcpy(plain.bytes.data(), key.data(), key.size());
    plain.present = true;
    prepared = plain;
    net::prepare_mac(prepared);
  }
};
MacFixture& mfx() {
  static MacFixture f;
  return f;
}

/// splitloop's tag, keyed BLAKE2b: the key block hashed at every datagram.
void mac_blake2b_keyed(benchmark::State& st) {
  MacFixture& f = mfx();
  std::array<std::uint8_t, net::kTagSize> tag;
  for (auto _ : st) {
    net::mac(f.plain, f.msg, tag);
    benchmark::DoNotOptimize(tag.data());
  }
}
/// The same tags from a prepared key (the state after the key block, copied).
void mac_blake2b_prepared(benchmark::State& st) {
  MacFixture& f = mfx();
  std::array<std::uint8_t, net::kTagSize> tag;
  for (auto _ : st) {
    net::mac(f.prepared, f.msg, tag);
    benchmark::DoNotOptimize(tag.data());
  }
}
/// Poly1305 under a one-time key drawn per datagram from ChaCha20 (what
/// ChaCha20-Poly1305 does inside; the key must never repeat).
void mac_poly1305_chacha20(benchmark::State& st) {
  MacFixture& f = mfx();
  std::array<std::uint8_t, crypto_onetimeauth_KEYBYTES> otk;
  std::array<std::uint8_t, crypto_stream_chacha20_ietf_NONCEBYTES> nonce{};
  std::array<std::uint8_t, crypto_onetimeauth_BYTES> tag;
  std::uint64_t seq = 0;
  for (auto _ : st) {
    ++seq;
    std::memcpy(nonce.data(), &seq, sizeof seq);
    crypto_stream_chacha20_ietf(otk.data(), otk.size(), nonce.data(), f.key.data());
    crypto_onetimeauth(tag.data(), f.msg.data(), f.msg.size(), otk.data());
    benchmark::DoNotOptimize(tag.data());
  }
}
/// The AEAD that also hides the joint data: ChaCha20-Poly1305 (IETF), the
/// 36-byte header as associated data, the 57-byte payload encrypted.
void mac_chacha20poly1305_aead(benchmark::State& st) {
  MacFixture& f = mfx();
  std::array<std::uint8_t, kMacBytes + crypto_aead_chacha20poly1305_ietf_ABYTES> out;
  std::array<std::uint8_t, crypto_aead_chacha20poly1305_ietf_NPUBBYTES> nonce{};
  std::uint64_t seq = 0;
  for (auto _ : st) {
    ++seq;
    std::memcpy(nonce.data(), &seq, sizeof seq);
    unsigned long long len = 0;
    crypto_aead_chacha20poly1305_ietf_encrypt(out.data(), &len, f.msg.data() + 36, kMacBytes - 36,
                                              f.msg.data(), 36, nullptr, nonce.data(),
                                              f.key.data());
    benchmark::DoNotOptimize(out.data());
  }
}
/// AES-256-GCM, the same split, where the CPU has AES-NI (libsodium requires it).
void mac_aes256gcm_aead(benchmark::State& st) {
  MacFixture& f = mfx();
  if (!crypto_aead_aes256gcm_is_available()) {
    st.SkipWithError("AES-256-GCM needs AES-NI and PCLMUL, which this CPU lacks");
    return;
  }
  crypto_aead_aes256gcm_state ctx;
  crypto_aead_aes256gcm_beforenm(&ctx, f.key.data());
  std::array<std::uint8_t, kMacBytes + crypto_aead_aes256gcm_ABYTES> out;
  std::array<std::uint8_t, crypto_aead_aes256gcm_NPUBBYTES> nonce{};
  std::uint64_t seq = 0;
  for (auto _ : st) {
    ++seq;
    std::memcpy(nonce.data(), &seq, sizeof seq);
    unsigned long long len = 0;
    crypto_aead_aes256gcm_encrypt_afternm(out.data(), &len, f.msg.data() + 36, kMacBytes - 36,
                                          f.msg.data(), 36, nullptr, nonce.data(), &ctx);
    benchmark::DoNotOptimize(out.data());
  }
}
/// SipHash-2-4 with a 128-bit output: a fast keyed PRF (libsodium's
/// crypto_shorthash_siphashx24), its 16-byte key the session key's first half.
void mac_siphash128(benchmark::State& st) {
  MacFixture& f = mfx();
  std::array<std::uint8_t, crypto_shorthash_siphashx24_BYTES> tag;
  for (auto _ : st) {
    crypto_shorthash_siphashx24(tag.data(), f.msg.data(), f.msg.size(), f.key.data());
    benchmark::DoNotOptimize(tag.data());
  }
}
/// HMAC-SHA-256 (truncated to 16 bytes where used), the common choice, its
/// key prepared once as splitloop's is.
void mac_hmac_sha256(benchmark::State& st) {
  MacFixture& f = mfx();
  const PreparedHmac hmac(f.key.data(), f.key.size());
  std::array<std::uint8_t, crypto_auth_hmacsha256_BYTES> tag;
  for (auto _ : st) {
    hmac.tag(tag.data(), f.msg.data(), f.msg.size());
    benchmark::DoNotOptimize(tag.data());
  }
}
/// The same, keyed at every call (the pads hashed again each time).
void mac_hmac_sha256_unprepared(benchmark::State& st) {
  MacFixture& f = mfx();
  std::array<std::uint8_t, crypto_auth_hmacsha256_BYTES> tag;
  for (auto _ : st) {
    crypto_auth_hmacsha256(tag.data(), f.msg.data(), f.msg.size(), f.key.data());
    benchmark::DoNotOptimize(tag.data());
  }
}

BENCHMARK(mac_blake2b_prepared)->Name("mac/93_bytes/splitloop")->Apply(add_statistics);
BENCHMARK(mac_blake2b_keyed)->Name("mac/93_bytes/blake2b_unprepared")->Apply(add_statistics);
BENCHMARK(mac_poly1305_chacha20)->Name("mac/93_bytes/poly1305_chacha20")->Apply(add_statistics);
BENCHMARK(mac_chacha20poly1305_aead)
    ->Name("mac/93_bytes/chacha20poly1305_aead")
    ->Apply(add_statistics);
BENCHMARK(mac_aes256gcm_aead)->Name("mac/93_bytes/aes256gcm_aead")->Apply(add_statistics);
BENCHMARK(mac_siphash128)->Name("mac/93_bytes/siphash128")->Apply(add_statistics);
BENCHMARK(mac_hmac_sha256)->Name("mac/93_bytes/hmac_sha256")->Apply(add_statistics);
BENCHMARK(mac_hmac_sha256_unprepared)
    ->Name("mac/93_bytes/hmac_sha256_unprepared")
    ->Apply(add_statistics);

BENCHMARK(codec_splitloop<true>)->Name("codec_mac/sample/splitloop")->Apply(add_statistics);
BENCHMARK(codec_hmac_sha256<true>)->Name("codec_mac/sample/hmac_sha256")->Apply(add_statistics);
BENCHMARK(codec_memcpy<true>)->Name("codec_mac/sample/memcpy")->Apply(add_statistics);
BENCHMARK(codec_splitloop<false>)->Name("codec_mac/model_term/splitloop")->Apply(add_statistics);
BENCHMARK(codec_hmac_sha256<false>)
    ->Name("codec_mac/model_term/hmac_sha256")
    ->Apply(add_statistics);
BENCHMARK(codec_memcpy<false>)->Name("codec_mac/model_term/memcpy")->Apply(add_statistics);

}  // namespace
}  // namespace splitloop::bench

int main(int argc, char** argv) {
  return splitloop::bench::run_benchmarks(argc, argv, "hmac_sha256");
}
