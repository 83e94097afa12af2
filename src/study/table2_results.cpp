#include <iomanip>
#include <sstream>

#include "splitloop/core/error.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/study/table2.hpp"
#include "table2_detail.hpp"

namespace splitloop::study {

using namespace table2_detail;

namespace {

nlohmann::json case_json(const CaseResult& c) {
  nlohmann::json cj = {{"reference", ref_name(c.spec.reference)},
                       {"placement", node::to_string(c.spec.placement)},
                       {"t_max_ms", c.spec.t_max_ms},
                       {"label", c.spec.label()},
                       {"rms_deg", results::to_json(c.mean_rms_deg)},
                       {"rms_settled_deg", results::to_json(c.mean_rms_settled_deg)},
                       {"max_abs_deg", results::to_json(c.mean_max_abs_deg)},
                       {"chattering_nm", results::to_json(c.mean_chattering_nm)},
                       {"settling_s", c.runs.front().scenario.settling_s},
                       {"duration_s", c.runs.front().scenario.duration_s}};
  nlohmann::json per_seed = nlohmann::json::array(), per_seed_settled = nlohmann::json::array();
  nlohmann::json seeds = nlohmann::json::array();
  for (const auto& run : c.runs) {
    per_seed.push_back(results::to_json(run.metrics.rms_deg));
    per_seed_settled.push_back(results::to_json(run.metrics.rms_settled_deg));
    seeds.push_back(run.scenario.seed);
  }
  cj["seeds"] = seeds;
  cj["rms_deg_per_seed"] = per_seed;
  cj["rms_settled_deg_per_seed"] = per_seed_settled;
  cj["paper_rms_deg"] = c.spec.paper ? nlohmann::json(*c.spec.paper) : nlohmann::json(nullptr);
  cj["first_seed_metrics"] = results::to_json(c.runs.front().metrics);
  return cj;
}

nlohmann::json checks_json(const std::vector<Check>& checks) {
  nlohmann::json a = nlohmann::json::array();
  for (const Check& c : checks)
    a.push_back({{"name", c.name}, {"passed", c.passed}, {"detail", c.detail}});
  return a;
}

}  // namespace

nlohmann::json results_json(const Table2Report& r) {
  nlohmann::json j;
  j["base_scenario"] = r.base_file;
  j["overrides"] = nlohmann::json::array();
  for (const auto& [k, v] : r.options.overrides) j["overrides"].push_back(k + "=" + v);
  j["seeds"] = r.options.seeds;
  j["first_seed"] = r.options.first_seed;
  j["metric"] = "eq. 20 RMS of q_d - q (true plant) in degrees, mean over seeds";
  j["engine"] = r.engine;
  j["cases"] = nlohmann::json::array();
  for (const CaseResult& c : r.cases) j["cases"].push_back(case_json(c));
  j["checks"] = checks_json(r.checks);
  // the report's figures by id (report_figures): the file names the plot script writes
  j["figures"] = nlohmann::json::object();
  for (const ReportFigure& f : report_figures())
    if (f.section == ReportFigure::Section::kFigures || r.options.studies)
      j["figures"][f.id] = f.file;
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
      const CaseResult* c0 = find_case(r, ref, node::Placement::kCentral, 0);
      th[ref_name(ref)]["central_0ms_rms_deg"] = results::to_json(c0->mean_rms_deg);
    }
    j["studies"]["split_limits"] = th;
    for (const std::string& form : names(control::kSosmFormNames))
      j["studies"]["beta"]["stable_betas"][form] = stable_betas(r.beta_sweep, form);
    if (r.engine_study) {
      nlohmann::json cases = nlohmann::json::array();
      for (const CaseResult& c : r.engine_study->cases) cases.push_back(case_json(c));
      j["studies"]["engine"] = {{"engine", r.engine_study->engine},
                                {"cases", cases},
                                {"checks", checks_json(r.engine_study->checks)},
                                {"wall_s", r.engine_study->wall_s}};
    }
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
  if (r.engine_study) {
    os << "\nthe same claims on " << r.engine_study->engine
       << "'s plant (the cases above: " << r.engine << "'s):\n";
    for (const Check& c : r.engine_study->checks)
      os << (c.passed ? "PASS  " : "FAIL  ") << c.name << "  [" << c.detail << "]\n";
  }
  os << "\nsimulations: " << r.cases_runs << " runs, " << fmt(r.cases_simulated_s, 0)
     << " s simulated, " << r.cases_substeps << " plant substeps in " << fmt(r.cases_wall_s, 3)
     << " s wall (" << fmt(static_cast<double>(r.cases_substeps) / r.cases_wall_s / 1e6, 2)
     << " M substeps/s, " << fmt(r.cases_simulated_s / r.cases_wall_s, 0) << "x real time)\n";
  if (r.options.studies)
    os << "studies (sweeps beyond the paper): " << fmt(r.studies_wall_s, 2) << " s\n";
  return os.str();
}

}  // namespace splitloop::study
