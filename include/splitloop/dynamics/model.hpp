#pragma once
// The immutable description of an n-joint serial arm.
//
// Frames: every moving joint i has a frame attached to the body it moves. At
// q_i = 0 that frame sits at `origin_translation`/`origin_rotation` in the
// frame of joint i-1 (or of the fixed base for i = 0); the joint then rotates
// about, or slides along, `axis` (a unit vector in its own frame). A body is
// the link the joint moves plus every link rigidly fixed to it.

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "splitloop/core/types.hpp"

namespace splitloop::dynamics {

enum class JointType : std::uint8_t { kRevolute, kPrismatic };

/// Friction of one joint, in joint units ([N m] and [rad/s] for revolute joints).
///   f(v) = viscous v + (coulomb + (stribeck_static - coulomb) exp(-(v/vs)^2)) sgn(v)
/// where sgn is the exact sign when sign_smoothing = 0 and tanh(v / sign_smoothing)
/// otherwise, and the Stribeck peak is off when stribeck_velocity = 0.
struct JointFriction {
  double viscous = 0.0;            // Fv [N m s/rad]
  double coulomb = 0.0;            // Fd [N m]
  double stribeck_static = 0.0;    // Fs [N m], breakaway torque (used if stribeck_velocity > 0)
  double stribeck_velocity = 0.0;  // vs [rad/s]; 0 disables the Stribeck peak
  double sign_smoothing = 0.0;     // v_eps [rad/s]; 0 = exact sign
};

/// Mass properties of a body, expressed in its joint frame.
struct Inertial {
  double mass = 0.0;            // [kg]
  Vec3 com = Vec3::Zero();      // centre of mass [m]
  Mat3 inertia = Mat3::Zero();  // rotational inertia about the centre of mass [kg m^2]
};

struct JointLimits {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  double lower = -kInf;    // [rad] or [m]
  double upper = kInf;     // [rad] or [m]
  double velocity = kInf;  // [rad/s] or [m/s]
  double effort = kInf;    // [N m] or [N]
};

struct JointSpec {
  std::string name;  // joint name (from URDF)
  std::string link;  // name of the link it moves
  JointType type = JointType::kRevolute;
  Mat3 origin_rotation = Mat3::Identity();  // joint frame at q = 0, in the parent frame
  Vec3 origin_translation = Vec3::Zero();   // [m]
  Vec3 axis = Vec3::UnitZ();                // unit vector in the joint frame
  Inertial inertial;
  JointLimits limits;
  JointFriction friction;
};

/// Everything needed to build a Model. Plain data: tools edit it (e.g. to
/// perturb parameters) and build a new Model from it.
struct ModelSpec {
  std::string name;
  std::string base_link;
  std::vector<JointSpec> joints;
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);  // in the base frame [m/s^2]
};

/// Spatial inertia of a body about its frame origin: mass m, first moment
/// h = m c, rotational inertia I about the origin.
struct SpatialInertia {
  double m = 0.0;
  Vec3 h = Vec3::Zero();
  Mat3 I = Mat3::Zero();
};

/// A fixed rotation, kept as a signed permutation when it is one (URDF
/// origins are mostly multiples of 90 degrees): applying it is then free.
struct FixedRotation {
  Mat3 matrix = Mat3::Identity();
  bool is_identity = true;
  bool is_permutation = true;
  std::array<std::uint8_t, 3> index{0, 1, 2};  // (matrix x)[r] = sign[r] * x[index[r]]
  std::array<double, 3> sign{1.0, 1.0, 1.0};
  /// Entries within 1e-12 of 0 or +-1 are snapped: a URDF's rounded pi/2
  /// (cos = 6e-17) counts as exact.
  static FixedRotation of(const Mat3& m);
};

/// A joint as the algorithms see it: its frame re-expressed so that the joint
/// axis is +z (the rotation Q with Q e_z = axis is folded into the origins and
/// inertias at construction), with Q's spin about z chosen so the fixed
/// rotation to the parent is a signed permutation where possible (identity
/// for parallel axes). The motion subspace is then a unit vector and the
/// joint rotation R0 Rz(q) costs 6 flops to apply.
struct CanonicalJoint {
  FixedRotation rotation;  // R0: joint frame at q = 0 in the parent's canonical frame
  Vec3 translation;        // [m]
  bool prismatic = false;
  SpatialInertia body;  // of the moving body, about the joint origin, canonical axes
  Mat3 axis_frame;      // Q: canonical frame -> the spec's joint frame
};

/// Immutable, validated model. Construction checks the spec and throws
/// splitloop::Error naming the joint and the problem.
/// Choices about how the algorithms run, not about the robot.
struct ModelOptions {
  /// Use the planar kernels when the chain is planar (see Model::planar()).
  /// Off only to check them against the general ones.
  bool planar_kernels = true;
};

class Model {
 public:
  explicit Model(ModelSpec spec, ModelOptions options = {});

  /// Number of joints n (1..kMaxJoints).
  int nv() const noexcept { return static_cast<int>(spec_.joints.size()); }
  const std::string& name() const noexcept { return spec_.name; }
  const ModelSpec& spec() const noexcept { return spec_; }
  const JointSpec& joint(int i) const { return spec_.joints[static_cast<std::size_t>(i)]; }
  const Vec3& gravity() const noexcept { return spec_.gravity; }
  /// Joint i in canonical form (axis +z), as the algorithms use it.
  const CanonicalJoint& canonical(int i) const { return canonical_[static_cast<std::size_t>(i)]; }
  /// Total moving mass [kg].
  double total_mass() const noexcept;

  /// Index of the joint with this name, or -1.
  int joint_index(const std::string& name) const noexcept;

  /// True when every joint is revolute about one common axis (in canonical
  /// frames: every fixed rotation after the first is the identity). Then all motion is in the
  /// plane normal to that axis, and forces along it or moments about other
  /// axes never reach a joint torque: the algorithms use exact planar kernels
  /// (scalar angular velocity, 2-D linear velocity, I_zz), several times
  /// cheaper. The paper's SMART3-S2 arm is such a chain.
  bool planar() const noexcept { return planar_; }
  /// Planar kernels: -gravity in joint 0's canonical frame at q = 0.
  const Vec3& base_acceleration_canonical() const noexcept { return base_acc_canonical_; }

 private:
  ModelSpec spec_;
  std::vector<CanonicalJoint> canonical_;
  bool planar_ = false;
  Vec3 base_acc_canonical_ = Vec3::Zero();
};

}  // namespace splitloop::dynamics
