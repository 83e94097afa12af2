#include "splitloop/dynamics/urdf.hpp"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

#include "splitloop/core/error.hpp"
#include "urdf_check.hpp"

namespace splitloop::dynamics {
namespace {

/// Rigid transform (rotation + translation).
struct Pose {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();
  Pose operator*(const Pose& o) const { return {R * o.R, p + R * o.p}; }
};

Pose to_pose(const urdf::Pose& u) {
  Eigen::Quaterniond q(u.rotation.w, u.rotation.x, u.rotation.y, u.rotation.z);
  Pose out;
  out.R = q.norm() > 0.0 ? q.normalized().toRotationMatrix() : Mat3::Identity();
  out.p = Vec3(u.position.x, u.position.y, u.position.z);
  return out;
}

/// urdfdom reports problems through console_bridge; this collects them so the
/// exception can carry them instead of printing to stderr. An error it logs
/// means it dropped or defaulted something, even when it returns a model.
class CaptureLog final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      if (!errors_.empty()) errors_ += "; ";
      errors_ += text;
    }
  }
  const std::string& errors() const { return errors_; }

 private:
  std::string errors_;
};

std::mutex& console_mutex() {
  static std::mutex m;
  return m;
}

/// Mass properties accumulated over the links of one rigid body.
struct MassSum {
  double mass = 0.0;
  Vec3 first_moment = Vec3::Zero();  // sum m_k c_k
  Mat3 second = Mat3::Zero();        // sum (R Ic R^T + m_k (|c|^2 1 - c c^T)) about the body origin

  void add(const urdf::Inertial& in, const Pose& link_in_body) {
    const Pose frame = link_in_body * to_pose(in.origin);
    Mat3 Ic;
    Ic << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Mat3 I = frame.R * Ic * frame.R.transpose();
    const Vec3& c = frame.p;
    mass += in.mass;
    first_moment += in.mass * c;
    second += I + in.mass * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());
  }

  Inertial inertial() const {
    Inertial out;
    out.mass = mass;
    out.com = mass > 0.0 ? Vec3(first_moment / mass) : Vec3::Zero();
    const Vec3& c = out.com;
    out.inertia = second - mass * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());
    out.inertia = 0.5 * (out.inertia + out.inertia.transpose());
    return out;
  }
};

/// A non-fixed joint leaving a rigid body, with the pose of its frame (at
/// q = 0) in the body's frame.
struct Exit {
  urdf::JointConstSharedPtr joint;
  Pose pose;
};

/// Collects a link and everything fixed to it into one body: its mass and the
/// moving joints that leave it.
void collect_body(const urdf::ModelInterface& model, const urdf::LinkConstSharedPtr& link,
                  const Pose& link_in_body, MassSum& mass, std::vector<Exit>& exits,
                  std::vector<std::string>& links) {
  links.push_back(link->name);
  if (link->inertial) mass.add(*link->inertial, link_in_body);
  for (const urdf::JointSharedPtr& j : link->child_joints) {
    const Pose joint_in_body = link_in_body * to_pose(j->parent_to_joint_origin_transform);
    if (j->type == urdf::Joint::FIXED) {
      collect_body(model, model.getLink(j->child_link_name), joint_in_body, mass, exits, links);
    } else {
      exits.push_back({j, joint_in_body});
    }
  }
}

std::string joint_type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

JointSpec make_joint(const urdf::Joint& j, const Pose& pose, const std::string& origin) {
  const std::string where = cat(origin, ": <joint name=\"", j.name, "\">");
  if (j.type != urdf::Joint::REVOLUTE && j.type != urdf::Joint::CONTINUOUS &&
      j.type != urdf::Joint::PRISMATIC)
    throw Error(expected_found(where + " type", "revolute, continuous, prismatic or fixed",
                               cat("'", joint_type_name(j.type), "'")));
  if (j.mimic)
    throw Error(expected_found(where, "an independent joint", "a <mimic> joint (not supported)"));
  JointSpec s;
  s.name = j.name;
  s.link = j.child_link_name;
  s.type = j.type == urdf::Joint::PRISMATIC ? JointType::kPrismatic : JointType::kRevolute;
  s.origin_rotation = pose.R;
  s.origin_translation = pose.p;
  const Vec3 axis(j.axis.x, j.axis.y, j.axis.z);
  if (!axis.allFinite() || axis.norm() < 1e-12)
    throw Error(expected_found(where + " <axis xyz>", "a non-zero vector",
                               cat("(", axis.x(), " ", axis.y(), " ", axis.z(), ")")));
  s.axis = axis.normalized();
  if (j.limits) {
    if (j.type != urdf::Joint::CONTINUOUS) {
      s.limits.lower = j.limits->lower;
      s.limits.upper = j.limits->upper;
    }
    s.limits.velocity = j.limits->velocity;
    s.limits.effort = j.limits->effort;
    if (!(s.limits.effort > 0.0))
      throw Error(expected_found(where + " <limit effort>", "a value > 0", cat(s.limits.effort)));
    if (!(s.limits.velocity > 0.0))
      throw Error(
          expected_found(where + " <limit velocity>", "a value > 0", cat(s.limits.velocity)));
    // URDF's defaults are lower = upper = 0: a joint that cannot move
    if (j.type != urdf::Joint::CONTINUOUS && !(s.limits.lower < s.limits.upper))
      throw Error(expected_found(where + " <limit>", "lower < upper",
                                 cat("lower=", s.limits.lower, " upper=", s.limits.upper)));
  }
  if (j.dynamics) {
    s.friction.viscous = j.dynamics->damping;
    s.friction.coulomb = j.dynamics->friction;
    if (!(s.friction.viscous >= 0.0) || !(s.friction.coulomb >= 0.0))
      throw Error(
          expected_found(where + " <dynamics>", "damping >= 0 and friction >= 0",
                         cat("damping=", s.friction.viscous, " friction=", s.friction.coulomb)));
  }
  return s;
}

}  // namespace

ModelSpec parse_urdf_spec(const std::string& xml, const std::string& origin,
                          std::vector<std::string>* warnings) {
  // Size and nesting before any XML parser sees the text; then
  // well-formedness, for a message with a line number; then every element
  // and attribute urdfdom will read (urdf_check.hpp).
  detail::check_urdf_text(xml, origin);
  {
    TiXmlDocument doc;
    doc.Parse(xml.c_str());
    if (doc.Error())
      throw Error(cat(origin, ":", doc.ErrorRow(), ":", doc.ErrorCol(),
                      ": malformed XML: ", doc.ErrorDesc()));
    detail::check_urdf_document(doc, origin);
    if (warnings) *warnings = detail::plausibility(doc, origin);
  }

  urdf::ModelInterfaceSharedPtr model;
  std::string log;
  {
    const std::lock_guard<std::mutex> lock(console_mutex());
    CaptureLog capture;
    console_bridge::useOutputHandler(&capture);
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      console_bridge::restorePreviousOutputHandler();
      throw Error(cat(origin, ": not a valid URDF: ", e.what()));
    }
    console_bridge::restorePreviousOutputHandler();
    log = capture.errors();
  }
  // not trusted just because it is not null: an error urdfdom logged means
  // something in the file was not read as written
  if (!model || !log.empty())
    throw Error(cat(origin, ": not a valid URDF: ", log.empty() ? "urdfdom rejected it" : log));

  ModelSpec spec;
  spec.name = model->getName();
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) throw Error(expected_found(origin, "a root link", "none"));
  spec.base_link = root->name;

  MassSum base_mass;  // the fixed base does not move: its mass is irrelevant
  std::vector<Exit> exits;
  std::vector<std::string> links;
  collect_body(*model, root, Pose{}, base_mass, exits, links);
  std::string body_name = root->name;
  while (!exits.empty()) {
    if (exits.size() > 1) {
      std::string names;
      for (const Exit& e : exits) names += cat(names.empty() ? "" : ", ", "'", e.joint->name, "'");
      throw Error(expected_found(cat(origin, ": <link name=\"", body_name, "\">"),
                                 "a serial chain (one moving joint per body)",
                                 cat(exits.size(), " moving joints: ", names)));
    }
    const Exit exit = exits.front();
    if (spec.joints.size() == static_cast<std::size_t>(kMaxJoints))
      throw Error(expected_found(
          origin, cat("at most ", kMaxJoints, " moving joints"),
          cat("more (joint '", exit.joint->name, "' is number ", kMaxJoints + 1, ")")));
    JointSpec joint = make_joint(*exit.joint, exit.pose, origin);
    const urdf::LinkConstSharedPtr child = model->getLink(exit.joint->child_link_name);
    if (!child->inertial)
      throw Error(expected_found(cat(origin, ": <link name=\"", child->name, "\">"),
                                 cat("an <inertial> (it is moved by joint '", joint.name, "')"),
                                 "none"));
    MassSum mass;
    exits.clear();
    links.clear();
    collect_body(*model, child, Pose{}, mass, exits, links);
    joint.inertial = mass.inertial();
    body_name = child->name;
    spec.joints.push_back(std::move(joint));
  }
  if (spec.joints.empty()) throw Error(expected_found(origin, "at least one moving joint", "none"));
  return spec;
}

std::string read_urdf_text(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw Error(cat("cannot read URDF '", path, "': no such file"));
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(cat("cannot read URDF '", path, "': not a regular file"));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(cat("cannot read URDF '", path, "': ", std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

ModelSpec load_urdf_spec(const std::string& path, std::vector<std::string>* warnings) {
  return parse_urdf_spec(read_urdf_text(path), path, warnings);
}

Model load_urdf(const std::string& path, std::vector<std::string>* warnings) {
  ModelSpec spec = load_urdf_spec(path, warnings);
  try {
    return Model(std::move(spec));
  } catch (const Error& e) {
    throw Error(cat(path, ": ", e.what()));
  }
}

}  // namespace splitloop::dynamics
