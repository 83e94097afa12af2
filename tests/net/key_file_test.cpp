// Key files: created with mode 0600 from the system's random source, read
// back, and refused when readable by others, malformed or missing.

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "splitloop/core/error.hpp"
#include "splitloop/net/auth.hpp"
#include "support/test_support.hpp"

namespace splitloop::net {
namespace {

using ::testing::HasSubstr;

std::string temp(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove(p);
  return p.string();
}

std::string error_of(const std::string& path) {
  return test::error_of([&] { (void)load_key_file(path); });
}

TEST(KeyFile, WrittenPrivateAndReadBack) {
  const std::string path = temp("key_ok");
  write_key_file(path);
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const MacKey k = load_key_file(path);
  EXPECT_TRUE(k.present);
  const std::string other = temp("key_ok2");
  write_key_file(other);
  EXPECT_NE(load_key_file(other).bytes, k.bytes);  // random, not fixed
  EXPECT_THROW(write_key_file(path), Error);       // never overwrites
  std::filesystem::remove(path);
  std::filesystem::remove(other);
}

TEST(KeyFile, RefusesOpenPermissions) {
  const std::string path = temp("key_open");
  write_key_file(path);
  ::chmod(path.c_str(), 0644);
  EXPECT_THAT(error_of(path),
              AllOf(HasSubstr("permissions"), HasSubstr("0644"), HasSubstr("chmod 600")));
  std::filesystem::remove(path);
}

TEST(KeyFile, RefusesMalformedAndMissing) {
  const std::string path = temp("key_bad");
  std::ofstream(path) << "not a key\n";
  ::chmod(path.c_str(), 0600);
  EXPECT_THAT(error_of(path), HasSubstr("64 hexadecimal characters"));
  std::ofstream(path) << std::string(64, 'z') << "\n";
  EXPECT_THAT(error_of(path), HasSubstr("hexadecimal"));
  std::filesystem::remove(path);
  EXPECT_THAT(error_of(path), HasSubstr("No such file"));
}

TEST(KeyFile, RefusesEveryMalformedContent) {
  const std::string path = temp("key_class");
  const std::string hex64 = std::string(63, 'a') + "b";
  for (const std::string& text :
       {std::string(""), std::string("\n"), hex64.substr(0, 63), hex64 + "c", hex64 + " " + hex64,
        std::string(" ") + hex64, hex64.substr(0, 62) + "g0", hex64.substr(0, 62) + "\x00a",
        hex64.substr(0, 32) + ":" + hex64.substr(33), std::string(5000, 'a')}) {
    std::filesystem::remove(path);
    {
      std::ofstream f(path, std::ios::binary);
      f << text;
    }
    ::chmod(path.c_str(), 0600);
    const std::string msg = error_of(path);
    EXPECT_THAT(msg, HasSubstr(path)) << "accepted: '" << text << "'";
    EXPECT_THAT(msg, HasSubstr("expected 64 hexadecimal characters")) << msg;
  }
  std::filesystem::remove(path);
  std::filesystem::create_directories(path);
  EXPECT_THAT(error_of(path), HasSubstr("not a regular file"));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace splitloop::net
