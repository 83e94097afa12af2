// `splitloop excite ROBOT.urdf --out DIR`: an excitation trajectory for
// identification (a finite Fourier series per joint, optimised for the
// condition number of the base regressor within the robot's limits) and
// the scenario that runs it (docs/identification.md).

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/identification/excitation.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/study/identification_path.hpp"
#include "warnings.hpp"

namespace splitloop::app {

int run_excite(const ExciteArgs& a) {
  std::vector<std::string> warnings;
  const study::ExciteOutcome out =
      study::excite({a.urdf, a.out, a.base, a.duration_s, a.options}, &warnings);
  report_warnings(warnings);
  const dynamics::Model& model = out.model;
  const identification::Excitation& e = out.excitation;
  const identification::ExcitationOptions& o = out.options;
  const double periods = out.periods, seconds = out.seconds;
  const std::string& file = out.scenario_file;
  const scenario::Scenario check = scenario::load_scenario(file);
  std::cout << "excitation for '" << model.name() << "': " << o.harmonics << " harmonics of "
            << 1.0 / o.period_s << " Hz (period " << o.period_s << " s, " << periods << " in "
            << a.duration_s << " s), at rest at the start and at each period's end\n"
            << "condition number of the base regressor (" << e.reference.harmonics << " harmonics, "
            << o.samples << " samples per period): " << std::setprecision(4) << e.condition
            << " (best random start " << e.start_condition << ") after " << e.evaluations
            << " candidates in " << seconds << " s\n\n";
  std::cout << std::left << std::setw(14) << "joint" << std::right << std::setw(22)
            << "range reached [deg]" << std::setw(22) << "limits [deg]" << std::setw(14)
            << "|q'| [deg/s]" << std::setw(16) << "|q''| [deg/s2]" << std::setw(14) << "|tau| [N m]"
            << std::setw(10) << "effort\n";
  const double deg = 180.0 / M_PI;
  for (int i = 0; i < model.nv(); ++i) {
    const auto& j = model.joint(i);
    std::ostringstream range, limits;
    range << std::fixed << std::setprecision(1) << e.position_min[i] * deg << " .. "
          << e.position_max[i] * deg;
    limits << std::fixed << std::setprecision(1) << j.limits.lower * deg << " .. "
           << j.limits.upper * deg;
    std::cout << std::left << std::setw(14) << j.name << std::right << std::setw(22) << range.str()
              << std::setw(22) << limits.str() << std::setw(14) << std::setprecision(4)
              << e.velocity_peak[i] * deg << std::setw(16) << e.acceleration_peak[i] * deg
              << std::setw(14) << e.torque_peak[i] << std::setw(9) << j.limits.effort << "\n";
  }
  std::cout << "\nwrote " << file << " (" << check.duration_s << " s, "
            << node::to_string(check.placement) << " placement, "
            << (a.base.empty() ? std::string("the model as the true plant")
                               : "the plant of " + a.base)
            << ")\nnext: splitloop run " << file << " --out " << a.out
            << "/run, then splitloop identify " << a.out << "/run/log.csv --robot " << a.urdf
            << " --out identified.urdf\n";
  return 0;
}

}  // namespace splitloop::app
