// `splitloop identify LOG.csv --robot PRIOR.urdf --out identified.urdf`:
// the robot's base parameters from a logged run, with their standard
// deviations, written back into the prior's URDF as a physically consistent
// model (docs/identification.md).

#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/identification/identify.hpp"
#include "splitloop/identification/realise.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/study/identification_path.hpp"
#include "warnings.hpp"

namespace splitloop::app {
namespace {

void print_validation(const char* title, const identification::Validation& v) {
  std::cout << title << "\n  joint   RMS error [N m]   torque RMS [N m]   relative\n";
  for (int i = 0; i < v.rms_error.size(); ++i)
    std::cout << "  " << std::setw(5) << i + 1 << std::setw(18) << v.rms_error[i] << std::setw(19)
              << v.rms_torque[i] << std::setw(10) << std::setprecision(3) << 100.0 * v.relative()[i]
              << " %" << std::setprecision(6) << "\n";
}

}  // namespace

int run_identify(const IdentifyArgs& a) {
  // where it writes, before the work
  for (const std::string* file : {&a.out, &a.json, &a.residuals})
    if (!file->empty()) scenario::prepare_output_file(*file);
  const study::IdentifyRequest req{a.log, a.robot, a.validate, a.truth, a.columns, a.options};
  std::vector<std::string> warnings;
  const study::IdentifyOutcome o = study::identify(req, &warnings);
  report_warnings(warnings);
  const identification::Estimate& est = o.estimate;
  const identification::Realisation& real = o.realisation;
  std::cout << "identified '" << o.prior.name() << "' from " << a.log << " (" << o.used << ", "
            << o.log_rows << " rows; " << o.data.rows() << " samples at " << o.data.rate_hz
            << " Hz after a " << a.options.cutoff_hz << " Hz zero-phase Butterworth, "
            << est.equations << " torque equations) in " << o.seconds << " s\n";
  std::cout << est.base.rank << " base parameters of " << est.base.layout.size()
            << " standard ones; weighted least squares, condition number " << est.condition
            << "\n\n";
  const Eigen::VectorXd& truth = o.truth;
  std::cout << std::left << std::setw(6) << "#" << std::setw(14) << "estimate" << std::setw(12)
            << "std dev" << std::setw(9) << "%sigma";
  if (truth.size()) std::cout << std::setw(14) << "true" << std::setw(10) << "error %";
  std::cout << "base parameter\n";
  for (int i = 0; i < est.base.rank; ++i) {
    std::cout << std::left << std::setw(6) << i + 1 << std::setw(14) << est.value[i]
              << std::setw(12) << est.std_dev[i] << std::setw(9) << std::setprecision(3)
              << est.relative_std_pct(i);
    if (truth.size()) {
      std::cout << std::setprecision(6) << std::setw(14) << truth[i] << std::setprecision(3)
                << std::setw(10);
      if (truth[i] != 0.0)
        std::cout << 100.0 * (est.value[i] - truth[i]) / std::abs(truth[i]);
      else
        std::cout << "(true 0)";
    }
    std::cout << std::setprecision(6) << est.base.describe(i) << "\n";
  }
  std::cout << "\nresidual sigma per joint [N m]:";
  for (int i = 0; i < est.sigma.size(); ++i) std::cout << " " << est.sigma[i];
  std::cout << "\n\nthe written model: ";
  for (const std::string& note : real.notes) std::cout << note << "\n";
  if (real.offsets.size() > 0)
    std::cout << "torque offsets (not representable in URDF) [N m]: " << real.offsets.transpose()
              << "\n";
  print_validation("\nthe identified model on this log:", o.self);
  if (o.validation) {
    print_validation(cat("\nvalidation on ", a.validate, ":").c_str(), *o.validation);
    print_validation("the prior model on the same log, for comparison:", *o.prior_on_validation);
  }
  if (!a.residuals.empty()) results::write_file(a.residuals, study::residuals_csv(o));
  results::write_file(a.out, study::identified_urdf(req, o));
  std::cout << "\nwrote " << a.out << "\n";
  if (!a.json.empty()) results::write_file(a.json, study::identify_json(req, o).dump(1) + "\n");
  return 0;
}

}  // namespace splitloop::app
