#include "splitloop/scenario/yaml_reader.hpp"

#include <yaml-cpp/depthguard.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "splitloop/core/error.hpp"

namespace splitloop::scenario {
namespace {

std::string describe(const YAML::Node& v) {
  if (!v || v.IsNull()) return "nothing";
  if (v.IsScalar()) return cat("'", v.Scalar(), "'");
  if (v.IsSequence()) return cat("a list of ", v.size());
  if (v.IsMap()) return "a map";
  return "something else";
}

std::string join(const std::vector<std::string>& xs) {
  std::string out;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (i) out += i + 1 == xs.size() ? " or " : ", ";
    out += xs[i];
  }
  return out;
}

}  // namespace

YamlReader::YamlReader(const YAML::Node& node, std::string file, std::string path,
                       std::shared_ptr<const FlagOrigins> flags)
    : node_(node), file_(std::move(file)), path_(std::move(path)), flags_(std::move(flags)) {
  if (node_ && !node_.IsNull() && !node_.IsMap())
    throw Error(expected_found(where(""), "a map of keys", describe(node_)));
}

std::string YamlReader::full_key(const std::string& key) const {
  return path_.empty() ? key : (key.empty() ? path_ : path_ + "." + key);
}

std::string YamlReader::where(const std::string& key) const {
  const std::string full = full_key(key);
  // a value a --set gave (itself or a map around it) is named by its flag
  if (flags_ && !full.empty()) {
    for (std::string k = full; !k.empty();) {
      if (const auto it = flags_->find(k); it != flags_->end())
        return it->second + (k == full ? "" : ": " + full);
      const auto dot = k.rfind('.');
      k = dot == std::string::npos ? std::string() : k.substr(0, dot);
    }
    // a map a --set created on its way to a deeper key
    const auto below = flags_->lower_bound(full + ".");
    if (below != flags_->end() && below->first.compare(0, full.size() + 1, full + ".") == 0)
      return below->second + ": " + full;
  }
  const YAML::Node v = key.empty() ? YAML::Node(YAML::NodeType::Undefined) : find(key);
  const YAML::Mark mark = v ? v.Mark() : node_.Mark();
  std::string s = file_;
  if (mark.line >= 0) s += cat(":", mark.line + 1);
  if (!full.empty()) s += ": " + full;
  return s;
}

std::string nearest_key(const std::string& key, const std::vector<std::string>& known) {
  // Levenshtein distance, small strings only
  const auto distance = [](const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      std::size_t diag = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j) {
        const std::size_t up = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
        diag = up;
      }
    }
    return row[b.size()];
  };
  std::string best;
  std::size_t best_d = 3;  // at most two edits
  for (const std::string& k : known) {
    if (key.size() > 64 || k.size() > 64) continue;
    const std::size_t d = distance(key, k);
    const bool prefix = key.size() >= 3 && k.compare(0, key.size(), key) == 0;
    if (d < best_d || (prefix && best.empty())) {
      best = k;
      best_d = prefix ? std::min<std::size_t>(d, 2) : d;
    }
  }
  return best;
}

void YamlReader::known(std::initializer_list<const char*> keys) { known(keys, {}); }

void YamlReader::known(std::initializer_list<const char*> keys,
                       const std::vector<std::string>& more) {
  for (const char* k : keys) known_.insert(k);
  for (const std::string& k : more) known_.insert(k);
  if (!node_ || !node_.IsMap()) return;
  const std::vector<std::string> list(known_.begin(), known_.end());
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (known_.count(key)) continue;
    const std::string near = nearest_key(key, list);
    throw Error(expected_found(
        where(key), cat("one of the keys ", join(list)),
        cat("unknown key '", key, "'", near.empty() ? "" : cat(" (did you mean '", near, "'?)"))));
  }
}

YAML::Node YamlReader::find(const std::string& key) const {
  if (!node_ || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node& map = node_;  // const lookup: never inserts
  return map[key];
}

bool YamlReader::has(const std::string& key) const { return static_cast<bool>(find(key)); }

bool YamlReader::holds(const std::string& key, const std::string& word) const {
  const YAML::Node v = find(key);
  return v && v.IsScalar() && v.Scalar() == word;
}

double YamlReader::to_number(const YAML::Node& v, const std::string& key) const {
  if (!v.IsScalar()) throw Error(expected_found(where(key), "a number", describe(v)));
  const std::string& text = v.Scalar();
  std::size_t used = 0;
  double x = 0.0;
  try {
    x = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || !std::isfinite(x))
    throw Error(expected_found(where(key), "a finite number", describe(v)));
  return x;
}

void YamlReader::check_range(double x, const std::string& key, const Range& r) const {
  if (r.positive && !(x > 0.0)) throw Error(expected_found(where(key), "a number > 0", cat(x)));
  if (r.min && x < *r.min)
    throw Error(expected_found(where(key), cat("a number >= ", *r.min), cat(x)));
  if (r.max && x > *r.max)
    throw Error(expected_found(where(key), cat("a number <= ", *r.max), cat(x)));
}

double YamlReader::number(const std::string& key, double fallback, Range range) {
  read_.insert(key);
  const YAML::Node v = find(key);
  if (!v) return fallback;
  const double x = to_number(v, key);
  check_range(x, key, range);
  return x;
}

std::int64_t YamlReader::integer(const std::string& key, std::int64_t fallback, Range range) {
  read_.insert(key);
  const YAML::Node v = find(key);
  if (!v) return fallback;
  const double x = to_number(v, key);
  if (x != std::floor(x) || std::abs(x) > 9e15)
    throw Error(expected_found(where(key), "an integer", describe(v)));
  check_range(x, key, range);
  return static_cast<std::int64_t>(x);
}

bool YamlReader::boolean(const std::string& key, bool fallback) {
  read_.insert(key);
  const YAML::Node v = find(key);
  if (!v) return fallback;
  if (v.IsScalar()) {
    const std::string& t = v.Scalar();
    if (t == "true" || t == "yes" || t == "on") return true;
    if (t == "false" || t == "no" || t == "off") return false;
  }
  throw Error(expected_found(where(key), "true or false", describe(v)));
}

std::string YamlReader::string(const std::string& key, const std::string& fallback) {
  read_.insert(key);
  const YAML::Node v = find(key);
  if (!v) return fallback;
  if (!v.IsScalar()) throw Error(expected_found(where(key), "a string", describe(v)));
  return v.Scalar();
}

std::string YamlReader::choice(const std::string& key, const std::string& fallback,
                               const std::vector<std::string>& choices) {
  const std::string s = string(key, fallback);
  for (const auto& c : choices)
    if (s == c) return s;
  throw Error(expected_found(where(key), join(choices), cat("'", s, "'")));
}

Vec YamlReader::per_joint(const std::string& key, int n, const Vec& fallback, Range range,
                          double scale) {
  read_.insert(key);
  const YAML::Node v = find(key);
  if (!v) return fallback;
  Vec out(n);
  if (v.IsScalar()) {
    const double x = to_number(v, key);
    check_range(x, key, range);
    out.setConstant(x * scale);
    return out;
  }
  if (!v.IsSequence() || static_cast<int>(v.size()) != n)
    throw Error(expected_found(where(key), cat("one number or a list of ", n, " (one per joint)"),
                               describe(v)));
  for (int i = 0; i < n; ++i) {
    const double x = to_number(v[static_cast<std::size_t>(i)], cat(key, "[", i, "]"));
    check_range(x, cat(key, "[", i, "]"), range);
    out[i] = x * scale;
  }
  return out;
}

Vec YamlReader::joint_values(const std::string& key, const dynamics::Model& model,
                             dynamics::Dim dim, dynamics::Plain plain, const Vec& fallback,
                             Range range) {
  read_.insert(key);
  const YAML::Node v = find(key);
  if (!v) return fallback;
  const int n = model.nv();
  const std::vector<dynamics::JointType> types = dynamics::joint_types(model);
  const auto one = [&](const YAML::Node& x, int i, const std::string& at) {
    const std::string joint = cat(" (joint ", i + 1, ", '", model.joint(i).name, "')");
    if (!x.IsScalar())
      throw Error(
          expected_found(where(at) + joint, "a number or a value with its unit", describe(x)));
    std::string error;
    const std::optional<double> si =
        dynamics::parse_value(x.Scalar(), types[static_cast<std::size_t>(i)], dim, plain, error);
    if (!si) throw Error(cat(where(at), joint, ": ", error));
    check_range(*si, at, range);
    return *si;
  };
  Vec out(n);
  if (v.IsScalar()) {
    // one value for all: only where it means the same for every joint
    std::string error;
    const auto zero =
        dynamics::parse_value(v.Scalar(), types.front(), dim, dynamics::Plain::kSi, error);
    if (dynamics::mixed_kinds(types) && (!zero || *zero != 0.0))
      throw Error(expected_found(
          where(key),
          cat("a list of ", n, " values, one per joint in its own unit (this arm has revolute ",
              "and prismatic joints: one value cannot serve both)"),
          describe(v)));
    for (int i = 0; i < n; ++i) out[i] = one(v, i, key);
    return out;
  }
  if (!v.IsSequence() || static_cast<int>(v.size()) != n)
    throw Error(expected_found(where(key), cat("one value or a list of ", n, " (one per joint)"),
                               describe(v)));
  for (int i = 0; i < n; ++i)
    out[i] = one(v[static_cast<std::size_t>(i)], i, cat(key, "[", i, "]"));
  return out;
}

std::vector<std::vector<double>> YamlReader::per_joint_lists(const std::string& key, int n,
                                                             int max_length) {
  read_.insert(key);
  const YAML::Node v = find(key);
  if (!v) return {};
  const std::string shape = cat("a list of ", n, " lists (one per joint) of the same length, 1 to ",
                                max_length, " numbers");
  if (!v.IsSequence() || static_cast<int>(v.size()) != n)
    throw Error(expected_found(where(key), shape, describe(v)));
  std::vector<std::vector<double>> out;
  for (int i = 0; i < n; ++i) {
    const YAML::Node row = v[static_cast<std::size_t>(i)];
    const std::string at = cat(key, "[", i, "]");
    if (!row.IsSequence() || row.size() < 1 || static_cast<int>(row.size()) > max_length ||
        (i > 0 && row.size() != out.front().size()))
      throw Error(expected_found(where(at), shape, describe(row)));
    std::vector<double> xs;
    for (std::size_t k = 0; k < row.size(); ++k)
      xs.push_back(to_number(row[k], cat(at, "[", k, "]")));
    out.push_back(std::move(xs));
  }
  return out;
}

YamlReader YamlReader::child(const std::string& key) {
  read_.insert(key);
  const YAML::Node v = find(key);
  return YamlReader(v ? v : YAML::Node(), file_, full_key(key), flags_);
}

std::vector<std::string> YamlReader::take_unused_known() {
  std::vector<std::string> out;
  if (!node_ || !node_.IsMap()) return out;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (read_.count(key) || !known_.count(key)) continue;
    out.push_back(where(key));
    read_.insert(key);
  }
  return out;
}

void YamlReader::finish() const {
  if (!known_.empty())
    for (const std::string& k : read_)
      if (!known_.count(k))
        throw std::logic_error(cat("YamlReader: ", full_key(k), " is read but not in known()"));
  if (!node_ || !node_.IsMap()) return;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (!read_.count(key)) {
      const std::vector<std::string> known(read_.begin(), read_.end());
      const std::string near = nearest_key(key, known);
      throw Error(expected_found(where(key), cat("one of the keys ", join(known)),
                                 cat("unknown key '", key, "'",
                                     near.empty() ? "" : cat(" (did you mean '", near, "'?)"))));
    }
  }
}

namespace {

std::string line_of(const std::string& file, const YAML::Node& n) {
  return n.Mark().line >= 0 ? cat(file, ":", n.Mark().line + 1) : file;
}

/// Refuses what yaml-cpp accepts without a word: a key given twice in one
/// map (it keeps the first), keys that are not plain scalars, an alias that
/// contains itself (`a: &a [*a]`: a tree without end), nesting deeper than
/// any configuration needs, and more nodes than any configuration has
/// (aliases share nodes, and a handful of them can stand for billions).
/// Each node costs O(depth): the walk keeps a parent link per node and
/// builds a node's dotted path only for the message that names it.
void check_tree(const YAML::Node& root, const std::string& file) {
  constexpr std::size_t kMaxNodes = 100000;
  constexpr std::size_t kMaxDepth = 64;
  struct Frame {
    YAML::Node node;
    std::ptrdiff_t parent;  // index in `frames`, -1 for the root
    std::string label;      // its key, or [i] in a list
    std::size_t depth;
  };
  std::vector<Frame> frames{{root, -1, "", 0}};
  const auto path_of = [&](std::ptrdiff_t i) {
    std::vector<const std::string*> parts;
    for (; i > 0; i = frames[static_cast<std::size_t>(i)].parent)
      parts.push_back(&frames[static_cast<std::size_t>(i)].label);
    std::string out;
    for (auto it = parts.rbegin(); it != parts.rend(); ++it)
      out += ((*it)->front() == '[' || out.empty() ? "" : ".") + **it;
    return out.empty() ? std::string("<top>") : out;
  };
  std::vector<std::size_t> todo{0};
  while (!todo.empty()) {
    const std::size_t at = todo.back();
    todo.pop_back();
    const YAML::Node node = frames[at].node;  // a handle: frames may grow below
    const std::size_t depth = frames[at].depth;
    const auto visit = [&](const YAML::Node& child, std::string label) {
      for (std::ptrdiff_t a = static_cast<std::ptrdiff_t>(at); a >= 0;
           a = frames[static_cast<std::size_t>(a)].parent)
        if (child.is(frames[static_cast<std::size_t>(a)].node))
          throw Error(expected_found(
              cat(line_of(file, child), ": ", path_of(static_cast<std::ptrdiff_t>(at)),
                  label.front() == '[' ? "" : ".", label),
              "a value that does not contain itself",
              "an alias of a node around it (an endless tree)"));
      if (frames.size() >= kMaxNodes)
        throw Error(expected_found(file, cat("at most ", kMaxNodes, " YAML nodes"),
                                   "more (aliases that repeat a large part of the file?)"));
      if (depth + 1 > kMaxDepth)
        throw Error(expected_found(
            cat(line_of(file, child), ": ", path_of(static_cast<std::ptrdiff_t>(at))),
            cat("YAML nested at most ", kMaxDepth, " levels deep"), "a deeper nesting"));
      frames.push_back({child, static_cast<std::ptrdiff_t>(at), std::move(label), depth + 1});
      todo.push_back(frames.size() - 1);
    };
    if (node.IsSequence()) {
      std::size_t i = 0;
      for (auto it = node.begin(); it != node.end(); ++it, ++i) visit(*it, cat("[", i, "]"));
    } else if (node.IsMap()) {
      std::unordered_map<std::string, int> seen;  // key -> its line
      for (auto it = node.begin(); it != node.end(); ++it) {
        const YAML::Node key = it->first;  // a copy: it-> yields a temporary
        const auto here = [&] { return path_of(static_cast<std::ptrdiff_t>(at)); };
        if (!key.IsScalar())
          throw Error(expected_found(cat(line_of(file, key), ": ", here()), "plain keys",
                                     "a key that is a list or a map"));
        const auto [first, fresh] = seen.emplace(key.Scalar(), key.Mark().line + 1);
        if (!fresh)
          throw Error(expected_found(
              cat(line_of(file, key), ": ", at == 0 ? key.Scalar() : here() + "." + key.Scalar()),
              "each key once",
              cat("it again (first at line ", first->second, "; YAML keeps only one of the two)")));
        visit(it->second, key.Scalar());
      }
    }
  }
}

YAML::Node parse_checked(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw Error(expected_found(cat(file, ":", e.mark.line + 1, ":", e.mark.column + 1),
                               "YAML nested less than 2000 levels deep", "a deeper nesting"));
  } catch (const YAML::Exception& e) {
    throw Error(
        cat(file, ":", e.mark.line + 1, ":", e.mark.column + 1, ": malformed YAML: ", e.msg));
  }
  check_tree(root, file);
  return root;
}

}  // namespace

YAML::Node parse_yaml(const std::string& text, const std::string& file) {
  if (text.size() > kMaxYamlBytes)
    throw Error(expected_found(file, cat("a YAML file of at most ", kMaxYamlBytes >> 10, " KiB"),
                               cat(text.size(), " bytes")));
  return parse_checked(text, file);
}

YAML::Node load_yaml(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(cat("cannot read '", path, "': no such file"));
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxYamlBytes)
    throw Error(expected_found(path, cat("a YAML file of at most ", kMaxYamlBytes >> 10, " KiB"),
                               cat(size, " bytes")));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(cat("cannot read '", path, "'"));
  std::stringstream text;
  text << in.rdbuf();
  return parse_yaml(text.str(), path);
}

void set_path(YAML::Node& root, const std::string& dotted_key, const std::string& yaml_value) {
  if (dotted_key.empty()) throw Error(expected_found("--set", "key=value", "an empty key"));
  YAML::Node value;
  try {
    value = parse_yaml(yaml_value, cat("--set ", dotted_key));
  } catch (const Error& e) {
    throw Error(expected_found(cat("--set ", dotted_key), "a YAML value",
                               cat("'", yaml_value, "' (", e.what(), ")")));
  }
  std::vector<std::string> parts;
  std::stringstream ss(dotted_key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  // yaml-cpp nodes are handles: walk with fresh handles, assign in place.
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (!next || next.IsNull()) {
      chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
      next = chain.back()[parts[i]];
    }
    if (!next.IsMap())
      throw Error(expected_found(cat("--set ", dotted_key), cat("'", parts[i], "' to be a map"),
                                 "a value"));
    chain.push_back(next);
  }
  chain.back()[parts.back()] = value;
}

std::string yaml_deg_list(const dynamics::Model& model, const Vec& si, int digits) {
  const auto number = [&](double x) {
    if (digits <= 0) return yaml_number(x);
    char text[32];
    std::snprintf(text, sizeof text, "%.*g", digits, x);
    return std::string(text);
  };
  std::string s = "[";
  for (int i = 0; i < model.nv() && i < si.size(); ++i) {
    const bool prismatic = model.joint(i).type == dynamics::JointType::kPrismatic;
    s += (i ? ", " : "") + (prismatic ? number(si[i] * 1e3) + " mm" : number(si[i] * 180.0 / M_PI));
  }
  return s + "]";
}

std::string yaml_number(double x) { return shortest(x); }

std::string yaml_quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace splitloop::scenario
