// log.csv written and read back (results/outputs.hpp): one row per log
// sample, each block of joint columns in its joint's unit.

#include "splitloop/results/outputs.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <unordered_set>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/units.hpp"
#include "splitloop/scenario/paths.hpp"

namespace splitloop::results {

void write_file(const std::string& path, const std::string& text) {
  scenario::prepare_output_file(path);
  std::ofstream f(path, std::ios::binary);
  if (!f) throw Error(cat("cannot write '", path, "': ", std::strerror(errno)));
  f << text;
  if (!f) throw Error(cat("cannot write '", path, "': ", std::strerror(errno)));
}

void make_dirs(const std::string& path) { scenario::prepare_output_folder(path); }

std::vector<LogColumn> log_columns(const node::RunLog& log) {
  const int n = log.n;
  const std::size_t rows = log.rows(), cells = rows * static_cast<std::size_t>(n);
  std::vector<LogColumn> out;
  out.push_back({"t", log.t.data(), 1, {}, true});
  const auto block = [&](const char* name, const std::vector<double>& v) {
    for (int i = 0; i < n; ++i)
      out.push_back({cat(name, "_", i + 1), v.data() + i, static_cast<std::size_t>(n), {}, false});
  };
  block("qd", log.qd);
  block("q", log.q);
  if (log.qm.size() == cells) block("qm", log.qm);  // the optional blocks only when held
  // the error in the joint's display unit, which its name says: e_deg_i, e_mm_i
  const Vec scale = display_scale(log);
  for (int i = 0; i < n; ++i) {
    LogColumn c{cat("e_", dynamics::display_name(joint_type(log, i)), "_", i + 1), nullptr, 1,
                std::vector<double>(rows), false};
    for (std::size_t k = 0; k < rows; ++k)
      c.computed[k] = (log.qd[k * n + i] - log.q[k * n + i]) * scale[i];
    out.push_back(std::move(c));
  }
  block("u", log.u);
  if (log.tau.size() == cells) block("tau", log.tau);
  block("s", log.s);
  block("y", log.y);
  out.push_back({"age_ms", log.age_ms.data(), 1, {}, true});
  return out;
}

void write_csv(const std::string& path, const node::RunLog& log) {
  scenario::prepare_output_file(path);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw Error(cat("cannot write '", path, "': ", std::strerror(errno)));
  const std::vector<LogColumn> columns = log_columns(log);
  std::string header;
  for (const LogColumn& c : columns) header += (header.empty() ? "" : ",") + c.name;
  header += "\n";
  std::fputs(header.c_str(), f);
  char buf[64];
  std::string line;
  for (std::size_t k = 0; k < log.rows(); ++k) {
    line.clear();
    for (std::size_t c = 0; c < columns.size(); ++c) {
      std::snprintf(buf, sizeof buf, columns[c].time_like ? "%s%.4f" : "%s%.9g", c ? "," : "",
                    columns[c].at(k));
      line += buf;
    }
    line += '\n';
    std::fputs(line.c_str(), f);
  }
  if (std::fclose(f) != 0) throw Error(cat("cannot write '", path, "': ", std::strerror(errno)));
}

Table read_table(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(cat("cannot read '", path, "': ", std::strerror(errno)));
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (!ec && bytes > kMaxTableBytes)
    throw Error(expected_found(path, cat("a CSV file of at most ", kMaxTableBytes >> 20, " MiB"),
                               cat(bytes >> 20, " MiB")));
  Table table;
  table.file = path;
  std::string line;
  if (!std::getline(f, line) || line.empty())
    throw Error(expected_found(path + ":1", "a header of column names (t,...)", "nothing"));
  if (!line.empty() && line.back() == '\r') line.pop_back();
  std::unordered_set<std::string> seen;
  for (std::size_t at = 0;;) {
    const std::size_t comma = line.find(',', at);
    std::string name = line.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    if (name.empty()) throw Error(expected_found(path + ":1", "column names", "an empty name"));
    if (table.names.size() == kMaxTableColumns)
      throw Error(
          expected_found(path + ":1", cat("at most ", kMaxTableColumns, " columns"), "more"));
    if (!seen.insert(name).second)
      throw Error(expected_found(path + ":1", "unique column names", cat("'", name, "' twice")));
    table.names.push_back(std::move(name));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  const std::size_t columns = table.names.size();
  table.columns.resize(columns);
  std::vector<double> row;
  for (int number = 2; std::getline(f, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    row.clear();
    const char* p = line.c_str();
    while (true) {
      char* end = nullptr;
      row.push_back(std::strtod(p, &end));
      if (end == p)
        throw Error(
            expected_found(cat(path, ":", number, ": column ", row.size(), " (",
                               row.size() <= columns ? table.names[row.size() - 1] : "extra", ")"),
                           "a number", cat("'", std::string(p).substr(0, 20), "'")));
      if (*end == '\0') break;
      if (*end != ',')
        throw Error(
            expected_found(cat(path, ":", number), "comma-separated numbers", cat("'", *end, "'")));
      p = end + 1;
    }
    if (row.size() != columns)
      throw Error(
          expected_found(cat(path, ":", number), cat(columns, " columns"), cat(row.size())));
    for (std::size_t c = 0; c < columns; ++c) table.columns[c].push_back(row[c]);
  }
  return table;
}

int Table::find(const std::string& name) const noexcept {
  for (std::size_t c = 0; c < names.size(); ++c)
    if (names[c] == name) return static_cast<int>(c);
  return -1;
}

int Table::joints(const std::string& block) const noexcept {
  int n = 0;
  while (n < kMaxJoints && find(cat(block, "_", n + 1)) >= 0) ++n;
  return n;
}

bool Table::block(const std::string& name, int n, std::vector<double>& out) const {
  std::vector<int> cols;
  for (int i = 1; i <= n; ++i) {
    const int c = find(cat(name, "_", i));
    if (c < 0) {
      if (i == 1) return false;
      throw Error(expected_found(file + ":1", cat("columns ", name, "_1 to ", name, "_", n),
                                 cat("no ", name, "_", i)));
    }
    cols.push_back(c);
  }
  const std::size_t rows = this->rows();
  out.resize(rows * static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < rows; ++k)
    for (int i = 0; i < n; ++i)
      out[k * static_cast<std::size_t>(n) + static_cast<std::size_t>(i)] =
          columns[static_cast<std::size_t>(cols[static_cast<std::size_t>(i)])][k];
  return true;
}

node::RunLog read_csv(const std::string& path) {
  const Table table = read_table(path);
  node::RunLog log;
  log.n = table.joints("q");
  if (table.find("t") != 0 || log.n == 0)
    throw Error(
        expected_found(path + ":1", "a splitloop log header (t, qd_i, q_i, u_i, ...)",
                       cat("'", table.names.front(), table.names.size() > 1 ? ",...'" : "'")));
  const std::size_t rows = table.rows();
  const std::size_t cells = rows * static_cast<std::size_t>(log.n);
  log.t = table.columns[0];
  for (auto [name, v] : {std::pair{"qd", &log.qd}, std::pair{"u", &log.u}})
    if (!table.block(name, log.n, *v))
      throw Error(
          expected_found(path + ":1", cat("columns ", name, "_1 to ", name, "_", log.n), "none"));
  table.block("q", log.n, log.q);
  table.block("qm", log.n, log.qm);
  table.block("tau", log.n, log.tau);
  for (auto* v : {&log.s, &log.y})
    if (!table.block(v == &log.s ? "s" : "y", log.n, *v))
      v->assign(cells, std::numeric_limits<double>::quiet_NaN());
  // a prismatic joint's error column is in mm (e_mm_i): its type
  for (int i = 1; i <= log.n; ++i)
    if (table.find(cat("e_mm_", i)) >= 0) {
      log.types.assign(static_cast<std::size_t>(log.n), dynamics::JointType::kRevolute);
      break;
    }
  if (!log.types.empty())
    for (int i = 1; i <= log.n; ++i)
      if (table.find(cat("e_mm_", i)) >= 0)
        log.types[static_cast<std::size_t>(i - 1)] = dynamics::JointType::kPrismatic;
  const int age = table.find("age_ms");
  if (age >= 0)
    log.age_ms = table.columns[static_cast<std::size_t>(age)];
  else
    log.age_ms.assign(rows, -1.0);
  return log;
}

}  // namespace splitloop::results
