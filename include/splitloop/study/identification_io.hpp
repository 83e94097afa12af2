#pragma once
// The files of the identification path (docs/identification.md): a logged
// run read as a motion log, and the excitation scenario `splitloop excite`
// writes.

#include <string>

#include "splitloop/control/reference.hpp"
#include "splitloop/identification/identify.hpp"
#include "splitloop/node/run_record.hpp"

namespace splitloop::study {

/// Which logged signals identification reads.
struct LogColumns {
  /// Positions: "qm" (the sensors' reading), "q" (a simulated run's truth),
  /// or "auto": qm when the log has it, else q.
  std::string positions = "auto";
  /// Torque: "u" (commanded) or "tau" (applied, when the log has it).
  std::string torque = "u";
};

/// Reads t, the positions and the torques from any CSV with a header (a
/// splitloop log, or a robot's own log with those column names); throws
/// splitloop::Error naming the file and the column that is missing.
identification::MotionLog read_motion_log(const std::string& path, const LogColumns& columns,
                                          std::string* used = nullptr);

/// The same signals from a run in this process (qm is the sensors' reading,
/// q the truth, tau the applied torque); throws splitloop::Error when the
/// log lacks the columns asked for.
identification::MotionLog motion_log(const node::RunLog& run, const LogColumns& columns);

/// The scenario that runs an excitation, to be written to the file `out`:
/// the `base` scenario file's plant, uncertainty, sensors, timing, network
/// and safety when one is given, with the robot `urdf` as the model (every
/// path rewritten to be read from the folder of `out`),
/// the Fourier `reference`, a computed-torque PD law (safe on a poor model,
/// and smooth: a sliding-mode law's chattering would be in the torques the
/// identification reads), the local placement at 1 kHz, the arm starting at
/// rest on the reference, `duration_s` long. YAML text; loading it gives
/// back that reference exactly.
std::string excitation_scenario(const control::ReferenceSpec& reference, const std::string& urdf,
                                const std::string& base, double duration_s, const std::string& out);

}  // namespace splitloop::study
