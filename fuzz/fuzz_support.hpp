#pragma once
// Shared by the fuzz targets: a scratch folder with a private key and a
// scenario for the configuration loaders to refer to, and the rule that a
// parser may refuse its input only with splitloop::Error (anything else
// escaping is a finding: libFuzzer reports it as a crash).

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "splitloop/core/error.hpp"
#include "splitloop/net/auth.hpp"

namespace splitloop::fuzz {

/// A folder of this process with `robot.key` (mode 0600) and `scenario.yaml`
/// (the split sinusoid, its robot given by absolute path).
inline const std::string& scratch() {
  static const std::string dir = [] {
    const std::string d =
        (std::filesystem::temp_directory_path() / ("splitloop_fuzz_" + std::to_string(::getpid())))
            .string();
    std::filesystem::create_directories(d);
    net::crypto_init();
    if (!std::filesystem::exists(d + "/robot.key")) net::write_key_file(d + "/robot.key");
    std::ofstream(d + "/scenario.yaml")
        << "robot: {urdf: " SPLITLOOP_SOURCE_DIR "/config/robots/smart3s2_planar.urdf}\n"
        << "placement: split\nnetwork: {t_max_ms: 30}\nduration_s: 2\nsettling_s: 1\n";
    return d;
  }();
  return dir;
}

inline std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// Runs `parse`; a splitloop::Error is a refusal, the expected outcome for
/// most inputs. Any other exception propagates (a finding).
template <typename Parse>
void refusals_only(Parse&& parse) {
  try {
    parse();
  } catch (const Error&) {
  }
}

}  // namespace splitloop::fuzz
