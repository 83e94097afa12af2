#pragma once
// The module's one MuJoCo loader (private): MuJoCo's XML parser keeps
// global state (its error and warning handlers), so one model loads at a
// time; stepping is per mjData, free.

#include <mujoco/mujoco.h>

#include <string>

namespace splitloop::mujoco {

/// A model from a file, or (`text` non-empty) from that URDF/MJCF text under
/// the in-memory file name `path`. Throws splitloop::Error with MuJoCo's
/// message, naming `what`.
mjModel* load_model(const std::string& path, const std::string& text, const std::string& what);

}  // namespace splitloop::mujoco
