// `splitloop table2`: the paper's nine cases plus `local` for each reference,
// over several seeds; our table beside the paper's; results.json, report.md,
// per-case traces and the figures.

#include <chrono>
#include <cstdlib>
#include <iostream>

#include "commands.hpp"
#include "progress.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/results/plots.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/study/table2.hpp"
#include "warnings.hpp"

namespace splitloop::app {
namespace {

std::string trace_name(const study::Table2Case& c) {
  std::string s = control::to_string(c.reference) + "_" + node::to_string(c.placement);
  if (c.placement != node::Placement::kLocal)
    s += "_" + std::to_string(static_cast<int>(c.t_max_ms)) + "ms";
  return s + ".csv";
}

/// The figures, by plots/plot_table2.py; what the report says of them.
std::string make_plots(const std::string& out, double& seconds) {
  const results::PlotOutcome p = results::run_plot("plot_table2.py", {out});
  seconds = p.seconds;
  if (!p.ok) return "Plots could not be made (`" + p.command + "`): " + p.output;
  return "Plots made by `plots/plot_table2.py` (installed in share/splitloop/plots; system "
         "python3, matplotlib).";
}

}  // namespace

int run_table2(const Table2Args& a) {
  study::Table2Options opt;
  opt.seeds = a.seeds;
  opt.first_seed = a.seed;
  opt.studies = !a.no_studies;
  opt.batch.threads = a.threads;
  for (const std::string& kv : a.set) opt.overrides.push_back(scenario::parse_override(kv));
  if (a.seeds < 1) throw Error(expected_found("--seeds", ">= 1", std::to_string(a.seeds)));
  // the file as given, once: its warnings, and its errors before the batch starts
  report_warnings(scenario::load_scenario(scenario::data_path(a.scenario), opt.overrides).warnings);
  scenario::prepare_output_folder(a.out);  // before the runs, not after them
  ProgressBar bar("table2");
  std::size_t studies_total = 0;
  opt.batch.progress = [&](std::size_t done, std::size_t total) {
    bar.update(done, total);
    studies_total = total;
  };
  const study::Table2Report report = study::run_table2(scenario::data_path(a.scenario), opt);
  std::cout << study::console_table(report);

  results::make_dirs(a.out + "/traces");
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& c : report.cases)
    results::write_csv(a.out + "/traces/" + trace_name(c.spec), c.runs.front().result.log);
  nlohmann::json results = study::results_json(report);
  for (std::size_t i = 0; i < report.cases.size(); ++i)
    results["cases"][i]["trace"] = "traces/" + trace_name(report.cases[i].spec);
  const double outputs_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  results["timing"]["outputs_s"] = outputs_s;
  results::write_file(a.out + "/results.json", results.dump(1) + "\n");

  double plots_s = 0.0;
  std::string note = "Plots were not made (--no-plots).";
  if (!a.no_plots) note = make_plots(a.out, plots_s);
  results["timing"]["plots_s"] = plots_s;
  results::write_file(a.out + "/results.json", results.dump(1) + "\n");
  std::string md = study::report_markdown(report, note);
  md += "- writing traces and results: " + std::to_string(outputs_s).substr(0, 5) + " s\n";
  md += "- plots: " + std::to_string(plots_s).substr(0, 5) + " s\n";
  results::write_file(a.out + "/report.md", md);
  std::cout << "outputs " << outputs_s << " s, plots " << plots_s << " s\n";
  std::cout << note << "\nwrote " << a.out << "/report.md, results.json, traces/\n";
  return 0;
}

}  // namespace splitloop::app
