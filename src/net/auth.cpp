#include "splitloop/net/auth.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "splitloop/core/error.hpp"

namespace splitloop::net {
namespace {

MacKey derive(const MacKey& psk, std::span<const std::uint8_t> context) noexcept {
  MacKey k;
  crypto_generichash(k.bytes.data(), k.bytes.size(), context.data(), context.size(),
                     psk.bytes.data(), psk.bytes.size());
  k.present = true;
  prepare_mac(k);
  return k;
}

void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_u64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace

void crypto_init() {
  if (sodium_init() < 0) throw Error("libsodium could not be initialised");
}

MacKey load_key_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw Error(cat("key file '", path, "': ", std::strerror(errno)));
  if (!S_ISREG(st.st_mode)) throw Error(cat("key file '", path, "': not a regular file"));
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    throw Error(expected_found(cat("key file '", path, "' permissions"),
                               "0600 or stricter (only its owner may read a key)",
                               cat(mode, "; run: chmod 600 ", path)));
  }
  if (st.st_size > 1024)
    throw Error(expected_found(cat("key file '", path, "'"), "64 hexadecimal characters (32 bytes)",
                               cat(st.st_size, " bytes")));
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  std::string text = ss.str();
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' '))
    text.pop_back();
  if (text.size() != 2 * kKeySize)
    throw Error(expected_found(cat("key file '", path, "'"), "64 hexadecimal characters (32 bytes)",
                               cat(text.size(), " characters")));
  MacKey key;
  std::size_t bin_len = 0;
  if (sodium_hex2bin(key.bytes.data(), key.bytes.size(), text.c_str(), text.size(), nullptr,
                     &bin_len, nullptr) != 0 ||
      bin_len != kKeySize)
    throw Error(expected_found(cat("key file '", path, "'"), "64 hexadecimal characters",
                               "other characters"));
  key.present = true;
  return key;
}

void write_key_file(const std::string& path) {
  crypto_init();
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) throw Error(cat("cannot create key file '", path, "': ", std::strerror(errno)));
  std::array<std::uint8_t, kKeySize> key;
  randombytes_buf(key.data(), key.size());
  char hex[2 * kKeySize + 1];
  sodium_bin2hex(hex, sizeof hex, key.data(), key.size());
  sodium_memzero(key.data(), key.size());
  std::string text = std::string(hex) + "\n";
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  sodium_memzero(hex, sizeof hex);
  ::close(fd);
  if (!ok) throw Error(cat("cannot write key file '", path, "'"));
}

void random_bytes(std::span<std::uint8_t> out) noexcept { randombytes_buf(out.data(), out.size()); }

std::uint64_t random_u64() noexcept {
  std::uint64_t v;
  randombytes_buf(&v, sizeof v);
  return v;
}

MacKey hello_key(const MacKey& psk, std::uint32_t robot_id) noexcept {
  std::uint8_t ctx[24] = "splitloop-v1-hello";
  put_u32(ctx + 19, robot_id);
  return derive(psk, ctx);
}

MacKey session_key(const MacKey& psk, std::uint32_t robot_id,
                   const std::array<std::uint8_t, kNonceSize>& rc_nonce,
                   const std::array<std::uint8_t, kNonceSize>& mc_nonce,
                   std::uint64_t session_id) noexcept {
  std::uint8_t ctx[21 + 4 + 2 * kNonceSize + 8] = "splitloop-v1-session";
  std::uint8_t* p = ctx + 21;
  put_u32(p, robot_id);
  std::memcpy(p + 4, rc_nonce.data(), kNonceSize);
  std::memcpy(p + 4 + kNonceSize, mc_nonce.data(), kNonceSize);
  put_u64(p + 4 + 2 * kNonceSize, session_id);
  return derive(psk, ctx);
}

MacKey goal_key(const MacKey& commander_key, std::uint32_t robot_id) noexcept {
  std::uint8_t ctx[23] = "splitloop-v1-goal";
  put_u32(ctx + 18, robot_id);
  return derive(commander_key, ctx);
}

ReplayWindow::Verdict ReplayWindow::check_and_mark(std::uint64_t seq) noexcept {
  if (!any_ || seq > highest_) {
    const std::uint64_t shift = any_ ? seq - highest_ : 64;
    bits_ = shift >= 64 ? 0 : bits_ << shift;
    bits_ |= 1;
    highest_ = seq;
    any_ = true;
    return Verdict::kFresh;
  }
  const std::uint64_t age = highest_ - seq;
  if (age >= 64) return Verdict::kTooOld;
  const std::uint64_t bit = std::uint64_t{1} << age;
  if (bits_ & bit) return Verdict::kReplay;
  bits_ |= bit;
  return Verdict::kLate;
}

}  // namespace splitloop::net
