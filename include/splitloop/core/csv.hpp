#pragma once
// The small pieces every CSV reader of ours shares (cases files, waypoints):
// one line cut into trimmed fields, a field read as a number, and the lines
// of a text with their numbers, skipping blank lines and '#' comments.

#include <charconv>
#include <string_view>
#include <vector>

namespace splitloop::csv {

/// `s` without leading and trailing blanks (and a trailing '\r').
inline std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

/// The comma-separated fields of one line, each trimmed.
inline std::vector<std::string_view> fields(std::string_view line) {
  std::vector<std::string_view> out;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(
        trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

/// The whole field as a number (a leading '+' allowed; "nan" and "inf" read
/// as such): false for an empty field or anything else.
inline bool number(std::string_view s, double& x) noexcept {
  if (s.empty()) return false;
  const char* begin = s.data() + (s.front() == '+' ? 1 : 0);
  const auto r = std::from_chars(begin, s.data() + s.size(), x);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

/// Calls `line(number, text)` for every line that is neither blank nor a
/// '#' comment, the text trimmed, the number from 1.
template <typename OnLine>
void for_each_line(std::string_view text, OnLine&& line) {
  int number = 0;
  for (std::size_t pos = 0; pos <= text.size();) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view l =
        trim(text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos));
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++number;
    if (!l.empty() && l.front() != '#') line(number, l);
  }
}

}  // namespace splitloop::csv
