#pragma once
// Errors raised while setting things up (loading files, validating
// configuration). Never thrown from a real-time path: those return a Status.
//
// Messages follow one shape: where (file, element, key), what was expected,
// what was found.

#include <charconv>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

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

/// The shortest text that reads back as exactly `x` (0.00081, not
/// 0.00080999999999999996): how every message prints a number.
inline std::string shortest(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

namespace detail {
template <typename T>
void put(std::ostringstream& os, const T& x) {
  if constexpr (std::is_floating_point_v<T>)
    os << shortest(static_cast<double>(x));
  else
    os << x;
}
}  // namespace detail

/// Formats any streamable values into one string (setup paths only);
/// floating-point values in their shortest exact form.
template <typename... Args>
std::string cat(const Args&... args) {
  std::ostringstream os;
  (detail::put(os, args), ...);
  return os.str();
}

}  // namespace splitloop
