#pragma once
// What the tests of the codec and of the keys share: bytes as hex, the
// test key (bytes 0..31) and the nonce 16..31 the golden values use.

#include <cstdint>
#include <span>
#include <string>

#include "splitloop/net/auth.hpp"
#include "splitloop/net/wire.hpp"

namespace splitloop::net::test_wire {

inline std::string hex(std::span<const std::uint8_t> b) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (std::uint8_t x : b) {
    s += d[x >> 4];
    s += d[x & 15];
  }
  return s;
}

inline MacKey test_key() {
  MacKey k;
  for (int i = 0; i < 32; ++i) k.bytes[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i);
  k.present = true;
  return k;
}

inline Nonce nonce_16_31() {
  Nonce n;
  for (int i = 0; i < 16; ++i) n[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(16 + i);
  return n;
}

}  // namespace splitloop::net::test_wire
