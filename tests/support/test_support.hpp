#pragma once
// Shared helpers for the tests: paths into the source tree, a printed random
// seed (override with SPLITLOOP_TEST_SEED to reproduce a failure), random
// joint states, relative errors.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "splitloop/core/error.hpp"
#include "splitloop/core/random.hpp"
#include "splitloop/core/status.hpp"
#include "splitloop/core/types.hpp"

namespace splitloop::test {

/// The message of the splitloop::Error that `call()` throws; "" if it throws
/// none (any other exception escapes and fails the test).
template <class Call>
std::string error_of(Call&& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

inline std::string source_path(const std::string& relative) {
  return std::string(SPLITLOOP_SOURCE_DIR) + "/" + relative;
}

/// A fresh folder under the temporary directory, named after `name` and
/// this process (removed and made again).
inline std::string temp_dir(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("splitloop_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

inline std::string robot_path(const std::string& name) {
  return source_path("config/robots/" + name);
}

/// The seed for randomized tests; printed so a failure can be replayed.
inline std::uint64_t test_seed() {
  std::uint64_t seed = 20261212;
  if (const char* env = std::getenv("SPLITLOOP_TEST_SEED")) seed = std::strtoull(env, nullptr, 10);
  ::testing::Test::RecordProperty("seed", std::to_string(seed));
  std::cout << "[ seed     ] SPLITLOOP_TEST_SEED=" << seed << "\n";
  return seed;
}

inline Vec random_vec(Rng& rng, int n, double lo, double hi) {
  Vec v(n);
  for (int i = 0; i < n; ++i) v[i] = rng.uniform(lo, hi);
  return v;
}

/// ||a - b||_inf / max(||b||_inf, floor)
template <typename A, typename B>
double rel_error(const A& a, const B& b, double floor = 1e-12) {
  const double denom = std::max(b.cwiseAbs().maxCoeff(), floor);
  return (a - b).cwiseAbs().maxCoeff() / denom;
}

}  // namespace splitloop::test

namespace splitloop {
/// Statuses print by name in failure messages.
inline void PrintTo(Status s, std::ostream* os) { *os << to_string(s); }
}  // namespace splitloop

namespace splitloop::test {

/// Test-name generator for suites parameterised by a file path: the stem.
struct FileStemName {
  template <typename Info>
  std::string operator()(const Info& param_info) const {
    std::string s = param_info.param;
    s = s.substr(s.rfind('/') + 1);
    s = s.substr(0, s.find('.'));
    for (char& ch : s)
      if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    return s;
  }
};

}  // namespace splitloop::test
