#pragma once
// Every per-joint value has its joint's unit: a revolute joint's coordinate
// is an angle (rad, shown in deg), a prismatic joint's a length (m, shown in
// mm), and so on for their derivatives and efforts. splitloop holds every
// value in SI; people read it in the display unit (deg, mm), and write it as
// a bare number in the unit the key or flag names, or with a unit of their
// own ("30 deg", "-80 mm", "0.1 m", "2 rad/s"). A bare number is never read
// as a length where degrees are meant: that is refused, naming the joint.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "splitloop/dynamics/model.hpp"

namespace splitloop::dynamics {

/// What a per-joint value measures: the coordinate, a derivative of it
/// (a W_max is a jerk), or the effort.
enum class Dim : std::uint8_t { kPosition, kVelocity, kAcceleration, kJerk, kEffort };

struct Unit {
  const char* name;  // "rad", "mm/s", "N m"
  double per_si;     // a value in this unit is its SI value times this
};

/// The SI unit (rad or m, rad/s or m/s, ..., N m or N).
Unit si_unit(JointType type, Dim dim);
/// What people read: deg or mm (and deg/s, mm/s, ...); efforts in N m or N.
Unit display_unit(JointType type, Dim dim);
/// "deg" or "mm": the display unit of a joint's position.
inline const char* display_name(JointType type) { return display_unit(type, Dim::kPosition).name; }

/// How a bare number reads where a unit may be given.
enum class Plain : std::uint8_t {
  kSi,       // rad or m (and their derivatives)
  kDegrees,  // degrees (and deg/s, ...): a prismatic joint's value needs its unit
};

/// A value of a joint of `type` from text: a bare number (read by `plain`)
/// or "<number> <unit>" / "<number><unit>" with a unit of this kind and
/// dimension (rad, deg; m, mm, cm, um; .../s, .../s^2, .../s^3; N m, N).
/// Returns the SI value, or nothing with `error` saying what was expected
/// and what was found.
std::optional<double> parse_value(std::string_view text, JointType type, Dim dim, Plain plain,
                                  std::string& error);

/// `si` in the display unit, `digits` significant digits: "-80 mm", "30 deg".
std::string format_value(double si, JointType type, Dim dim, int digits = 4);

/// The joints' types, in order.
std::vector<JointType> joint_types(const Model& model);
/// Whether the arm has joints of both kinds (one value cannot then serve all).
bool mixed_kinds(const std::vector<JointType>& types);

}  // namespace splitloop::dynamics
