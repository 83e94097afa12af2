#pragma once
// One table per counters struct: each counter's name, unit, help and member,
// declared beside the struct (`CounterTable<S>`). Everything that shows
// counters reads the tables and nothing else: the live figures
// (runtime/telemetry.hpp), Prometheus and the health (monitor/), summary.json
// and mc.json and the final print (results/). A new counter is its member and
// its row (docs/design.md, "Where to make a change").
//
//   struct MyCounters { std::uint64_t a = 0, b = 0; };
//   template <> struct CounterTable<MyCounters> {
//     static constexpr std::string_view group = "";  // "" or a JSON object's key
//     static constexpr std::array<CounterRow<MyCounters>, 2> rows{{
//         {"a", "periods", "Periods that ...", &MyCounters::a},
//         {"b", "samples", "Samples that ...", &MyCounters::b, CounterKind::kGauge}}};
//   };

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace splitloop {

enum class CounterKind : std::uint8_t {
  kCounter,  // only grows (Prometheus: <name>_total)
  kGauge,    // a state, 0 or more (Prometheus: <name>)
  kRefusal,  // a counter that is also a refusal: summed in refused_total, shown by reason
};

template <typename S>
struct CounterRow {
  /// snake_case, unique in its table: the key in summary.json / mc.json and
  /// the health, the base of the Prometheus name
  std::string_view name;
  std::string_view unit;  // what one count is: "periods", "datagrams", ...
  std::string_view help;  // one sentence: the Prometheus HELP, the docs' line
  std::uint64_t S::*member;
  CounterKind kind = CounterKind::kCounter;
};

/// Specialised beside each counters struct: `group` (where the counters go
/// in the JSON results and the prefix of their other names: "" at the top
/// level, "safety" for `safety.trips` and `safety_trips_total`) and `rows`.
template <typename S>
struct CounterTable;

template <typename S>
constexpr std::size_t counter_count() noexcept {
  return CounterTable<S>::rows.size();
}

/// f(row, value) for every counter of `s`, in the table's order.
template <typename S, typename F>
void for_each_counter(const S& s, F&& f) {
  for (const CounterRow<S>& row : CounterTable<S>::rows) f(row, s.*row.member);
}

/// The row of `member` in S's table (nullptr: not in it).
template <typename S>
constexpr const CounterRow<S>* counter_row(std::uint64_t S::*member) noexcept {
  for (const CounterRow<S>& row : CounterTable<S>::rows)
    if (row.member == member) return &row;
  return nullptr;
}

/// Whether every name of S's table is unique, snake_case and non-empty, and
/// every member appears once: what the tables' test checks of each.
template <typename S>
constexpr bool counter_table_well_formed() noexcept {
  const auto& rows = CounterTable<S>::rows;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].name.empty() || rows[i].unit.empty() || rows[i].help.empty()) return false;
    for (const char c : rows[i].name)
      if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
    for (std::size_t k = 0; k < i; ++k)
      if (rows[k].name == rows[i].name || rows[k].member == rows[i].member) return false;
  }
  return true;
}

}  // namespace splitloop
