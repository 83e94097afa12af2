// Codec + MAC per datagram, both directions, for the 3-joint sample (RC ->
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

struct Fixture {
  net::MacKey key;
  net::Header h;
  net::Sample sample{1, 12345, Vec3(0.1, -0.2, 0.3), Vec3(1.0, 2.0, -3.0)};
  net::Command command{net::CommandKind::kModelTerm, 1, 1, 12345, Vec3(100.0, -20.0, 3.0)};
  std::array<std::uint8_t, crypto_auth_hmacsha256_KEYBYTES> hmac_key{};
  Fixture() {
    net::crypto_init();
    net::random_bytes(key.bytes);
    key.present = true;
    randombytes_buf(hmac_key.data(), hmac_key.size());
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
    crypto_auth_hmacsha256(tag.data(), buf.data(), n, f.hmac_key.data());
    std::memcpy(buf.data() + n, tag.data(), 16);  // truncated to the same 16 bytes
    n += 16;
    net::Header d;
    net::decode_header({buf.data(), n - 16}, d);
    crypto_auth_hmacsha256(tag.data(), buf.data(), n - 16, f.hmac_key.data());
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
