#pragma once
// The paper's Table 2 in simulation, and the studies beyond it.
//
// Cases: for each reference (step, sin, spline), the paper's three columns
// (central at T_max 0 and 12 ms, split at 30 ms) plus the local placement,
// each over several seeds (seeds change the network delays and the sensor
// grid offsets). Claims checked (issue 3, section 7):
//   split(30 ms) <= 1.5 x central(0 ms), every reference and joint;
//   central(12 ms) >= 3 x central(0 ms), every reference, on some joint.
// Studies for the report: T_max swept to 200 ms and loss to 50 % (where does
// split stop holding?), the beta range each SOSM form tolerates, and the
// plant integrator checked (Euler vs RK4).

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "splitloop/study/sweep.hpp"

namespace splitloop::study {

struct Table2Case {
  control::ReferenceType reference;
  node::Placement placement;
  double t_max_ms;
  std::optional<std::array<double, 3>> paper;  // paper's Table 2 [deg], none for local
  std::string label() const;
};
/// The twelve cases, in table order.
const std::vector<Table2Case>& table2_cases();

struct CaseResult {
  Table2Case spec;
  std::vector<results::RunOutcome> runs;  // one per seed; the first keeps its log for the figures
  Vec mean_rms_deg, mean_rms_settled_deg, mean_max_abs_deg, mean_chattering_nm;
};

struct Check {
  std::string name;
  bool passed = false;
  std::string detail;
};

struct Table2Options {
  int seeds = 5;
  std::uint64_t first_seed = 1;
  bool studies = true;  // the sweeps beyond the paper
  std::vector<scenario::Override>
      overrides;       // --set: applied to every run, before each case's own keys
  BatchOptions batch;  // threads and progress
};

/// The twelve cases run once, and the claims checked on them.
struct CaseSet {
  std::string engine;  // the plant engine they ran on
  std::vector<CaseResult> cases;
  std::vector<Check> checks;
  double wall_s = 0.0;
  std::size_t runs = 0;
  std::uint64_t substeps = 0;
  double simulated_s = 0.0;
};

struct Table2Report {
  std::string base_file;
  Table2Options options;
  std::string engine;  // the plant engine of the cases
  std::vector<CaseResult> cases;
  std::vector<Check> checks;
  // timing of the simulations of the cases alone
  double cases_wall_s = 0.0;
  std::size_t cases_runs = 0;
  std::uint64_t cases_substeps = 0;
  double cases_simulated_s = 0.0;
  // studies (empty when options.studies is false)
  // Split is swept twice: with the scenario's watchdog (safety.stale_ms) and
  // with its bound lifted above any run's length, to tell the guard's limit
  // from the control law's.
  SweepResult t_max_sweep;            // split; reference x T_max (diagnosed: eq. 14's d)
  SweepResult t_max_unguarded_sweep;  // the same, watchdog bound lifted
  SweepResult t_max_central_sweep;    // central; sin; T_max (for contrast)
  SweepResult loss_sweep;             // split at 30 ms; reference x loss
  SweepResult loss_unguarded_sweep;   // the same, watchdog bound lifted
  SweepResult beta_sweep;             // sin; central at 0 ms; form x beta
  SweepResult integrator_sweep;       // sin; split at 30 ms; integrator
  /// The cases and claims again on the other plant engine (MuJoCo's when the
  /// cases ran on splitloop's, and the other way round); empty without
  /// MuJoCo in the build.
  std::optional<CaseSet> engine_study;
  double studies_wall_s = 0.0;
};

Table2Report run_table2(const std::string& base_file, const Table2Options& options);
/// The cases and their claims alone, with `overrides` (then options.overrides
/// and each case's keys) on every run.
CaseSet run_cases(const std::string& base_file, const Table2Options& options,
                  const std::vector<scenario::Override>& overrides = {});

/// results.json: cases (reference, placement, t_max_ms, rms_deg = mean over
/// seeds, and the per-seed values), checks, timing, studies.
nlohmann::json results_json(const Table2Report& report);
/// Our table beside the paper's, for the terminal.
std::string console_table(const Table2Report& report);
/// report.md: a list of sections, one function each (table2_report.cpp);
/// figures are referenced by file name from the manifest below, made by the
/// plot script (share/splitloop/plots/plot_table2.py).
std::string report_markdown(const Table2Report& report, const std::string& plot_note);

/// A figure of the report: the one manifest of names the report, results.json
/// ("figures": id -> file) and the plot script read.
struct ReportFigure {
  std::string id;    // what the plot script knows it by
  std::string file;  // in the output folder
  std::string alt, caption;
  enum class Section { kFigures, kStudies } section;  // studies: only when they ran
};
const std::vector<ReportFigure>& report_figures();
/// Throws splitloop::Error for an id the manifest lacks.
const ReportFigure& report_figure(const std::string& id);

/// Along a split sweep (reference x value), per joint: the last swept value
/// where mean RMS stays within 1.5 x central at 0 ms of the same reference,
/// and the first where it does not.
struct Threshold {
  int joint = 0;
  std::optional<double> holds_up_to;
  std::optional<double> fails_from;
};
std::vector<Threshold> split_thresholds(const Table2Report& r, const SweepResult& sweep,
                                        control::ReferenceType ref);

/// Analysis helpers, exposed for tests.
const CaseResult* find_case(const Table2Report& r, control::ReferenceType ref, node::Placement p,
                            double t_max_ms);
/// The beta values of a beta sweep point set where every seed stayed stable
/// (finite, max |e| < 5 deg) for one form.
std::vector<double> stable_betas(const SweepResult& beta_sweep, const std::string& form);

}  // namespace splitloop::study
