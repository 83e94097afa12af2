#pragma once
// Per-joint values from the command line (`model --q`, `move --to`): each a
// bare number, in degrees with --deg (a prismatic joint's then needs its
// unit) and in rad or m without, or a value with its unit ("-80mm", "30deg",
// "0.1m"): dynamics/units.hpp, the rule the scenario files follow too.

#include <string>
#include <vector>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/units.hpp"

namespace splitloop::app {

/// The values in SI, one per joint of `types`; `names` (optional) name the
/// joints in messages. Throws splitloop::Error naming the flag, the joint and
/// what was expected.
inline Vec joint_arguments(const std::vector<std::string>& values,
                           const std::vector<dynamics::JointType>& types, dynamics::Dim dim,
                           bool degrees, const std::string& flag,
                           const std::vector<std::string>& names = {},
                           const std::string& whose = "") {
  const int n = static_cast<int>(types.size());
  if (static_cast<int>(values.size()) != n)
    throw Error(
        expected_found(flag, cat(n, " values (one per joint", whose, ")"), cat(values.size())));
  Vec out(n);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    std::string error;
    const auto si =
        dynamics::parse_value(values[k], types[k], dim,
                              degrees ? dynamics::Plain::kDegrees : dynamics::Plain::kSi, error);
    if (!si)
      throw Error(cat(flag, "[", i + 1, "] (joint ", i + 1,
                      names.empty() ? std::string() : cat(", '", names[k], "'"), "): ", error));
    out[i] = *si;
  }
  return out;
}

}  // namespace splitloop::app
