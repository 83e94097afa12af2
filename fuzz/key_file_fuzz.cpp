// Key file contents (written with mode 0600): refused or read as 32 bytes.
#include <fcntl.h>

#include <cstdlib>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace splitloop;
  static const std::string path = fuzz::scratch() + "/fuzzed.key";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd < 0) std::abort();
  if (::write(fd, data, size) != static_cast<ssize_t>(size)) std::abort();
  ::close(fd);
  fuzz::refusals_only([&] {
    const net::MacKey k = net::load_key_file(path);
    if (!k.present) std::abort();
  });
  return 0;
}
