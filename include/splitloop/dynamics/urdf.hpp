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
#include <vector>

#include "splitloop/dynamics/model.hpp"

namespace splitloop::dynamics {

/// A URDF file's text; throws splitloop::Error naming the file when it is
/// missing, not a regular file or unreadable.
std::string read_urdf_text(const std::string& path);
/// Parses a URDF file into a model spec. With `warnings`, fills it with what
/// the file says that is physically implausible for an arm (a value most
/// likely in another unit: limits in degrees, velocities in deg/s, lengths in
/// mm, rpy in degrees, masses in grams, inertias in kg mm^2), each naming the
/// element and the unit probably meant; the model is loaded as written.
ModelSpec load_urdf_spec(const std::string& path, std::vector<std::string>* warnings = nullptr);
/// Parses URDF text; `origin` names it in messages.
ModelSpec parse_urdf_spec(const std::string& xml, const std::string& origin,
                          std::vector<std::string>* warnings = nullptr);
/// load_urdf_spec + Model construction.
Model load_urdf(const std::string& path, std::vector<std::string>* warnings = nullptr);

/// A spec as URDF text: the base link and one link per moving joint, each
/// with the body's mass properties (its fixed links already merged in), the
/// joint's origin, axis, limits and <dynamics damping friction>. Loading the
/// text gives the spec back to rounding (numbers are written shortest
/// round-trip). URDF cannot carry the Stribeck and sign-smoothing friction
/// terms: they are left out. Used for MuJoCo's copy of the true plant.
std::string to_urdf(const ModelSpec& spec);

/// The URDF text `prior_xml` (which parses to a spec with the same joints
/// and links) with `spec`'s mass properties and friction written in:
/// each moving link's <inertial> becomes its body's, the links fixed to it
/// lose theirs (the body's already holds them), each moving joint's
/// <dynamics> is set. Everything else (visuals, collisions, extensions,
/// comments) is kept. Throws splitloop::Error naming the joint or link
/// that does not match.
std::string update_urdf(const std::string& prior_xml, const ModelSpec& spec,
                        const std::string& origin);

}  // namespace splitloop::dynamics
