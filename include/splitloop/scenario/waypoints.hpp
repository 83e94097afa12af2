#pragma once
// The waypoints file of `reference.type: trajectory` (docs/scenarios.md):
// a CSV whose header names an optional `t` column [s] and one column per
// joint, `q_1`..`q_n` or the URDF's joint names, in any order; values in
// rad (revolute) or m (prismatic). Blank lines and lines starting with '#'
// are skipped.

#include <string>
#include <string_view>
#include <vector>

namespace splitloop::scenario {

struct Waypoints {
  std::vector<double> q;   // row-major, rows x n, in the joints' order
  std::vector<double> t;   // one per row, or empty (no `t` column)
  std::vector<int> lines;  // the file's line of each row (messages)
  std::size_t rows() const noexcept;
  int n = 0;
};

/// Parses CSV text; `where` names it in errors; `joint_names` are the
/// model's. Throws splitloop::Error naming the line and column of what is
/// wrong: an unknown, missing or repeated column, a row of the wrong length,
/// a value that is not a finite number, no waypoint at all.
Waypoints parse_waypoints(std::string_view text, const std::string& where,
                          const std::vector<std::string>& joint_names);
/// The same for a file.
Waypoints read_waypoints(const std::string& path, const std::vector<std::string>& joint_names);

}  // namespace splitloop::scenario
