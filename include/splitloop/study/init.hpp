#pragma once
// `splitloop init`: a first scenario for any arm, commented key by key, that
// runs as written. What it chooses from the URDF alone:
//
// - a sinusoid per joint around the middle of its range, its amplitude a
//   quarter of the half-range (at most 30 deg or 0.1 m), its frequency low
//   enough that the peak speed is half the URDF's velocity limit (at most
//   0.25 Hz): inside every limit by construction, checked like any scenario;
// - the true plant: `plant` when given, as it is; else the URDF itself with
//   every inertial parameter and friction coefficient off by up to 10 % (a
//   CAD model's usual error), pinned by a seed;
// - the SOSM's W_max from `tune` for the model off by up to 10 % at margin
//   2 (what a user can state without the true arm), in the split placement
//   at T_max 0; the box shrunk, and said so, when the arm's coupling cannot
//   take 10 %;
// - the friction settings that matter most on a real arm (friction on the
//   RC, on the reference's velocity, the full Coulomb share), each explained.
//
// The plant's integrator copes with any link (plant.md: stiff friction is
// integrated implicitly), so nothing there depends on the arm.

#include <string>
#include <vector>

namespace splitloop::study {

struct InitOptions {
  std::string plant_urdf;         // the true robot ("": the model with its error box)
  double model_error_pct = 10.0;  // the true plant's parameters within +- this of the model's
  double duration_s = 10.0;
  int tune_samples = 32;
};

struct InitResult {
  std::string yaml;                   // the scenario's text
  std::vector<double> w_max;          // what tune chose
  double model_error_pct = 0.0;       // the box W_max is certified for (shrunk if needed)
  std::vector<std::string> warnings;  // the URDF's (and the plant's)
};

/// The scenario for `urdf` to be written at `out` (its paths relative to
/// there). Throws splitloop::Error when the URDF cannot be loaded or no
/// W_max can be certified even for a tenth of the box.
InitResult init_scenario(const std::string& urdf, const std::string& out,
                         const InitOptions& options = {});

}  // namespace splitloop::study
