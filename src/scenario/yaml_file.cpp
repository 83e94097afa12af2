// YAML files read safely (yaml_reader.hpp: load_yaml, parse_yaml: a tree
// yaml-cpp accepts but no configuration means is refused before it is
// read), and the values the writers put back (set_path, yaml_quoted,
// yaml_deg_list).

#include <yaml-cpp/depthguard.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "splitloop/core/error.hpp"
#include "splitloop/scenario/yaml_reader.hpp"

namespace splitloop::scenario {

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
