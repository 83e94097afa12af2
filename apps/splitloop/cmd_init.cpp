// `splitloop init ROBOT.urdf --out CELL.yaml`: a first scenario for any arm,
// commented key by key, that runs as written (study/init.hpp).

#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/study/init.hpp"
#include "warnings.hpp"

namespace splitloop::app {
namespace {}  // namespace

int run_init(const InitArgs& a) {
  if (std::filesystem::exists(a.out) && !a.force)
    throw Error(cat("init: '", a.out, "' exists: give another --out, or --force to replace it"));
  scenario::prepare_output_file(a.out);
  const study::InitResult r = study::init_scenario(a.urdf, a.out, a.options);
  report_warnings(r.warnings);
  results::write_file(a.out, r.yaml);
  std::cout << "wrote " << a.out << ": a sinusoid inside every joint's limits, the true arm "
            << (a.options.plant_urdf.empty()
                    ? cat("the model off by up to ", r.model_error_pct, " %")
                    : a.options.plant_urdf)
            << ", split placement, W_max from tune for the model off by up to " << r.model_error_pct
            << " %";
  if (r.model_error_pct < a.options.model_error_pct)
    std::cout << " (not " << a.options.model_error_pct
              << " %: the arm's coupling through B^-1 cannot take it)";
  std::cout << ":";
  for (double w : r.w_max) std::cout << " " << w;
  std::cout << "\nnext: splitloop run " << a.out << "; splitloop excite " << a.urdf
            << " --out ident --base " << a.out << " (docs/identification.md)\n";
  return 0;
}

}  // namespace splitloop::app
