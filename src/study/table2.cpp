#include "splitloop/study/table2.hpp"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <optional>
#include <sstream>

#include "splitloop/core/error.hpp"
#include "table2_detail.hpp"

namespace splitloop::study {

namespace table2_detail {

std::string fmt(double x, int precision) {
  if (!std::isfinite(x)) return "diverged";
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision) << x;
  return os.str();
}

std::string ref_name(ReferenceType r) { return control::to_string(r); }

std::vector<std::string> texts(const std::vector<double>& xs) {
  std::vector<std::string> out;
  for (double x : xs) {
    std::ostringstream os;
    os << x;
    out.push_back(os.str());
  }
  return out;
}

const SweepPoint* point(const SweepResult& s, const std::vector<std::string>& values) {
  for (const auto& p : s.points)
    if (p.values == values) return &p;
  return nullptr;
}

}  // namespace table2_detail

using namespace table2_detail;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

const std::vector<double> kTmaxValues = {0,  5,  10, 15,  20,  25,  30,  40,
                                         50, 60, 80, 100, 125, 150, 175, 200};
const std::vector<double> kLossValues = {0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.9, 0.99, 1.0};
const std::vector<double> kBetaValues = {1, 2, 3, 5, 7, 10, 15, 20, 30, 40};
// The watchdog bound of the unguarded sweeps [ms]: longer than any run, so
// the RC never goes safe on a late n^ and the law alone is measured.
const char* const kLiftedStaleMs = "100000";

}  // namespace

std::string Table2Case::label() const {
  std::string s = node::to_string(placement);
  if (placement != node::Placement::kLocal) s += cat(", T_max ", t_max_ms, " ms");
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
      v.push_back({refs[r], node::Placement::kLocal, 0.0, std::nullopt});
      v.push_back({refs[r], node::Placement::kCentral, 0.0, paper[r][0]});
      v.push_back({refs[r], node::Placement::kCentral, 12.0, paper[r][1]});
      v.push_back({refs[r], node::Placement::kSplit, 30.0, paper[r][2]});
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
  const CaseResult* c0 = find_case(r, ref, node::Placement::kCentral, 0);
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

CaseSet run_cases(const std::string& base_file, const Table2Options& options,
                  const std::vector<scenario::Override>& overrides) {
  CaseSet set;
  // one batch for all, so both cores stay busy
  std::vector<scenario::Scenario> scenarios;
  for (const Table2Case& c : table2_cases()) {
    SweepOptions so;
    so.seeds = options.seeds;
    so.first_seed = options.first_seed;
    so.fixed = overrides;
    so.fixed.insert(so.fixed.end(), options.overrides.begin(), options.overrides.end());
    so.fixed.insert(so.fixed.end(), {{"reference.type", ref_name(c.reference)},
                                     {"placement", node::to_string(c.placement)},
                                     {"network.t_max_ms", texts({c.t_max_ms})[0]}});
    for (scenario::Scenario& s : sweep_scenarios(base_file, {}, so))
      scenarios.push_back(std::move(s));
  }
  set.engine = to_string(scenarios.front().engine);
  BatchOptions batch = options.batch;
  const auto seeds = static_cast<std::size_t>(options.seeds);
  batch.keep_log = [seeds](std::size_t i) { return i % seeds == 0; };
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<results::RunOutcome> outcomes = run_batch(scenarios, batch);
  set.wall_s = seconds_since(t0);
  set.runs = outcomes.size();

  for (std::size_t c = 0; c < table2_cases().size(); ++c) {
    CaseResult cr;
    cr.spec = table2_cases()[c];
    for (std::size_t s = 0; s < seeds; ++s) {
      results::RunOutcome& r = outcomes[c * seeds + s];
      if (!r.error.empty()) throw Error(cat("table2 case ", cr.spec.label(), ": ", r.error));
      set.substeps += r.result.plant.substeps;
      set.simulated_s += r.scenario.duration_s;
      cr.runs.push_back(std::move(r));
    }
    cr.mean_rms_deg = mean_of(cr.runs, &results::Metrics::rms_deg);
    cr.mean_rms_settled_deg = mean_of(cr.runs, &results::Metrics::rms_settled_deg);
    cr.mean_max_abs_deg = mean_of(cr.runs, &results::Metrics::max_abs_deg);
    cr.mean_chattering_nm = mean_of(cr.runs, &results::Metrics::chattering_nm);
    set.cases.push_back(std::move(cr));
  }

  // the claims
  const auto find = [&](ReferenceType ref, Placement p, double t_max) -> const CaseResult& {
    for (const auto& c : set.cases)
      if (c.spec.reference == ref && c.spec.placement == p && c.spec.t_max_ms == t_max) return c;
    throw Error("table2: a case is missing");  // table2_cases() has them all
  };
  for (ReferenceType ref : {ReferenceType::kStep, ReferenceType::kSin, ReferenceType::kSpline}) {
    const CaseResult& c0 = find(ref, node::Placement::kCentral, 0);
    const CaseResult& c12 = find(ref, node::Placement::kCentral, 12);
    const CaseResult& s30 = find(ref, node::Placement::kSplit, 30);
    Check split{cat("split at 30 ms <= 1.5 x central at 0 ms, every joint: ", ref_name(ref)), true,
                ""};
    Check central{cat("central at 12 ms >= 3 x central at 0 ms, some joint: ", ref_name(ref)),
                  false, ""};
    for (int j = 0; j < c0.mean_rms_deg.size(); ++j) {
      const double rs = s30.mean_rms_deg[j] / c0.mean_rms_deg[j];
      const double rc = c12.mean_rms_deg[j] / c0.mean_rms_deg[j];
      split.passed = split.passed && std::isfinite(rs) && rs <= 1.5;
      central.passed = central.passed || (std::isfinite(rc) && rc >= 3.0);
      split.detail += cat(j ? ", " : "", "joint ", j + 1, " ", fmt(rs, 2), "x");
      central.detail += cat(j ? ", " : "", "joint ", j + 1, " ", fmt(rc, 1), "x");
    }
    set.checks.push_back(split);
    set.checks.push_back(central);
  }
  return set;
}

Table2Report run_table2(const std::string& base_file, const Table2Options& options) {
  Table2Report report;
  report.base_file = base_file;
  report.options = options;
  CaseSet main = run_cases(base_file, options);
  report.engine = main.engine;
  report.cases = std::move(main.cases);
  report.checks = std::move(main.checks);
  report.cases_wall_s = main.wall_s;
  report.cases_runs = main.runs;
  report.cases_substeps = main.substeps;
  report.cases_simulated_s = main.simulated_s;

  if (!options.studies) return report;
  const auto t1 = std::chrono::steady_clock::now();
  SweepOptions so;
  so.seeds = options.seeds;
  so.first_seed = options.first_seed;
  so.batch = options.batch;
  const SweepAxis refs{"reference.type", {"step", "sin", "spline"}};
  const SweepAxis t_max{"network.t_max_ms", texts(kTmaxValues)};
  const SweepAxis loss{"network.loss", texts(kLossValues)};
  const auto fixed = [&](std::vector<scenario::Override> own) {
    std::vector<scenario::Override> all = options.overrides;
    all.insert(all.end(), own.begin(), own.end());
    return all;
  };
  so.fixed = fixed({{"placement", "split"}, {"diagnose_model_term", "true"}});
  report.t_max_sweep = run_sweep(base_file, {refs, t_max}, so);
  so.fixed.push_back({"safety.stale_ms", kLiftedStaleMs});
  report.t_max_unguarded_sweep = run_sweep(base_file, {refs, t_max}, so);
  so.fixed = fixed({{"placement", "central"}, {"reference.type", "sin"}});
  report.t_max_central_sweep = run_sweep(base_file, {t_max}, so);
  so.fixed =
      fixed({{"placement", "split"}, {"network.t_max_ms", "30"}, {"diagnose_model_term", "true"}});
  report.loss_sweep = run_sweep(base_file, {refs, loss}, so);
  so.fixed.push_back({"safety.stale_ms", kLiftedStaleMs});
  report.loss_unguarded_sweep = run_sweep(base_file, {refs, loss}, so);
  so.fixed = fixed({{"reference.type", "sin"}, {"placement", "split"}, {"network.t_max_ms", "30"}});
  report.integrator_sweep = run_sweep(base_file, {{"plant.integrator", {"euler", "rk4"}}}, so);
  so.seeds = std::min(options.seeds, 3);
  so.fixed =
      fixed({{"reference.type", "sin"}, {"placement", "central"}, {"network.t_max_ms", "0"}});
  report.beta_sweep =
      run_sweep(base_file,
                {{"controller.form",
                  {std::string(name_of(control::kSosmFormNames, control::SosmForm::kPaper)),
                   std::string(name_of(control::kSosmFormNames, control::SosmForm::kCompensated))}},
                 {"controller.beta", texts(kBetaValues)}},
                so);
  if (scenario::mujoco_available()) {
    const char* other = report.engine == "mujoco" ? "splitloop" : "mujoco";
    Table2Options eo = options;
    // the other engine wins over an --set of the engine: it comes last
    eo.overrides.push_back({"plant.engine", other});
    report.engine_study = run_cases(base_file, eo);
  }
  report.studies_wall_s = seconds_since(t1);
  return report;
}

}  // namespace splitloop::study
