// Writing URDF: a spec as a fresh chain (to_urdf), or a user's URDF with new
// mass properties and friction (update_urdf, what identification writes).

#include <tinyxml.h>

#include <charconv>
#include <cmath>
#include <map>
#include <sstream>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/urdf.hpp"

namespace splitloop::dynamics {
namespace {

/// Shortest text that reads back as the same double.
std::string num(double x) {
  if (x == 0.0) return "0";  // also -0
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

std::string triple(double a, double b, double c) { return num(a) + " " + num(b) + " " + num(c); }
std::string triple(const Vec3& v) { return triple(v.x(), v.y(), v.z()); }

/// URDF's roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)) of a rotation.
Vec3 rpy_of(const Mat3& R) {
  const double cp = std::hypot(R(0, 0), R(1, 0));
  if (cp > 1e-12) {
    return {std::atan2(R(2, 1), R(2, 2)), std::atan2(-R(2, 0), cp), std::atan2(R(1, 0), R(0, 0))};
  }
  // pitch = +-90 degrees: only roll - yaw (or roll + yaw) is defined; take yaw = 0
  const double pitch = R(2, 0) < 0.0 ? M_PI / 2 : -M_PI / 2;
  return {std::atan2(-R(1, 2), R(1, 1)), pitch, 0.0};
}

TiXmlElement element(const char* name,
                     std::initializer_list<std::pair<const char*, std::string>> attrs) {
  TiXmlElement e(name);
  for (const auto& [k, v] : attrs) e.SetAttribute(k, v);
  return e;
}

TiXmlElement inertial_element(const Inertial& in) {
  TiXmlElement e("inertial");
  e.InsertEndChild(element("origin", {{"xyz", triple(in.com)}, {"rpy", "0 0 0"}}));
  e.InsertEndChild(element("mass", {{"value", num(in.mass)}}));
  const Mat3& I = in.inertia;
  e.InsertEndChild(element("inertia", {{"ixx", num(I(0, 0))},
                                       {"ixy", num(I(0, 1))},
                                       {"ixz", num(I(0, 2))},
                                       {"iyy", num(I(1, 1))},
                                       {"iyz", num(I(1, 2))},
                                       {"izz", num(I(2, 2))}}));
  return e;
}

TiXmlElement dynamics_element(const JointFriction& f) {
  return element("dynamics", {{"damping", num(f.viscous)}, {"friction", num(f.coulomb)}});
}

std::string print(const TiXmlDocument& doc) {
  TiXmlPrinter printer;
  printer.SetIndent("  ");
  doc.Accept(&printer);
  return printer.Str();
}

/// Replaces the first child called `name` of `parent` by `child`, or appends it.
void set_child(TiXmlElement& parent, const TiXmlElement& child) {
  if (TiXmlElement* old = parent.FirstChildElement(child.Value()))
    parent.ReplaceChild(old, child);
  else
    parent.InsertEndChild(child);
}

}  // namespace

std::string to_urdf(const ModelSpec& spec) {
  TiXmlDocument doc;
  doc.InsertEndChild(TiXmlDeclaration("1.0", "", ""));
  doc.InsertEndChild(TiXmlComment(
      " written by splitloop from a model spec: one link per moving body, fixed links merged "));
  TiXmlElement robot = element("robot", {{"name", spec.name.empty() ? "robot" : spec.name}});
  robot.InsertEndChild(
      element("link", {{"name", spec.base_link.empty() ? "base" : spec.base_link}}));
  std::string parent = spec.base_link.empty() ? "base" : spec.base_link;
  for (const JointSpec& j : spec.joints) {
    const bool continuous =
        j.type == JointType::kRevolute && std::isinf(j.limits.lower) && std::isinf(j.limits.upper);
    const char* type = j.type == JointType::kPrismatic ? "prismatic"
                       : continuous                    ? "continuous"
                                                       : "revolute";
    TiXmlElement joint = element("joint", {{"name", j.name}, {"type", type}});
    joint.InsertEndChild(element("parent", {{"link", parent}}));
    joint.InsertEndChild(element("child", {{"link", j.link}}));
    joint.InsertEndChild(element("origin", {{"xyz", triple(j.origin_translation)},
                                            {"rpy", triple(rpy_of(j.origin_rotation))}}));
    joint.InsertEndChild(element("axis", {{"xyz", triple(j.axis)}}));
    // URDF needs finite effort and velocity; an unlimited one is written as a large bound
    const auto bound = [](double x) { return num(std::isfinite(x) ? x : 1e9); };
    TiXmlElement limit = element(
        "limit", {{"effort", bound(j.limits.effort)}, {"velocity", bound(j.limits.velocity)}});
    if (!continuous) {
      limit.SetAttribute("lower", std::isfinite(j.limits.lower) ? num(j.limits.lower) : "-1e9");
      limit.SetAttribute("upper", bound(j.limits.upper));
    }
    joint.InsertEndChild(limit);
    joint.InsertEndChild(dynamics_element(j.friction));
    TiXmlElement link = element("link", {{"name", j.link}});
    link.InsertEndChild(inertial_element(j.inertial));
    robot.InsertEndChild(joint);
    robot.InsertEndChild(link);
    parent = j.link;
  }
  doc.InsertEndChild(robot);
  return print(doc);
}

std::string update_urdf(const std::string& prior_xml, const ModelSpec& spec,
                        const std::string& origin) {
  const ModelSpec prior = parse_urdf_spec(prior_xml, origin);  // checked like any URDF
  if (prior.joints.size() != spec.joints.size())
    throw Error(expected_found(cat(origin, ": moving joints"), cat(spec.joints.size()),
                               cat(prior.joints.size())));
  for (std::size_t i = 0; i < spec.joints.size(); ++i) {
    const JointSpec &a = prior.joints[i], &b = spec.joints[i];
    if (a.name != b.name || a.link != b.link)
      throw Error(expected_found(cat(origin, ": moving joint ", i + 1),
                                 cat("joint '", b.name, "' moving link '", b.link, "'"),
                                 cat("joint '", a.name, "' moving link '", a.link, "'")));
  }
  TiXmlDocument doc;
  doc.Parse(prior_xml.c_str());
  TiXmlElement* robot = doc.RootElement();
  std::map<std::string, TiXmlElement*> links, joints;
  std::multimap<std::string, std::string> fixed_children;  // parent link -> child link
  for (TiXmlElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const char* name = e->Attribute("name");
    if (!name) continue;
    if (std::string(e->Value()) == "link") links[name] = e;
    if (std::string(e->Value()) != "joint") continue;
    joints[name] = e;
    const char* type = e->Attribute("type");
    const TiXmlElement* p = e->FirstChildElement("parent");
    const TiXmlElement* c = e->FirstChildElement("child");
    if (type && std::string(type) == "fixed" && p && c && p->Attribute("link") &&
        c->Attribute("link"))
      fixed_children.emplace(p->Attribute("link"), c->Attribute("link"));
  }
  for (const JointSpec& j : spec.joints) {
    set_child(*joints.at(j.name), dynamics_element(j.friction));
    TiXmlElement* link = links.at(j.link);
    set_child(*link, inertial_element(j.inertial));
    // the links rigidly fixed to this one are part of its body
    std::vector<std::string> stack{j.link};
    while (!stack.empty()) {
      const std::string at = stack.back();
      stack.pop_back();
      for (auto [it, end] = fixed_children.equal_range(at); it != end; ++it) {
        TiXmlElement* child = links.at(it->second);
        if (TiXmlElement* in = child->FirstChildElement("inertial")) child->RemoveChild(in);
        stack.push_back(it->second);
      }
    }
  }
  return print(doc);
}

}  // namespace splitloop::dynamics
