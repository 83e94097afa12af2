// `splitloop networks`: the split and central placements on every shipped
// network profile, with bursts of loss laid over it, under both watchdogs and
// with replicated MCs, several seeds each; results.json, report.md and the
// figure (docs/networks.md, "The study").

#include <iostream>

#include "commands.hpp"
#include "progress.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/results/plots.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/study/networks.hpp"
#include "warnings.hpp"

namespace splitloop::app {

int run_networks(const NetworksArgs& a) {
  study::NetworksOptions opt = a.options;
  opt.scenario = scenario::data_path(a.options.scenario);
  opt.batch.threads = a.threads;
  for (const std::string& kv : a.set) opt.set.push_back(scenario::parse_override(kv));
  // the base as given, once: its warnings, and its errors before the batch
  report_warnings(scenario::load_scenario(opt.scenario, opt.set).warnings);
  scenario::prepare_output_folder(a.out);  // before the runs, not after them
  ProgressBar bar("networks");
  opt.batch.progress = [&](std::size_t done, std::size_t total) { bar.update(done, total); };
  const study::NetworksResult r = study::run_networks(opt);
  nlohmann::json j = study::networks_json(r);
  j["scenario"] = a.options.scenario;
  results::write_file(a.out + "/results.json", j.dump(1) + "\n");
  std::string note = "The figure was not made (--no-plots).";
  if (!a.no_plots) {
    const results::PlotOutcome p =
        results::run_plot("plot_networks.py", {a.out + "/results.json", a.out + "/networks.png"});
    note = p.ok ? "![RMS against burst length](networks.png)\n\nMade by `plots/plot_networks.py` "
                  "(installed in share/splitloop/plots; system python3, matplotlib)."
                : "The figure could not be made (`" + p.command + "`): " + p.output;
  }
  const std::string md = study::networks_report(r, note);
  results::write_file(a.out + "/report.md", md);
  std::cout << md << "\n"
            << r.runs << " runs in " << r.wall_s << " s; wrote " << a.out
            << "/report.md, results.json" << (a.no_plots ? "" : ", networks.png") << "\n";
  return 0;
}

}  // namespace splitloop::app
