#pragma once
// Errors raised while setting things up (loading files, validating
// configuration). Never thrown from a real-time path: those return a Status.
//
// Messages follow one shape: where (file, element, key), what was expected,
// what was found.

#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace splitloop {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// Builds "<where>: expected <expected>, found <found>".
inline std::string expected_found(std::string_view where, std::string_view expected,
                                  std::string_view found) {
  std::string s;
  s.reserve(where.size() + expected.size() + found.size() + 24);
  s.append(where).append(": expected ").append(expected).append(", found ").append(found);
  return s;
}

/// Formats any streamable values into one string (setup paths only).
template <typename... Args>
std::string cat(const Args&... args) {
  std::ostringstream os;
  os.precision(17);
  (os << ... << args);
  return os.str();
}

}  // namespace splitloop
