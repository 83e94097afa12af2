#include "splitloop/experiment/table2.hpp"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <optional>
#include <sstream>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/experiment/outputs.hpp"
#include "yaml_reader.hpp"

namespace splitloop::experiment {
namespace {

using control::ReferenceType;
using node::Placement;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string fmt(double x, int precision = 4) {
  if (!std::isfinite(x)) return "diverged";
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision) << x;
  return os.str();
}

std::string ref_name(ReferenceType r) { return control::to_string(r); }

const std::vector<double> kTmaxValues = {0,  5,  10, 15,  20,  25,  30,  40,
                                         50, 60, 80, 100, 125, 150, 175, 200};
const std::vector<double> kLossValues = {0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.9, 0.99, 1.0};
const std::vector<double> kBetaValues = {1, 2, 3, 5, 7, 10, 15, 20, 30, 40};
// The watchdog bound of the unguarded sweeps [ms]: longer than any run, so
// the RC never goes safe on a late n^ and the law alone is measured.
const char* const kLiftedStaleMs = "100000";

std::vector<std::string> texts(const std::vector<double>& xs) {
  std::vector<std::string> out;
  for (double x : xs) {
    std::ostringstream os;
    os << x;
    out.push_back(os.str());
  }
  return out;
}

/// Point of a sweep with these axis values, or nullptr.
const SweepPoint* point(const SweepResult& s, const std::vector<std::string>& values) {
  for (const auto& p : s.points)
    if (p.values == values) return &p;
  return nullptr;
}

}  // namespace

std::string Table2Case::label() const {
  std::string s = node::to_string(placement);
  if (placement != Placement::kLocal) s += cat(", T_max ", t_max_ms, " ms");
  return s;
}

const std::vector<Table2Case>& table2_cases() {
  static const std::vector<Table2Case> cases = [] {
    // The paper's Table 2 [deg RMS], joints 1/2/3: central w/o jitter,
    // central with jitter <= 12 ms, split with jitter <= 30 ms.
    const std::array<std::array<double, 3>, 3> paper[3] = {
        {{{0.0179, 0.0528, 0.0794}, {0.0585, 0.7718, 0.2128}, {0.0069, 0.0470, 0.0833}}},
        {{{0.0200, 0.0906, 0.2201}, {0.1558, 0.8339, 0.6524}, {0.0232, 0.1280, 0.2490}}},
        {{{1.529, 0.2911, 0.1772}, {1.9012, 0.5625, 0.7612}, {1.4858, 0.2725, 0.1948}}}};
    const ReferenceType refs[3] = {ReferenceType::kStep, ReferenceType::kSin,
                                   ReferenceType::kSpline};
    std::vector<Table2Case> v;
    for (int r = 0; r < 3; ++r) {
      v.push_back({refs[r], Placement::kLocal, 0.0, std::nullopt});
      v.push_back({refs[r], Placement::kCentral, 0.0, paper[r][0]});
      v.push_back({refs[r], Placement::kCentral, 12.0, paper[r][1]});
      v.push_back({refs[r], Placement::kSplit, 30.0, paper[r][2]});
    }
    return v;
  }();
  return cases;
}

const CaseResult* find_case(const Table2Report& r, ReferenceType ref, Placement p,
                            double t_max_ms) {
  for (const auto& c : r.cases)
    if (c.spec.reference == ref && c.spec.placement == p && c.spec.t_max_ms == t_max_ms) return &c;
  return nullptr;
}

std::vector<Threshold> split_thresholds(const Table2Report& r, const SweepResult& sweep,
                                        ReferenceType ref) {
  std::vector<Threshold> out;
  const CaseResult* c0 = find_case(r, ref, Placement::kCentral, 0);
  if (!c0 || sweep.axes.empty()) return out;
  std::vector<double> xs;
  for (const auto& v : sweep.axes.back().values) xs.push_back(std::stod(v));
  for (int j = 0; j < c0->mean_rms_deg.size(); ++j) {
    Threshold t;
    t.joint = j;
    for (double x : xs) {
      const SweepPoint* p = point(sweep, {ref_name(ref), texts({x})[0]});
      if (!p || t.fails_from) continue;
      const double v = p->mean_rms_deg[j];
      if (std::isfinite(v) && p->failed == 0 && v <= 1.5 * c0->mean_rms_deg[j])
        t.holds_up_to = x;
      else
        t.fails_from = x;
    }
    out.push_back(t);
  }
  return out;
}

std::vector<double> stable_betas(const SweepResult& s, const std::string& form) {
  std::vector<double> out;
  for (const auto& p : s.points) {
    if (p.values.size() != 2 || p.values[0] != form) continue;
    bool all = !p.runs.empty();
    for (const auto& r : p.runs) all = all && stable(r);
    if (all) out.push_back(std::stod(p.values[1]));
  }
  return out;
}

Table2Report run_table2(const std::string& base_file, const Table2Options& options) {
  Table2Report report;
  report.base_file = base_file;
  report.options = options;

  // --- the cases: one batch for all, so both cores stay busy
  std::vector<Scenario> scenarios;
  for (const Table2Case& c : table2_cases()) {
    SweepOptions so;
    so.seeds = options.seeds;
    so.first_seed = options.first_seed;
    so.fixed = {{"reference.type", ref_name(c.reference)},
                {"placement", node::to_string(c.placement)},
                {"network.t_max_ms", texts({c.t_max_ms})[0]}};
    for (Scenario& s : sweep_scenarios(base_file, {}, so)) scenarios.push_back(std::move(s));
  }
  BatchOptions batch = options.batch;
  const auto seeds = static_cast<std::size_t>(options.seeds);
  batch.keep_log = [seeds](std::size_t i) { return i % seeds == 0; };
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<RunOutcome> outcomes = run_batch(scenarios, batch);
  report.cases_wall_s = seconds_since(t0);
  report.cases_runs = outcomes.size();

  for (std::size_t c = 0; c < table2_cases().size(); ++c) {
    CaseResult cr;
    cr.spec = table2_cases()[c];
    for (std::size_t s = 0; s < seeds; ++s) {
      RunOutcome& r = outcomes[c * seeds + s];
      if (!r.error.empty()) throw Error(cat("table2 case ", cr.spec.label(), ": ", r.error));
      report.cases_substeps += r.result.plant.substeps;
      report.cases_simulated_s += r.scenario.duration_s;
      cr.runs.push_back(std::move(r));
    }
    cr.mean_rms_deg = mean_of(cr.runs, &Metrics::rms_deg);
    cr.mean_rms_settled_deg = mean_of(cr.runs, &Metrics::rms_settled_deg);
    cr.mean_max_abs_deg = mean_of(cr.runs, &Metrics::max_abs_deg);
    cr.mean_chattering_nm = mean_of(cr.runs, &Metrics::chattering_nm);
    report.cases.push_back(std::move(cr));
  }

  // --- the claims
  for (ReferenceType ref : {ReferenceType::kStep, ReferenceType::kSin, ReferenceType::kSpline}) {
    const CaseResult* c0 = find_case(report, ref, Placement::kCentral, 0);
    const CaseResult* c12 = find_case(report, ref, Placement::kCentral, 12);
    const CaseResult* s30 = find_case(report, ref, Placement::kSplit, 30);
    Check split{cat("split at 30 ms <= 1.5 x central at 0 ms, every joint: ", ref_name(ref)), true,
                ""};
    Check central{cat("central at 12 ms >= 3 x central at 0 ms, some joint: ", ref_name(ref)),
                  false, ""};
    for (int j = 0; j < c0->mean_rms_deg.size(); ++j) {
      const double rs = s30->mean_rms_deg[j] / c0->mean_rms_deg[j];
      const double rc = c12->mean_rms_deg[j] / c0->mean_rms_deg[j];
      split.passed = split.passed && std::isfinite(rs) && rs <= 1.5;
      central.passed = central.passed || (std::isfinite(rc) && rc >= 3.0);
      split.detail += cat(j ? ", " : "", "joint ", j + 1, " ", fmt(rs, 2), "x");
      central.detail += cat(j ? ", " : "", "joint ", j + 1, " ", fmt(rc, 1), "x");
    }
    report.checks.push_back(split);
    report.checks.push_back(central);
  }

  if (!options.studies) return report;
  const auto t1 = std::chrono::steady_clock::now();
  SweepOptions so;
  so.seeds = options.seeds;
  so.first_seed = options.first_seed;
  so.batch = options.batch;
  const SweepAxis refs{"reference.type", {"step", "sin", "spline"}};
  const SweepAxis t_max{"network.t_max_ms", texts(kTmaxValues)};
  const SweepAxis loss{"network.loss", texts(kLossValues)};
  so.fixed = {{"placement", "split"}, {"diagnose_model_term", "true"}};
  report.t_max_sweep = run_sweep(base_file, {refs, t_max}, so);
  so.fixed.push_back({"safety.stale_ms", kLiftedStaleMs});
  report.t_max_unguarded_sweep = run_sweep(base_file, {refs, t_max}, so);
  so.fixed = {{"placement", "central"}, {"reference.type", "sin"}};
  report.t_max_central_sweep = run_sweep(base_file, {t_max}, so);
  so.fixed = {{"placement", "split"}, {"network.t_max_ms", "30"}, {"diagnose_model_term", "true"}};
  report.loss_sweep = run_sweep(base_file, {refs, loss}, so);
  so.fixed.push_back({"safety.stale_ms", kLiftedStaleMs});
  report.loss_unguarded_sweep = run_sweep(base_file, {refs, loss}, so);
  so.fixed = {{"reference.type", "sin"}, {"placement", "split"}, {"network.t_max_ms", "30"}};
  report.integrator_sweep = run_sweep(base_file, {{"plant.integrator", {"euler", "rk4"}}}, so);
  so.seeds = std::min(options.seeds, 3);
  so.fixed = {{"reference.type", "sin"}, {"placement", "central"}, {"network.t_max_ms", "0"}};
  report.beta_sweep = run_sweep(
      base_file,
      {{"controller.form", {"paper", "compensated"}}, {"controller.beta", texts(kBetaValues)}}, so);
  report.studies_wall_s = seconds_since(t1);
  return report;
}

nlohmann::json results_json(const Table2Report& r) {
  nlohmann::json j;
  j["base_scenario"] = r.base_file;
  j["seeds"] = r.options.seeds;
  j["first_seed"] = r.options.first_seed;
  j["metric"] = "eq. 20 RMS of q_d - q (true plant) in degrees, mean over seeds";
  j["cases"] = nlohmann::json::array();
  for (const CaseResult& c : r.cases) {
    nlohmann::json cj = {{"reference", ref_name(c.spec.reference)},
                         {"placement", node::to_string(c.spec.placement)},
                         {"t_max_ms", c.spec.t_max_ms},
                         {"label", c.spec.label()},
                         {"rms_deg", to_json(c.mean_rms_deg)},
                         {"rms_settled_deg", to_json(c.mean_rms_settled_deg)},
                         {"max_abs_deg", to_json(c.mean_max_abs_deg)},
                         {"chattering_nm", to_json(c.mean_chattering_nm)},
                         {"settling_s", c.runs.front().scenario.settling_s},
                         {"duration_s", c.runs.front().scenario.duration_s}};
    nlohmann::json per_seed = nlohmann::json::array(), per_seed_settled = nlohmann::json::array();
    nlohmann::json seeds = nlohmann::json::array();
    for (const auto& run : c.runs) {
      per_seed.push_back(to_json(run.metrics.rms_deg));
      per_seed_settled.push_back(to_json(run.metrics.rms_settled_deg));
      seeds.push_back(run.scenario.seed);
    }
    cj["seeds"] = seeds;
    cj["rms_deg_per_seed"] = per_seed;
    cj["rms_settled_deg_per_seed"] = per_seed_settled;
    cj["paper_rms_deg"] = c.spec.paper ? nlohmann::json(*c.spec.paper) : nlohmann::json(nullptr);
    cj["first_seed_metrics"] = to_json(c.runs.front().metrics);
    j["cases"].push_back(cj);
  }
  j["checks"] = nlohmann::json::array();
  for (const Check& c : r.checks)
    j["checks"].push_back({{"name", c.name}, {"passed", c.passed}, {"detail", c.detail}});
  j["timing"] = {{"cases_wall_s", r.cases_wall_s},
                 {"cases_runs", r.cases_runs},
                 {"cases_plant_substeps", r.cases_substeps},
                 {"cases_simulated_s", r.cases_simulated_s},
                 {"studies_wall_s", r.studies_wall_s}};
  if (r.options.studies) {
    j["studies"] = {{"t_max", sweep_json(r.t_max_sweep)},
                    {"t_max_unguarded", sweep_json(r.t_max_unguarded_sweep)},
                    {"t_max_central", sweep_json(r.t_max_central_sweep)},
                    {"loss", sweep_json(r.loss_sweep)},
                    {"loss_unguarded", sweep_json(r.loss_unguarded_sweep)},
                    {"beta", sweep_json(r.beta_sweep)},
                    {"integrator", sweep_json(r.integrator_sweep)}};
    nlohmann::json th = nlohmann::json::object();
    for (ReferenceType ref : {ReferenceType::kStep, ReferenceType::kSin, ReferenceType::kSpline}) {
      const auto tj = [](const std::vector<Threshold>& ts) {
        nlohmann::json a = nlohmann::json::array();
        for (const auto& t : ts)
          a.push_back({{"joint", t.joint + 1},
                       {"holds_up_to",
                        t.holds_up_to ? nlohmann::json(*t.holds_up_to) : nlohmann::json(nullptr)},
                       {"fails_from",
                        t.fails_from ? nlohmann::json(*t.fails_from) : nlohmann::json(nullptr)}});
        return a;
      };
      th[ref_name(ref)] = {
          {"t_max_ms", tj(split_thresholds(r, r.t_max_sweep, ref))},
          {"t_max_ms_unguarded", tj(split_thresholds(r, r.t_max_unguarded_sweep, ref))},
          {"loss", tj(split_thresholds(r, r.loss_sweep, ref))},
          {"loss_unguarded", tj(split_thresholds(r, r.loss_unguarded_sweep, ref))}};
      const CaseResult* c0 = find_case(r, ref, Placement::kCentral, 0);
      th[ref_name(ref)]["central_0ms_rms_deg"] = to_json(c0->mean_rms_deg);
    }
    j["studies"]["split_limits"] = th;
    j["studies"]["beta"]["stable_betas"] = {
        {"paper", stable_betas(r.beta_sweep, "paper")},
        {"compensated", stable_betas(r.beta_sweep, "compensated")}};
  }
  return j;
}

std::string console_table(const Table2Report& r) {
  std::ostringstream os;
  os << "Table 2: eq. 20 RMS tracking error [deg], whole run, mean of " << r.options.seeds
     << " seeds -- ours (paper)\n";
  os << std::left << std::setw(8) << "ref" << std::setw(22) << "placement";
  for (int j = 1; j <= 3; ++j) os << std::setw(20) << cat("joint ", j);
  os << "\n";
  for (const CaseResult& c : r.cases) {
    os << std::left << std::setw(8) << ref_name(c.spec.reference) << std::setw(22)
       << c.spec.label();
    for (int j = 0; j < c.mean_rms_deg.size() && j < 3; ++j) {
      std::string cell = fmt(c.mean_rms_deg[j]);
      if (c.spec.paper) cell += " (" + fmt((*c.spec.paper)[static_cast<std::size_t>(j)]) + ")";
      os << std::setw(20) << cell;
    }
    os << "\n";
  }
  os << "\n";
  for (const Check& c : r.checks)
    os << (c.passed ? "PASS  " : "FAIL  ") << c.name << "  [" << c.detail << "]\n";
  os << "\nsimulations: " << r.cases_runs << " runs, " << fmt(r.cases_simulated_s, 0)
     << " s simulated, " << r.cases_substeps << " plant substeps in " << fmt(r.cases_wall_s, 3)
     << " s wall (" << fmt(static_cast<double>(r.cases_substeps) / r.cases_wall_s / 1e6, 2)
     << " M substeps/s, " << fmt(r.cases_simulated_s / r.cases_wall_s, 0) << "x real time)\n";
  if (r.options.studies)
    os << "studies (sweeps beyond the paper): " << fmt(r.studies_wall_s, 2) << " s\n";
  return os.str();
}

namespace {

std::string md_row(const std::vector<std::string>& cells) {
  std::string s = "|";
  for (const auto& c : cells) s += " " + c + " |";
  return s + "\n";
}

std::string vec_cells(const Vec& v, int precision = 4) {
  std::string s;
  for (int i = 0; i < v.size(); ++i) s += (i ? " / " : "") + fmt(v[i], precision);
  return s;
}

/// "joint 1 holds to 30 ms, fails from 40 ms; ..." for one sweep's thresholds.
std::string threshold_text(const std::vector<Threshold>& ts, double scale, const char* unit,
                           const char* top) {
  std::string out;
  for (const Threshold& t : ts) {
    out += out.empty() ? "" : "; ";
    out += cat("joint ", t.joint + 1, " ");
    if (!t.fails_from)
      out += cat("holds to ", top, unit);
    else if (!t.holds_up_to)
      out += cat("fails already at ", fmt(*t.fails_from * scale, 0), unit);
    else
      out += cat("holds to ", fmt(*t.holds_up_to * scale, 0), unit, ", fails from ",
                 fmt(*t.fails_from * scale, 0), unit);
  }
  return out;
}

}  // namespace

std::string report_markdown(const Table2Report& r, const std::string& plot_note) {
  std::ostringstream md;
  const Scenario& base = r.cases.front().runs.front().scenario;
  md << "# Table 2 in simulation\n\n";
  md << "Generated by `splitloop table2` from `" << r.base_file << "` (" << r.options.seeds
     << " seeds from " << r.options.first_seed
     << "). Every number below was computed by this run; rerunning with the same seeds gives the "
        "same "
        "numbers.\n\n";
  md << "Error: `q_d - q` of the true plant, sampled at " << base.log_rate_hz
     << " Hz by the logger; RMS by eq. 20 (`N - 1`), in degrees, mean over seeds. Runs last "
     << base.duration_s << " s; \"settled\" drops the first " << base.settling_s << " s.\n\n";

  md << "## Ours beside the paper's\n\n";
  md << md_row({"reference", "placement", "ours, whole run (j1 / j2 / j3)", "ours, settled",
                "paper (real robot)", "periods beyond a velocity limit"});
  md << md_row({"---", "---", "---", "---", "---", "---"});
  for (const CaseResult& c : r.cases) {
    std::string paper = "-";
    if (c.spec.paper) {
      paper.clear();
      for (std::size_t j = 0; j < 3; ++j) paper += (j ? " / " : "") + fmt((*c.spec.paper)[j]);
    }
    std::uint64_t fast = 0;
    for (const auto& run : c.runs) fast += run.metrics.safety.velocity_violations;
    md << md_row({ref_name(c.spec.reference), c.spec.label(), vec_cells(c.mean_rms_deg),
                  vec_cells(c.mean_rms_settled_deg), paper,
                  cat(fmt(static_cast<double>(fast) / static_cast<double>(c.runs.size()), 0), " / ",
                      c.runs.front().metrics.samples)});
  }
  md << "\nPer-seed values are in `results.json` (`rms_deg_per_seed`). The last column counts the "
        "RC "
        "periods (mean over seeds) where some joint's estimated velocity exceeded its limit: the "
        "RC's "
        "guard only counts them here (`safety.trip_on_limits: false`); on a guarded cell, a "
        "non-zero "
        "count means the arm would have been stopped.\n\n";

  md << "## The paper's claims\n\n";
  for (const Check& c : r.checks)
    md << "- **" << (c.passed ? "holds" : "does not hold") << "**: " << c.name << " (" << c.detail
       << ")\n";
  md << "\n";

  md << "## What drives our absolute numbers\n\n"
     << "We did not tune the plant to the paper's numbers. They differ because the plant is a "
        "model; "
        "these choices set them:\n\n"
     << "- **Start**: the arm is placed on its reference at t = 0 (`robot.start: "
     << to_string(base.start) << "`), so the sinusoid has no start transient; the step (2 deg at "
     << base.reference.step_time_s
     << " s) is dominated by its transient, hence the settled column; the spline's velocity "
        "corners "
        "(q_d'' and q_d''' are Dirac impulses, taken as 0) cost joint 1 most, whose W_max = 230 "
        "rad/s^3 "
        "is smallest for ~100 kg m^2 of inertia.\n"
     << "- **Sensor**: resolver quantisation " << fmt(base.plant.quantisation[0] * 1e6, 2)
     << " urad (2^20 counts per revolution, assumed) on a grid offset drawn per seed; no noise.\n"
     << "- **Velocity**: filtered difference at " << fmt(base.estimator.cutoff_hz, 0)
     << " Hz on the RC; the exact-sign Coulomb term of n^ flips on its noise near zero velocity.\n"
     << "- **Mismatch**: masses, centres of mass, inertias and friction off by 5-20 %, Stribeck "
        "breakaway (x"
     << base.uncertainty.stribeck_ratio << ") the model lacks, actuator lag "
     << fmt(base.plant.actuator_time_constant[0] * 1e3, 1) << " ms (see the scenario file).\n"
     << "- **beta** = " << base.law.sosm.beta << " 1/s (not given in the paper), "
     << (base.law.sosm.form == control::SosmForm::kPaper ? "paper" : "compensated") << " form.\n"
     << "- **Timing**: RC and MC at 1 kHz, MC phase 0.5 ms after the RC; local at 500 Hz with 1 ms "
        "of "
        "computation; base network latency "
     << base.downlink.base_latency_ms << " ms.\n\n";

  md << "## Figures\n\n" << plot_note << "\n\n";
  md << "![Figure 7](fig7_step.png)\n\n*Like the paper's Figure 7: step reference, central with "
        "jitter <= 12 ms (left) vs split with jitter <= 30 ms (right).*\n\n";
  md << "![Figure 8](fig8_sin.png)\n\n*Like Figure 8: sinusoidal reference tracked by split, "
        "jitter "
        "<= 30 ms.*\n\n";
  md << "![Figure 9](fig9_spline.png)\n\n*Like Figure 9: spline reference tracked by split, jitter "
        "<= 30 ms.*\n\n";
  md << "![Figure 10](fig10_error.png)\n\n*Like Figure 10: tracking error of split (30 ms, bold) "
        "against central (12 ms, thin), sinusoidal reference.*\n\n";

  if (r.options.studies) {
    const double stale_ms = static_cast<double>(base.safety.stale_after) * 1e-6;
    const std::string guard = cat("watchdog ", fmt(stale_ms, 0), " ms");
    md << "## Beyond the paper: where split stops holding\n\n"
       << "Split swept in T_max (0 to 200 ms) and, at 30 ms, in loss (0 to 50 %, and on to "
          "100 %), every reference, "
       << r.options.seeds
       << " seeds per point, twice: with the scenario's watchdog (the RC enters its safe state, "
          "holding its position, when the newest n^ is older than safety.stale_ms = "
       << fmt(stale_ms, 0)
       << " ms: docs/safety.md) and with that bound lifted to 100 s, which measures the control "
          "law alone. Holding means: mean RMS within 1.5x of central at 0 ms of the same "
          "reference (the table's case), on that joint. ![split vs T_max](sweep_t_max.png) "
          "![split vs loss](sweep_loss.png)\n\n";
    for (ReferenceType ref : {ReferenceType::kStep, ReferenceType::kSin, ReferenceType::kSpline}) {
      const CaseResult* c0 = find_case(r, ref, Placement::kCentral, 0);
      md << "### " << ref_name(ref) << "\n\n"
         << "With the " << guard
         << ": T_max: " << threshold_text(split_thresholds(r, r.t_max_sweep, ref), 1, " ms", "200")
         << ". Loss at 30 ms: "
         << threshold_text(split_thresholds(r, r.loss_sweep, ref), 100, " %", "100") << ".\n\n"
         << "Watchdog lifted: T_max: "
         << threshold_text(split_thresholds(r, r.t_max_unguarded_sweep, ref), 1, " ms", "200")
         << ". Loss at 30 ms: "
         << threshold_text(split_thresholds(r, r.loss_unguarded_sweep, ref), 100, " %", "100")
         << ".\n\n";
      md << md_row({"T_max [ms]", "split RMS [deg], " + guard, "ratio to central at 0 ms",
                    "periods safe", "oldest n^ [ms]", "split RMS [deg], watchdog lifted",
                    "ratio to central at 0 ms", "age of n^ p99 [ms]", "eq. 14 d: RMS [N m]",
                    "d: p99 [N m]"});
      md << md_row({"---", "---", "---", "---", "---", "---", "---", "---", "---", "---"});
      for (double t : kTmaxValues) {
        const std::vector<std::string> at = {ref_name(ref), texts({t})[0]};
        const SweepPoint* pg = point(r.t_max_sweep, at);
        const SweepPoint* pu = point(r.t_max_unguarded_sweep, at);
        if (!pg || !pu) continue;
        const Metrics& m = pu->runs.front().metrics;
        md << md_row(
            {texts({t})[0], vec_cells(pg->mean_rms_deg),
             vec_cells(pg->mean_rms_deg.cwiseQuotient(c0->mean_rms_deg), 2),
             fmt(mean_safe_periods(*pg), 0), fmt(oldest_command_ms(*pg), 0),
             vec_cells(pu->mean_rms_deg),
             vec_cells(pu->mean_rms_deg.cwiseQuotient(c0->mean_rms_deg), 2),
             fmt(m.command_age_ms.p99, 1),
             m.model_term_error_rms_nm.size() ? vec_cells(m.model_term_error_rms_nm, 1) : "-",
             m.model_term_error_p99_nm.size() ? vec_cells(m.model_term_error_p99_nm, 1) : "-"});
      }
      md << "\n"
         << md_row({"loss at 30 ms [%]", "ratio to central at 0 ms, " + guard, "periods safe",
                    "oldest n^ [ms]", "ratio, watchdog lifted"});
      md << md_row({"---", "---", "---", "---", "---"});
      for (double l : kLossValues) {
        const std::vector<std::string> at = {ref_name(ref), texts({l})[0]};
        const SweepPoint* pg = point(r.loss_sweep, at);
        const SweepPoint* pu = point(r.loss_unguarded_sweep, at);
        if (!pg || !pu) continue;
        md << md_row({fmt(l * 100, 0),
                      vec_cells(pg->mean_rms_deg.cwiseQuotient(c0->mean_rms_deg), 2),
                      fmt(mean_safe_periods(*pg), 0), fmt(oldest_command_ms(*pg), 0),
                      vec_cells(pu->mean_rms_deg.cwiseQuotient(c0->mean_rms_deg), 2)});
      }
      md << "\n";
    }
    md << "Central, for contrast (sinusoid, " << guard << "): RMS ";
    for (double t : {0.0, 12.0, 30.0, 100.0, 200.0}) {
      const SweepPoint* pc = point(r.t_max_central_sweep, {texts({t})[0]});
      if (pc) md << "at " << t << " ms " << vec_cells(pc->mean_rms_deg) << "; ";
    }
    md << "it degrades from the first millisecond of jitter.\n\n";

    // What the sweeps say, from the sweeps: where each form of the sweep first
    // fails, and whether the RC was in its safe state there.
    struct FirstFailure {
      std::string where;
      const SweepPoint* point = nullptr;
    };
    const auto first_failures = [&](const SweepResult& sw, const char* axis, double scale,
                                    const char* unit) {
      std::vector<FirstFailure> out;
      for (ReferenceType ref :
           {ReferenceType::kStep, ReferenceType::kSin, ReferenceType::kSpline}) {
        std::optional<double> first;
        for (const Threshold& t : split_thresholds(r, sw, ref))
          if (t.fails_from && (!first || *t.fails_from < *first)) first = t.fails_from;
        if (first)
          out.push_back({cat(ref_name(ref), " at ", axis, " ", fmt(*first * scale, 0), unit),
                         point(sw, {ref_name(ref), texts({*first})[0]})});
      }
      return out;
    };
    std::vector<FirstFailure> guarded = first_failures(r.t_max_sweep, "T_max", 1, " ms");
    for (auto& f : first_failures(r.loss_sweep, "loss", 100, " %")) guarded.push_back(f);
    std::vector<FirstFailure> lifted = first_failures(r.t_max_unguarded_sweep, "T_max", 1, " ms");
    for (auto& f : first_failures(r.loss_unguarded_sweep, "loss", 100, " %")) lifted.push_back(f);

    md << "**What the sweeps say.** ";
    if (lifted.empty())
      md << "With the watchdog lifted, split never leaves the 1.5x band: not at T_max = 200 ms, "
            "not at 50 % loss, and not even at 100 % downlink loss, where n^ never arrives and "
            "the RC adds its own g^(q) in its place. ";
    else {
      md << "With the watchdog lifted, split first leaves the band at ";
      for (std::size_t i = 0; i < lifted.size(); ++i) md << (i ? ", " : "") << lifted[i].where;
      md << ". ";
    }
    if (guarded.empty()) {
      md << "With the " << guard << " it never leaves the band either.\n\n";
    } else {
      std::vector<std::string> safe, not_safe;
      for (const auto& f : guarded)
        (f.point && mean_safe_periods(*f.point) > 0 ? safe : not_safe)
            .push_back(cat(f.where, " (oldest n^ ",
                           fmt(f.point ? oldest_command_ms(*f.point) : 0, 0), " ms, ",
                           fmt(f.point ? mean_safe_periods(*f.point) : 0, 0), " periods safe)"));
      md << "With the " << guard << ", split first leaves the band at ";
      for (std::size_t i = 0; i < guarded.size(); ++i) md << (i ? ", " : "") << guarded[i].where;
      md << ". ";
      if (!safe.empty()) {
        md << "There the newest n^ has grown older than the watchdog's bound and the RC went to "
              "its safe state, holding its position while the reference moved on: ";
        for (std::size_t i = 0; i < safe.size(); ++i) md << (i ? "; " : "") << safe[i];
        md << ". Each trip costs the hold and then the rejoin (safety.rejoin_s = "
           << fmt(base.safety.rejoin_s, 1)
           << " s, over which the offset from the arm fades out), so even a few tens of safe "
              "periods show as a large ratio. That is the guard doing its job, not the law "
              "failing: the delay split tolerates in a deployment is the watchdog bound one "
              "chooses (delays beyond it are treated as a dead MC). ";
      }
      if (!not_safe.empty()) {
        md << "Without any safe period: ";
        for (std::size_t i = 0; i < not_safe.size(); ++i) md << (i ? "; " : "") << not_safe[i];
        md << ". ";
      }
      md << "\n\n";
    }
    // The margin: the SOSM converges while W_max > 1.9 |F| (eq. 11, alpha* = 0.9), and the stale
    // n^ contributes F_d ~ beta B^-1 d (plus its rate). Estimate it from the measured d.
    const dynamics::Model model = dynamics::load_urdf(base.urdf);
    dynamics::Data data(model);
    const Mat B0 = dynamics::crba(model, data, Vec::Zero(model.nv()));
    const SweepPoint* sin200 = point(r.t_max_unguarded_sweep, {"sin", "200"});
    md << "**Why the law holds.** In split, the SOSM and tau' = B^ y run on the RC's own fresh "
          "samples whatever the network does; only n^ arrives late, and its lateness is eq. 14's "
          "disturbance d = n^(q(t-T), q'(t-T)) - n^(q(t), q'(t)), measured above on the RC every "
          "period. It grows with the age of the n^ applied, but the age grows much slower than "
          "T_max: at 1 kHz many messages are in flight and newest-wins keeps the luckiest (p99 "
          "age "
       << fmt(sin200 ? sin200->runs.front().metrics.command_age_ms.p99 : 0, 0)
       << " ms at T_max = 200 ms). And d is bounded by the range n^ sweeps along the trajectory, "
          "which the SOSM rejects while W_max > 1.9 |F| (eq. 11, alpha* = 0.9), with d's share "
          "of F about beta B^-1 d plus its rate. From the measured p99 |d| at T_max = 200 ms "
          "(watchdog lifted) and B^(0):\n\n";
    md << md_row({"reference", "1.9 beta p99(abs d_i) / B^_ii [rad/s^3] (j1 / j2 / j3)", "W_max",
                  "margin W_max / that"});
    md << md_row({"---", "---", "---", "---"});
    for (ReferenceType ref : {ReferenceType::kStep, ReferenceType::kSin, ReferenceType::kSpline}) {
      const SweepPoint* p = point(r.t_max_unguarded_sweep, {ref_name(ref), "200"});
      if (!p || p->runs.front().metrics.model_term_error_p99_nm.size() == 0) continue;
      const Vec& d = p->runs.front().metrics.model_term_error_p99_nm;
      Vec need(d.size()), margin(d.size());
      for (int i = 0; i < d.size(); ++i) {
        need[i] = 1.9 * base.law.sosm.beta * d[i] / B0(i, i);
        margin[i] = base.law.sosm.w_max[i] / need[i];
      }
      md << md_row({ref_name(ref), vec_cells(need, 1), vec_cells(base.law.sosm.w_max, 0),
                    vec_cells(margin, 1)});
    }
    md << "\nThe Coulomb term's sign flips make d jump by 2 Fd (133 N m on joint 1) when n^ is "
          "computed from a velocity of the other sign: the rate part of F spikes there, and the "
          "SOSM rides it through. Table 1's W_max, tuned on the real robot for its whole model "
          "error, leaves this much room, so the delay only matters when it makes the disturbance "
          "comparable to W_max: faster references, heavier payloads, or a smaller W_max. "
          "Central, in contrast, applies the whole switching law late, and degrades from the "
          "first milliseconds of jitter. `controller.friction_on_rc: true` removes the friction "
          "part of d by computing it on the RC from the fresh sample (docs/design.md, "
          "\"Placements\").\n\n";
    md << "## The beta each SOSM form tolerates\n\n"
       << "Central at 0 ms, sinusoid, " << std::min(r.options.seeds, 3)
       << " seeds; stable = finite and max |e| < 5 deg on every seed. ![beta](beta.png)\n\n";
    md << md_row({"beta [1/s]", "paper form RMS", "compensated RMS"});
    md << md_row({"---", "---", "---"});
    for (double b : kBetaValues) {
      const std::string bs = texts({b})[0];
      const SweepPoint* pp = point(r.beta_sweep, {"paper", bs});
      const SweepPoint* pc = point(r.beta_sweep, {"compensated", bs});
      if (!pp || !pc) continue;
      md << md_row({bs, vec_cells(pp->mean_rms_deg), vec_cells(pc->mean_rms_deg)});
    }
    for (const char* form : {"paper", "compensated"}) {
      const auto b = stable_betas(r.beta_sweep, form);
      md << "\n- " << form << " form stable for beta in {";
      for (std::size_t i = 0; i < b.size(); ++i) md << (i ? ", " : "") << b[i];
      md << "}";
    }
    md << "\n\n";

    const SweepPoint* eu = point(r.integrator_sweep, {"euler"});
    const SweepPoint* rk = point(r.integrator_sweep, {"rk4"});
    if (eu && rk) {
      md << "## Plant integrator check\n\nSplit at 30 ms, sinusoid: semi-implicit Euler "
         << vec_cells(eu->mean_rms_deg) << " deg vs RK4 " << vec_cells(rk->mean_rms_deg)
         << " deg; largest relative difference "
         << fmt(100.0 * ((eu->mean_rms_deg - rk->mean_rms_deg)
                             .cwiseAbs()
                             .cwiseQuotient(rk->mean_rms_deg))
                            .maxCoeff(),
                2)
         << " %.\n\n";
    }
  }

  md << "## Time\n\n"
     << "- simulations of the table's cases: " << r.cases_runs << " runs, "
     << fmt(r.cases_simulated_s, 0) << " s simulated, " << r.cases_substeps
     << " plant substeps, in " << fmt(r.cases_wall_s, 3) << " s of wall time on "
     << (r.options.batch.threads > 0 ? cat(r.options.batch.threads) : std::string("all"))
     << " cores (" << fmt(static_cast<double>(r.cases_substeps) / r.cases_wall_s / 1e6, 2)
     << " M substeps/s)\n";
  if (r.options.studies) md << "- studies: " << fmt(r.studies_wall_s, 2) << " s\n";
  return md.str();
}

}  // namespace splitloop::experiment
