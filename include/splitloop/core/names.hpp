#pragma once
// One name table per enum: the words a file, a flag, a report and a summary
// use for its values, kept in one place so that parsing, printing and the
// lists of choices in messages can never disagree.
//
//   inline constexpr Names<Placement, 3> kPlacementNames{{
//       {Placement::kLocal, "local"}, {Placement::kCentral, "central"}, ...}};
//   name_of(kPlacementNames, p)             -> "central"
//   value_of(kPlacementNames, "split")      -> Placement::kSplit (or nullopt)
//   choices(kPlacementNames)                -> "local, central or split"

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace splitloop {

template <typename E, std::size_t N>
using Names = std::array<std::pair<E, std::string_view>, N>;

/// The word for `e`; "?" for a value the table lacks (a bug a test catches).
template <typename E, std::size_t N>
constexpr std::string_view name_of(const Names<E, N>& table, E e) noexcept {
  for (const auto& [value, name] : table)
    if (value == e) return name;
  return "?";
}

/// The value a word names, or nullopt.
template <typename E, std::size_t N>
constexpr std::optional<E> value_of(const Names<E, N>& table, std::string_view word) noexcept {
  for (const auto& [value, name] : table)
    if (name == word) return value;
  return std::nullopt;
}

/// Every word, in the table's order.
template <typename E, std::size_t N>
std::vector<std::string> names(const Names<E, N>& table) {
  std::vector<std::string> out;
  out.reserve(N);
  for (const auto& entry : table) out.emplace_back(entry.second);
  return out;
}

/// "a, b or c": the words as a message lists them.
inline std::string one_of(const std::vector<std::string>& words) {
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (i) out += i + 1 == words.size() ? " or " : ", ";
    out += words[i];
  }
  return out;
}

template <typename E, std::size_t N>
std::string choices(const Names<E, N>& table) {
  return one_of(names(table));
}

}  // namespace splitloop
