// `splitloop sweep SCENARIO.yaml --set key=from:step:to --seeds 5`: every
// combination of the swept values, several seeds each, on all cores; a table
// and a plot of RMS against the first swept key.

#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "progress.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/units.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/results/plots.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/study/sweep.hpp"
#include "warnings.hpp"

namespace splitloop::app {
namespace {}  // namespace

int run_sweep(const SweepArgs& a) {
  // Keys with one value are fixed overrides; the others are the sweep's axes.
  study::SweepOptions opt;
  const std::vector<study::SweepAxis> axes = study::sweep_axes(a.set, opt);
  opt.seeds = a.seeds;
  opt.first_seed = a.seed;
  opt.batch.threads = a.threads;
  // the file with the fixed values, once: its warnings, and its errors before the batch
  report_warnings(scenario::load_scenario(a.scenario, opt.fixed).warnings);
  const std::string out = a.out.empty() ? "results/sweep" : a.out;
  scenario::prepare_output_folder(out);  // before the runs, not after them
  ProgressBar bar("sweep");
  opt.batch.progress = [&](std::size_t d, std::size_t t) { bar.update(d, t); };
  const study::SweepResult r = study::run_sweep(a.scenario, axes, opt);

  std::cout << "mean over " << a.seeds << " seeds of eq. 20 RMS, each joint in its unit\n";
  for (const auto& ax : axes) std::cout << std::left << std::setw(22) << ax.key;
  const int n = r.points.empty() ? 0 : static_cast<int>(r.points.front().mean_rms_deg.size());
  for (int j = 1; j <= n; ++j)
    std::cout << std::setw(12)
              << ("joint " + std::to_string(j) + " [" +
                  dynamics::display_name(r.types.empty()
                                             ? dynamics::JointType::kRevolute
                                             : r.types[static_cast<std::size_t>(j - 1)]) +
                  "]");
  std::cout << std::setw(8) << "failed"
            << "tripped\n";
  for (const auto& p : r.points) {
    for (const auto& v : p.values) std::cout << std::left << std::setw(22) << v;
    for (int i = 0; i < n; ++i)
      std::cout << std::setw(12) << std::fixed << std::setprecision(4) << p.mean_rms_deg[i];
    std::cout.unsetf(std::ios::floatfield);
    std::cout << std::setw(8) << p.failed << p.tripped << "\n";
  }
  nlohmann::json j = study::sweep_json(r);
  j["scenario"] = a.scenario;
  j["seeds"] = a.seeds;
  std::cout << r.runs << " runs in " << r.wall_s << " s\n";
  results::write_file(out + "/sweep.json", j.dump(1) + "\n");
  std::cout << "wrote " << out << "/sweep.json";
  if (!a.no_plot) {
    const results::PlotOutcome p =
        results::run_plot("plot_sweep.py", {out + "/sweep.json", out + "/sweep.png"});
    if (p.ok)
      std::cout << " and sweep.png";
    else
      std::cout << " (the plot failed: " << p.command << ": " << p.output << ")";
  }
  std::cout << "\n";
  return 0;
}

}  // namespace splitloop::app
