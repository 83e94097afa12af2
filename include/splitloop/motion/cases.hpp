#pragma once
// Motion-planning cases in files (`splitloop plan --cases`, docs/motion.md):
// one case per CSV row, and a planned profile as CSV samples.
//
// A cases file has a header row naming its columns, in any order, for
// joints i = 1..n (the same n on every row):
//   q0_i, v0_i, a0_i    the start state
//   q1_i, v1_i          the target (acceleration 0)
//   vmax_i, amax_i, jmax_i  the limits
// Values are numbers (nan and inf are read, and plan() refuses them by
// status); blank lines and lines starting with '#' are skipped.

#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "splitloop/motion/otg.hpp"

namespace splitloop::motion {

struct Case {
  State from;
  Target to;
  Limits limits;
};

/// The cases in CSV text; `where` names it in errors ("cases.csv"). Throws
/// splitloop::Error naming the line and the column for a missing, unknown or
/// repeated column, a row of the wrong length or a value that is not a number.
std::vector<Case> parse_cases(std::string_view text, std::string_view where);
/// The cases in a file (parse_cases on its content).
std::vector<Case> read_cases(const std::string& path);

/// Writes `t, q_i, v_i, a_i, j_i` every `dt` seconds from 0 to the duration,
/// the last row exactly at the duration. Throws splitloop::Error when dt is
/// not positive or would make more than `max_rows` rows.
void write_profile_csv(const Trajectory& trajectory, double dt, std::ostream& out,
                       long max_rows = 10'000'000);

}  // namespace splitloop::motion
