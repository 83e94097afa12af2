#include "splitloop/scenario/waypoints.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "splitloop/core/csv.hpp"
#include "splitloop/core/error.hpp"

namespace splitloop::scenario {
namespace {

/// A finite number only: a waypoint is a place.
bool number(std::string_view s, double& x) { return csv::number(s, x) && std::isfinite(x); }

/// The joint a column names (q_i, 1-based, or a joint's name), -1 for `t`, -2 for neither.
int column_joint(std::string_view name, const std::vector<std::string>& joints) {
  if (name == "t") return -1;
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (name == joints[i]) return static_cast<int>(i);
  if (name.size() > 2 && name.substr(0, 2) == "q_") {
    int i = 0;
    const auto r = std::from_chars(name.data() + 2, name.data() + name.size(), i);
    if (r.ec == std::errc() && r.ptr == name.data() + name.size() && i >= 1 &&
        i <= static_cast<int>(joints.size()))
      return i - 1;
  }
  return -2;
}

}  // namespace

std::size_t Waypoints::rows() const noexcept {
  return n > 0 ? q.size() / static_cast<std::size_t>(n) : 0;
}

Waypoints parse_waypoints(std::string_view text, const std::string& where,
                          const std::vector<std::string>& joints) {
  const int n = static_cast<int>(joints.size());
  Waypoints w;
  w.n = n;
  std::vector<int> columns;  // the joint of each column (-1: t)
  bool header = false, has_t = false;
  std::string names;
  for (int i = 0; i < n; ++i) names += cat(i ? ", " : "", "q_", i + 1);
  csv::for_each_line(text, [&](int line_no, std::string_view line) {
    const auto fields = csv::fields(line);
    const std::string at = cat(where, ":", line_no);
    if (!header) {
      std::vector<bool> seen(static_cast<std::size_t>(n), false);
      for (const auto& f : fields) {
        const int j = column_joint(f, joints);
        if (j == -2)
          throw Error(expected_found(cat(at, ": column '", f, "'"),
                                     cat("t or a joint: ", names, " (or the URDF's joint names)"),
                                     "another name"));
        if (j == -1) {
          if (has_t) throw Error(cat(at, ": column 't' appears twice"));
          has_t = true;
        } else {
          if (seen[static_cast<std::size_t>(j)])
            throw Error(cat(at, ": joint ", j + 1, " ('", joints[static_cast<std::size_t>(j)],
                            "') has two columns"));
          seen[static_cast<std::size_t>(j)] = true;
        }
        columns.push_back(j);
      }
      std::string missing;
      for (int i = 0; i < n; ++i)
        if (!seen[static_cast<std::size_t>(i)])
          missing += cat(missing.empty() ? "" : ", ", "q_", i + 1, " ('",
                         joints[static_cast<std::size_t>(i)], "')");
      if (!missing.empty())
        throw Error(expected_found(cat(at, ": the header"),
                                   cat("a column for every joint (", names, ")"),
                                   cat("none for ", missing)));
      header = true;
      return;
    }
    if (fields.size() != columns.size())
      throw Error(expected_found(at, cat(columns.size(), " values (one per column of the header)"),
                                 cat(fields.size())));
    const std::size_t row = w.rows();
    w.q.resize(w.q.size() + static_cast<std::size_t>(n));
    w.lines.push_back(line_no);
    for (std::size_t k = 0; k < fields.size(); ++k) {
      double x = 0.0;
      const std::string column = columns[k] < 0 ? std::string("t") : cat("q_", columns[k] + 1);
      if (!number(fields[k], x))
        throw Error(
            expected_found(cat(at, ": column ", column), "a finite number",
                           fields[k].empty() ? std::string("nothing") : cat("'", fields[k], "'")));
      if (columns[k] < 0)
        w.t.push_back(x);
      else
        w.q[row * static_cast<std::size_t>(n) + static_cast<std::size_t>(columns[k])] = x;
    }
  });
  if (!header)
    throw Error(
        expected_found(where, cat("a header row: t (optional) and ", names), "an empty file"));
  if (w.rows() == 0)
    throw Error(expected_found(where, "at least one waypoint after the header", "none"));
  return w;
}

Waypoints read_waypoints(const std::string& path, const std::vector<std::string>& joints) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(cat("cannot read the waypoints file '", path, "'"));
  std::ostringstream text;
  text << in.rdbuf();
  return parse_waypoints(text.str(), path, joints);
}

}  // namespace splitloop::scenario
