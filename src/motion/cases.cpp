#include "splitloop/motion/cases.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>

#include "splitloop/core/csv.hpp"
#include "splitloop/core/error.hpp"

namespace splitloop::motion {
namespace {

constexpr std::array<std::string_view, 8> kFamilies = {"q0", "v0",   "a0",   "q1",
                                                       "v1", "vmax", "amax", "jmax"};

/// "q0_3" -> family 0, joint 3 (1-based); false for anything else.
bool column_name(std::string_view name, int& family, int& joint) {
  const std::size_t us = name.rfind('_');
  if (us == std::string_view::npos) return false;
  const std::string_view head = name.substr(0, us), index = name.substr(us + 1);
  family = -1;
  for (std::size_t f = 0; f < kFamilies.size(); ++f)
    if (kFamilies[f] == head) family = static_cast<int>(f);
  if (family < 0 || index.empty()) return false;
  const auto r = std::from_chars(index.data(), index.data() + index.size(), joint);
  return r.ec == std::errc() && r.ptr == index.data() + index.size() && joint >= 1;
}

std::string columns_expected() {
  std::string s;
  for (std::size_t f = 0; f < kFamilies.size(); ++f) s += cat(f ? ", " : "", kFamilies[f], "_i");
  return s;
}

}  // namespace

std::vector<Case> parse_cases(std::string_view text, std::string_view where) {
  std::vector<Case> cases;
  std::vector<std::pair<int, int>> columns;  // (family, joint - 1) per column
  int n = 0;
  bool header = false;
  csv::for_each_line(text, [&](int line_no, std::string_view line) {
    const auto fields = csv::fields(line);
    const std::string at = cat(where, ":", line_no);
    if (!header) {
      std::map<std::pair<int, int>, std::string> seen;
      for (const auto& f : fields) {
        int family = 0, joint = 0;
        if (!column_name(f, family, joint))
          throw Error(expected_found(cat(at, ": column '", f, "'"),
                                     cat("one of ", columns_expected(), " (i = 1, 2, ...)"),
                                     "another name"));
        if (joint > kMaxJoints)
          throw Error(expected_found(cat(at, ": column '", f, "'"), cat("joints 1..", kMaxJoints),
                                     cat("joint ", joint)));
        if (!seen.emplace(std::pair{family, joint - 1}, std::string(f)).second)
          throw Error(cat(at, ": column '", f, "' appears twice"));
        columns.emplace_back(family, joint - 1);
        n = std::max(n, joint);
      }
      std::string missing;
      for (int i = 0; i < n; ++i)
        for (std::size_t f = 0; f < kFamilies.size(); ++f)
          if (!seen.count({static_cast<int>(f), i}))
            missing += cat(missing.empty() ? "" : ", ", kFamilies[f], "_", i + 1);
      if (!missing.empty())
        throw Error(expected_found(cat(at, ": the header"),
                                   cat("every one of ", columns_expected(), " for i = 1..", n),
                                   cat("no ", missing)));
      header = true;
      return;
    }
    if (fields.size() != columns.size())
      throw Error(expected_found(at, cat(columns.size(), " values (one per column of the header)"),
                                 cat(fields.size())));
    Case c;
    for (Vec* v : {&c.from.q, &c.from.v, &c.from.a, &c.to.q, &c.to.v, &c.limits.velocity,
                   &c.limits.acceleration, &c.limits.jerk})
      v->setZero(n);
    std::array<Vec*, 8> family_vec = {&c.from.q,
                                      &c.from.v,
                                      &c.from.a,
                                      &c.to.q,
                                      &c.to.v,
                                      &c.limits.velocity,
                                      &c.limits.acceleration,
                                      &c.limits.jerk};
    for (std::size_t k = 0; k < fields.size(); ++k) {
      double x = 0.0;
      if (!csv::number(fields[k], x))
        throw Error(expected_found(
            cat(at, ": column ", kFamilies[static_cast<std::size_t>(columns[k].first)], "_",
                columns[k].second + 1),
            "a number", fields[k].empty() ? std::string("nothing") : cat("'", fields[k], "'")));
      (*family_vec[static_cast<std::size_t>(columns[k].first)])[columns[k].second] = x;
    }
    cases.push_back(std::move(c));
  });
  if (!header)
    throw Error(expected_found(cat(where), cat("a header row naming ", columns_expected()),
                               "an empty file"));
  return cases;
}

std::vector<Case> read_cases(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(cat("cannot read the cases file '", path, "'"));
  std::ostringstream text;
  text << in.rdbuf();
  return parse_cases(text.str(), path);
}

void write_profile_csv(const Trajectory& trajectory, double dt, std::ostream& out, long max_rows) {
  const double T = trajectory.duration();
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw Error(expected_found("the profile's sample time", "a number > 0 [s]", shortest(dt)));
  const double rows = std::floor(T / dt) + 2;
  if (rows > static_cast<double>(max_rows))
    throw Error(expected_found("the profile's sample time",
                               cat("at most ", max_rows, " rows over the ", T, " s motion"),
                               cat(shortest(dt), " s: ", static_cast<long>(rows), " rows")));
  const int n = trajectory.size();
  out << "t";
  for (const char* f : {"q", "v", "a", "j"})
    for (int i = 1; i <= n; ++i) out << ',' << f << '_' << i;
  out << '\n';
  Vec q, v, a, j;
  auto row = [&](double t) {
    trajectory.sample(t, q, v, a, j);
    out << shortest(t);
    for (const Vec* x : {&q, &v, &a, &j})
      for (int i = 0; i < n; ++i) out << ',' << shortest((*x)[i]);
    out << '\n';
  };
  const long steps = static_cast<long>(std::floor(T / dt));
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (t >= T - 1e-12 * dt) break;
    row(t);
  }
  row(T);
}

}  // namespace splitloop::motion
