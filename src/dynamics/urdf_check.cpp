#include "urdf_check.hpp"

#include <tinyxml.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "splitloop/core/error.hpp"

namespace splitloop::dynamics::detail {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

bool parse_number(std::string_view token, double& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  const auto r = std::from_chars(token.data(), end, out);
  return r.ec == std::errc() && r.ptr == end && std::isfinite(out);
}

std::string label(const TiXmlElement& e) {
  const char* name = e.Attribute("name");
  return name ? cat("<", e.Value(), " name=\"", name, "\">") : cat("<", e.Value(), ">");
}

namespace {

// ---------------------------------------------------------------- text scan

/// Position of `what` at or after `from`, or npos.
std::size_t find(const std::string& s, std::size_t from, std::string_view what) {
  return s.find(what, from);
}

int line_at(const std::string& s, std::size_t pos) {
  int line = 1;
  for (std::size_t i = 0; i < pos && i < s.size(); ++i) line += s[i] == '\n';
  return line;
}

// ---------------------------------------------------------------- schema

enum class Kind : std::uint8_t { kText, kNumber, kVec3, kVec4 };

struct Attr {
  const char* name;
  Kind kind;
  bool required;
};

struct Child {
  const char* name;
  int max;  // -1: any number
  bool required;
};

struct Rule {
  const char* name;
  std::vector<Attr> attrs;
  std::vector<Child> children;
  bool exactly_one_child = false;  // <geometry>: one shape
};

const std::vector<Rule>& rules() {
  static const std::vector<Rule> r = {
      {"link",
       {{"name", Kind::kText, true}},
       {{"inertial", 1, false}, {"visual", -1, false}, {"collision", -1, false}}},
      {"inertial", {}, {{"origin", 1, false}, {"mass", 1, true}, {"inertia", 1, true}}},
      {"origin", {{"xyz", Kind::kVec3, false}, {"rpy", Kind::kVec3, false}}, {}},
      {"mass", {{"value", Kind::kNumber, true}}, {}},
      {"inertia",
       {{"ixx", Kind::kNumber, true},
        {"ixy", Kind::kNumber, true},
        {"ixz", Kind::kNumber, true},
        {"iyy", Kind::kNumber, true},
        {"iyz", Kind::kNumber, true},
        {"izz", Kind::kNumber, true}},
       {}},
      {"visual",
       {{"name", Kind::kText, false}},
       {{"origin", 1, false}, {"geometry", 1, true}, {"material", 1, false}}},
      {"collision", {{"name", Kind::kText, false}}, {{"origin", 1, false}, {"geometry", 1, true}}},
      {"geometry",
       {},
       {{"box", 1, false}, {"cylinder", 1, false}, {"sphere", 1, false}, {"mesh", 1, false}},
       true},
      {"box", {{"size", Kind::kVec3, true}}, {}},
      {"cylinder", {{"radius", Kind::kNumber, true}, {"length", Kind::kNumber, true}}, {}},
      {"sphere", {{"radius", Kind::kNumber, true}}, {}},
      {"mesh", {{"filename", Kind::kText, true}, {"scale", Kind::kVec3, false}}, {}},
      {"material", {{"name", Kind::kText, true}}, {{"color", 1, false}, {"texture", 1, false}}},
      {"color", {{"rgba", Kind::kVec4, true}}, {}},
      {"texture", {{"filename", Kind::kText, true}}, {}},
      {"joint",
       {{"name", Kind::kText, true}, {"type", Kind::kText, true}},
       {{"origin", 1, false},
        {"parent", 1, true},
        {"child", 1, true},
        {"axis", 1, false},
        {"calibration", 1, false},
        {"dynamics", 1, false},
        {"limit", 1, false},
        {"mimic", 1, false},
        {"safety_controller", 1, false}}},
      {"parent", {{"link", Kind::kText, true}}, {}},
      {"child", {{"link", Kind::kText, true}}, {}},
      {"axis", {{"xyz", Kind::kVec3, true}}, {}},
      {"calibration", {{"rising", Kind::kNumber, false}, {"falling", Kind::kNumber, false}}, {}},
      {"dynamics", {{"damping", Kind::kNumber, false}, {"friction", Kind::kNumber, false}}, {}},
      {"limit",
       {{"lower", Kind::kNumber, false},
        {"upper", Kind::kNumber, false},
        {"effort", Kind::kNumber, false},
        {"velocity", Kind::kNumber, false}},
       {}},
      {"mimic",
       {{"joint", Kind::kText, true},
        {"multiplier", Kind::kNumber, false},
        {"offset", Kind::kNumber, false}},
       {}},
      {"safety_controller",
       {{"soft_lower_limit", Kind::kNumber, false},
        {"soft_upper_limit", Kind::kNumber, false},
        {"k_position", Kind::kNumber, false},
        {"k_velocity", Kind::kNumber, true}},
       {}},
  };
  return r;
}

const Rule* rule_for(std::string_view name) {
  for (const Rule& r : rules())
    if (name == r.name) return &r;
  return nullptr;
}

template <typename T, typename Name>
std::string names(const std::vector<T>& xs, Name&& name) {
  std::string out;
  for (std::size_t i = 0; i < xs.size(); ++i) out += (i ? ", " : "") + std::string(name(xs[i]));
  return out;
}

/// How one element is named in messages: its tag, with its name if it has one.
int expected_count(Kind k) { return k == Kind::kVec3 ? 3 : k == Kind::kVec4 ? 4 : 1; }

void check_numbers(const char* text, Kind kind, const std::string& where) {
  const int want = expected_count(kind);
  const std::string expected =
      want == 1 ? "a finite number" : cat(want, " finite numbers separated by spaces");
  std::vector<std::string_view> tokens;
  const std::string_view s(text);
  for (std::size_t i = 0; i < s.size();) {
    while (i < s.size() && is_space(s[i])) ++i;
    const std::size_t start = i;
    while (i < s.size() && !is_space(s[i])) ++i;
    if (i > start) tokens.push_back(s.substr(start, i - start));
  }
  const std::string found = s.empty() ? std::string("nothing") : cat("'", s, "'");
  if (static_cast<int>(tokens.size()) != want) throw Error(expected_found(where, expected, found));
  for (std::string_view t : tokens) {
    double x = 0;
    if (!parse_number(t, x)) throw Error(expected_found(where, expected, found));
  }
}

class Checker {
 public:
  explicit Checker(const std::string& origin) : origin_(origin) {}

  void robot(const TiXmlElement& root) {
    for (const TiXmlAttribute* a = root.FirstAttribute(); a; a = a->Next()) {
      const std::string_view n = a->Name();
      if (n != "name" && n != "version" && n.substr(0, 5) != "xmlns")
        throw Error(
            expected_found(at(root, label(root)), "attributes name, version", cat("'", n, "'")));
    }
    if (!root.Attribute("name"))
      throw Error(expected_found(at(root, "<robot>"), "a name attribute", "none"));
    // links, joints and materials are URDF's own; anything else at this level
    // (<gazebo>, <transmission>, ...) is an extension splitloop does not read
    for (const TiXmlElement* e = root.FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string_view n = e->Value();
      if (n == "link" || n == "joint" || n == "material") element(*e, *rule_for(n), label(*e));
      if (n == "joint") joint_type(*e);
    }
    tree(root);
  }

 private:
  /// Links and joints form one tree: names unique, every joint between two
  /// links that exist, every link the child of at most one joint, one root,
  /// every link reached from it (a cycle is never reached). urdfdom would
  /// also refuse most of these, but its links point at each other, and a
  /// cycle it gives up on is never freed.
  void tree(const TiXmlElement& root) const {
    struct Node {
      const TiXmlElement* element;
      const TiXmlElement* parent_joint = nullptr;
      std::vector<std::size_t> children;
      bool reached = false;
    };
    std::vector<std::string> names;
    std::vector<Node> links;
    std::unordered_map<std::string, std::size_t> index;  // link name -> links[]
    const auto find_link = [&](const std::string& name) {
      const auto it = index.find(name);
      return it == index.end() ? -1 : static_cast<int>(it->second);
    };
    // counted first: the checks below cost a hash lookup per element
    for (const char* what : {"link", "joint"}) {
      std::size_t count = 0;
      for (const TiXmlElement* e = root.FirstChildElement(what); e; e = e->NextSiblingElement(what))
        if (++count > kMaxUrdfElements)
          throw Error(expected_found(at(*e, label(*e)),
                                     cat("at most ", kMaxUrdfElements, " ", what, "s"), "more"));
    }
    for (const TiXmlElement* e = root.FirstChildElement("link"); e;
         e = e->NextSiblingElement("link")) {
      const std::string name = e->Attribute("name");
      if (const int k = find_link(name); k >= 0)
        throw Error(expected_found(at(*e, label(*e)), "link names given once",
                                   cat("another at line ", e->Row(), " (the first is at line ",
                                       links[static_cast<std::size_t>(k)].element->Row(), ")")));
      index.emplace(name, names.size());
      names.push_back(name);
      links.push_back({e, nullptr, {}, false});
    }
    std::unordered_set<std::string> joints;
    for (const TiXmlElement* j = root.FirstChildElement("joint"); j;
         j = j->NextSiblingElement("joint")) {
      const std::string name = j->Attribute("name");
      if (!joints.insert(name).second)
        throw Error(
            expected_found(at(*j, label(*j)), "joint names given once", cat("'", name, "' again")));
      const std::string parent = j->FirstChildElement("parent")->Attribute("link");
      const std::string child = j->FirstChildElement("child")->Attribute("link");
      const int p = find_link(parent), c = find_link(child);
      if (p < 0)
        throw Error(expected_found(at(*j, label(*j) + " <parent link>"), "the name of a <link>",
                                   cat("'", parent, "'")));
      if (c < 0)
        throw Error(expected_found(at(*j, label(*j) + " <child link>"), "the name of a <link>",
                                   cat("'", child, "'")));
      Node& cn = links[static_cast<std::size_t>(c)];
      if (cn.parent_joint)
        throw Error(expected_found(at(*j, label(*j) + " <child link>"),
                                   "a link that no other joint moves",
                                   cat("'", child, "', already the child of <joint name=\"",
                                       cn.parent_joint->Attribute("name"), "\">")));
      cn.parent_joint = j;
      links[static_cast<std::size_t>(p)].children.push_back(static_cast<std::size_t>(c));
    }
    std::vector<std::size_t> roots;
    for (std::size_t i = 0; i < links.size(); ++i)
      if (!links[i].parent_joint) roots.push_back(i);
    if (roots.size() != 1) {
      std::string found =
          roots.empty() ? std::string("none (every link is some joint's child)") : "";
      for (std::size_t i : roots) found += cat(found.empty() ? "" : ", ", "'", names[i], "'");
      throw Error(expected_found(at(root, "<robot>"), "one root link (moved by no joint)", found));
    }
    std::vector<std::size_t> todo = roots;
    while (!todo.empty()) {
      const std::size_t i = todo.back();
      todo.pop_back();
      links[i].reached = true;
      for (std::size_t c : links[i].children) todo.push_back(c);
    }
    for (std::size_t i = 0; i < links.size(); ++i)
      if (!links[i].reached)
        throw Error(expected_found(at(*links[i].element, label(*links[i].element)),
                                   cat("a link connected to the root '", names[roots[0]], "'"),
                                   "one on a cycle of joints"));
  }

  /// URDF's joint types (urdfdom's own message has no line and no list).
  void joint_type(const TiXmlElement& j) const {
    static constexpr std::string_view kTypes[] = {"revolute", "continuous", "prismatic",
                                                  "fixed",    "floating",   "planar"};
    const std::string_view type = j.Attribute("type");
    for (std::string_view t : kTypes)
      if (type == t) return;
    throw Error(expected_found(at(j, label(j) + " type"),
                               "revolute, continuous, prismatic, fixed, floating or planar",
                               cat("'", type, "'")));
  }

  std::string at(const TiXmlElement& e, const std::string& path) const {
    return cat(origin_, ":", e.Row(), ": ", path);
  }

  void element(const TiXmlElement& e, const Rule& rule, const std::string& path) {
    // attributes: known ones only, numbers that parse completely
    for (const TiXmlAttribute* a = e.FirstAttribute(); a; a = a->Next()) {
      const Attr* known = nullptr;
      for (const Attr& r : rule.attrs)
        if (std::strcmp(r.name, a->Name()) == 0) known = &r;
      if (!known) {
        const std::string expected =
            rule.attrs.empty()
                ? std::string("no attributes")
                : "attributes " + names(rule.attrs, [](const Attr& x) { return x.name; });
        throw Error(expected_found(at(e, path), expected, cat("'", a->Name(), "'")));
      }
      if (known->kind != Kind::kText)
        check_numbers(a->Value(), known->kind, at(e, cat(path, " ", known->name)));
    }
    for (const Attr& r : rule.attrs)
      if (r.required && !e.Attribute(r.name))
        throw Error(expected_found(at(e, path), cat("a ", r.name, " attribute"), "none"));

    // children: known ones, at most `max` of each, required ones present
    std::vector<int> count(rule.children.size(), 0), first_line(rule.children.size(), 0);
    int shapes = 0;
    for (const TiXmlElement* c = e.FirstChildElement(); c; c = c->NextSiblingElement()) {
      std::size_t k = 0;
      while (k < rule.children.size() && std::strcmp(rule.children[k].name, c->Value()) != 0) ++k;
      if (k == rule.children.size()) {
        const std::string expected =
            rule.children.empty()
                ? std::string("no child elements")
                : "child elements " + names(rule.children, [](const Child& x) { return x.name; });
        throw Error(expected_found(at(*c, path), expected, cat("<", c->Value(), ">")));
      }
      if (count[k]++ == 0) first_line[k] = c->Row();
      if (rule.children[k].max >= 0 && count[k] > rule.children[k].max)
        throw Error(expected_found(
            at(*c, path), cat("at most one <", c->Value(), ">"),
            cat("another at line ", c->Row(), " (the first is at line ", first_line[k], ")")));
      ++shapes;
      element(*c, *rule_for(c->Value()), cat(path, " ", label(*c)));
    }
    for (std::size_t k = 0; k < rule.children.size(); ++k)
      if (rule.children[k].required && count[k] == 0)
        throw Error(
            expected_found(at(e, path), cat("a <", rule.children[k].name, "> element"), "none"));
    if (rule.exactly_one_child && shapes != 1)
      throw Error(expected_found(at(e, path), "exactly one shape (box, cylinder, sphere or mesh)",
                                 cat(shapes)));
  }

  const std::string& origin_;
};

}  // namespace

void check_urdf_text(const std::string& xml, const std::string& origin) {
  if (xml.size() > kMaxUrdfBytes)
    throw Error(expected_found(origin, cat("a URDF of at most ", kMaxUrdfBytes >> 20, " MiB"),
                               cat(xml.size(), " bytes")));
  // Well-formed UTF-8 without NUL: TinyXML reads a NUL as the end of the
  // file (the rest would be silently lost) and trusts UTF-8 lead bytes (a
  // truncated sequence at the end makes it read past the text).
  for (std::size_t i = 0; i < xml.size();) {
    const auto c = static_cast<unsigned char>(xml[i]);
    const std::size_t len = c < 0x80           ? 1
                            : (c >> 5) == 0x6  ? 2
                            : (c >> 4) == 0xE  ? 3
                            : (c >> 3) == 0x1E ? 4
                                               : 0;
    bool ok = c != 0 && len > 0 && i + len <= xml.size() && !(c == 0xC0 || c == 0xC1 || c > 0xF4);
    for (std::size_t k = 1; ok && k < len; ++k)
      ok = (static_cast<unsigned char>(xml[i + k]) >> 6) == 0x2;
    if (!ok)
      throw Error(expected_found(cat(origin, ":", line_at(xml, i)), "UTF-8 text",
                                 cat(c == 0 ? "a NUL byte" : "an invalid byte", " (0x", std::hex,
                                     static_cast<int>(c), ")")));
    i += len;
  }
  // Element nesting, counted the way an XML parser would (comments, CDATA,
  // processing instructions, declarations and quoted attribute values
  // skipped), stopping at the first element too deep.
  int depth = 0;
  const std::size_t n = xml.size();
  for (std::size_t i = xml.find('<'); i != std::string::npos && i < n; i = xml.find('<', i)) {
    const auto skip_past = [&](std::string_view end) {
      const std::size_t e = find(xml, i, end);
      return e == std::string::npos ? n : e + end.size();
    };
    if (xml.compare(i, 4, "<!--") == 0) {
      i = skip_past("-->");
    } else if (xml.compare(i, 9, "<![CDATA[") == 0) {
      i = skip_past("]]>");
    } else if (xml.compare(i, 2, "<?") == 0) {
      i = skip_past("?>");
    } else if (xml.compare(i, 2, "<!") == 0) {  // <!DOCTYPE ...[ ... ]>
      int brackets = 0;
      for (++i; i < n && !(xml[i] == '>' && brackets <= 0); ++i)
        brackets += xml[i] == '[' ? 1 : xml[i] == ']' ? -1 : 0;
      ++i;
    } else {
      const bool closing = i + 1 < n && xml[i + 1] == '/';
      const std::size_t start = i;
      char quote = 0;
      for (++i; i < n && (quote || xml[i] != '>'); ++i)
        if (quote ? xml[i] == quote : (xml[i] == '"' || xml[i] == '\'')) quote = quote ? 0 : xml[i];
      const bool self_closing = i < n && xml[i - 1] == '/';
      ++i;
      if (closing) {
        depth = std::max(0, depth - 1);
      } else if (!self_closing && ++depth > kMaxUrdfDepth) {
        throw Error(expected_found(cat(origin, ":", line_at(xml, start)),
                                   cat("elements nested at most ", kMaxUrdfDepth, " deep"),
                                   "a deeper nesting"));
      }
    }
  }
}

void check_urdf_document(const TiXmlDocument& doc, const std::string& origin) {
  const TiXmlElement* root = doc.RootElement();
  if (root == nullptr || std::string(root->Value()) != "robot")
    throw Error(expected_found(origin, "a <robot> root element",
                               root ? cat("<", root->Value(), ">") : std::string("none")));
  Checker(origin).robot(*root);
}

}  // namespace splitloop::dynamics::detail
