#pragma once
// Loading serial arms from URDF (through Debian's urdfdom).
//
// Accepted: a single chain of revolute, continuous and prismatic joints, with
// fixed joints anywhere (their links are merged into the moving body they hang
// from). Each link moved by a non-fixed joint needs an <inertial>. <dynamics
// damping> becomes viscous friction, <dynamics friction> Coulomb friction.
// Every other case throws splitloop::Error naming the file, the element and
// what was expected.

#include <string>

#include "splitloop/dynamics/model.hpp"

namespace splitloop::dynamics {

/// Parses a URDF file into a model spec.
ModelSpec load_urdf_spec(const std::string& path);
/// Parses URDF text; `origin` names it in error messages.
ModelSpec parse_urdf_spec(const std::string& xml, const std::string& origin);
/// load_urdf_spec + Model construction.
Model load_urdf(const std::string& path);

}  // namespace splitloop::dynamics
