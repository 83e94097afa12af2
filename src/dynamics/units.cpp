#include "splitloop/dynamics/units.hpp"

#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "splitloop/core/error.hpp"

namespace splitloop::dynamics {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

struct Accepted {
  JointType type;
  Dim dim;
  Unit unit;
};

// Every unit a value may be written in; the first of each (type, dim) is
// the SI unit, the second the display unit.
constexpr std::array kUnits{
    Accepted{JointType::kRevolute, Dim::kPosition, {"rad", 1.0}},
    Accepted{JointType::kRevolute, Dim::kPosition, {"deg", kDegPerRad}},
    Accepted{JointType::kRevolute, Dim::kVelocity, {"rad/s", 1.0}},
    Accepted{JointType::kRevolute, Dim::kVelocity, {"deg/s", kDegPerRad}},
    Accepted{JointType::kRevolute, Dim::kAcceleration, {"rad/s^2", 1.0}},
    Accepted{JointType::kRevolute, Dim::kAcceleration, {"deg/s^2", kDegPerRad}},
    Accepted{JointType::kRevolute, Dim::kJerk, {"rad/s^3", 1.0}},
    Accepted{JointType::kRevolute, Dim::kJerk, {"deg/s^3", kDegPerRad}},
    Accepted{JointType::kRevolute, Dim::kEffort, {"N m", 1.0}},
    Accepted{JointType::kRevolute, Dim::kEffort, {"N m", 1.0}},
    Accepted{JointType::kRevolute, Dim::kEffort, {"Nm", 1.0}},
    Accepted{JointType::kPrismatic, Dim::kPosition, {"m", 1.0}},
    Accepted{JointType::kPrismatic, Dim::kPosition, {"mm", 1e3}},
    Accepted{JointType::kPrismatic, Dim::kPosition, {"cm", 1e2}},
    Accepted{JointType::kPrismatic, Dim::kPosition, {"um", 1e6}},
    Accepted{JointType::kPrismatic, Dim::kVelocity, {"m/s", 1.0}},
    Accepted{JointType::kPrismatic, Dim::kVelocity, {"mm/s", 1e3}},
    Accepted{JointType::kPrismatic, Dim::kAcceleration, {"m/s^2", 1.0}},
    Accepted{JointType::kPrismatic, Dim::kAcceleration, {"mm/s^2", 1e3}},
    Accepted{JointType::kPrismatic, Dim::kJerk, {"m/s^3", 1.0}},
    Accepted{JointType::kPrismatic, Dim::kJerk, {"mm/s^3", 1e3}},
    Accepted{JointType::kPrismatic, Dim::kEffort, {"N", 1.0}},
    Accepted{JointType::kPrismatic, Dim::kEffort, {"N", 1.0}},
};

const Unit& nth(JointType type, Dim dim, int k) {
  for (const Accepted& a : kUnits)
    if (a.type == type && a.dim == dim && k-- == 0) return a.unit;
  throw std::logic_error("units: no such unit");
}

std::string accepted_list(JointType type, Dim dim) {
  std::string s;
  for (const Accepted& a : kUnits)
    if (a.type == type && a.dim == dim && s.find(cat("'", a.unit.name, "'")) == std::string::npos)
      s += cat(s.empty() ? "" : ", ", "'", a.unit.name, "'");
  return s;
}

const char* kind_word(JointType type) {
  return type == JointType::kPrismatic ? "prismatic" : "revolute";
}

/// "expected ..., found ...": the caller puts where in front.
std::string expected(std::string_view what, std::string_view found) {
  return cat("expected ", what, ", found ", found);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

}  // namespace

Unit si_unit(JointType type, Dim dim) { return nth(type, dim, 0); }
Unit display_unit(JointType type, Dim dim) { return nth(type, dim, 1); }

std::optional<double> parse_value(std::string_view text, JointType type, Dim dim, Plain plain,
                                  std::string& error) {
  const std::string s(trim(text));
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || !std::isfinite(x)) {
    error = expected("a number, with or without its unit", cat("'", s, "'"));
    return std::nullopt;
  }
  const std::string unit(trim(std::string_view(end)));
  if (unit.empty()) {
    if (plain == Plain::kSi) return x;
    if (type == JointType::kRevolute) return x / kDegPerRad;
    if (x == 0.0) return 0.0;  // zero is zero in any unit
    error = expected(cat("a value with its unit for a prismatic joint (", accepted_list(type, dim),
                         "): a bare number here is degrees"),
                     s);
    return std::nullopt;
  }
  for (const Accepted& a : kUnits)
    if (a.type == type && a.dim == dim && unit == a.unit.name) return x / a.unit.per_si;
  error =
      expected(cat("a unit of a ", kind_word(type), " joint's ",
                   dim == Dim::kEffort ? "effort" : "motion", " (", accepted_list(type, dim), ")"),
               cat("'", unit, "'"));
  return std::nullopt;
}

std::string format_value(double si, JointType type, Dim dim, int digits) {
  const Unit u = display_unit(type, dim);
  char text[48];
  std::snprintf(text, sizeof text, "%.*g %s", digits, si * u.per_si, u.name);
  return text;
}

std::vector<JointType> joint_types(const Model& model) {
  std::vector<JointType> out;
  for (int i = 0; i < model.nv(); ++i) out.push_back(model.joint(i).type);
  return out;
}

bool mixed_kinds(const std::vector<JointType>& types) {
  for (const JointType t : types)
    if (t != types.front()) return true;
  return false;
}

}  // namespace splitloop::dynamics
