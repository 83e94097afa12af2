// `splitloop run SCENARIO.yaml`: one experiment in virtual time; prints what
// it measured, writes log.csv and summary.json.

#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/units.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/study/runner.hpp"
#include "warnings.hpp"

namespace splitloop::app {
namespace {

void print_vec(std::ostream& os, const char* label, const Vec& v, int precision = 4) {
  os << "  " << std::left << std::setw(30) << label << std::right << std::fixed
     << std::setprecision(precision);
  for (int i = 0; i < v.size(); ++i) os << std::setw(11) << v[i];
  os << "\n";
  os.unsetf(std::ios::floatfield);
}

void print_link(std::ostream& os, const char* label, const node::LinkStats& l) {
  os << "  " << std::left << std::setw(30) << label << std::right << "sent " << l.sent
     << ", delivered " << l.delivered << ", stale " << l.stale << ", lost " << l.lost
     << ", in flight at the end " << l.in_flight << "\n";
}

}  // namespace

int run_run(const RunArgs& args) {
  std::vector<scenario::Override> overrides;
  for (const auto& s : args.set) overrides.push_back(scenario::parse_override(s));
  const scenario::Scenario sc = scenario::load_scenario(args.scenario, overrides);
  report_warnings(sc.warnings);
  report_notes(sc.notes);
  const std::string out = args.out.empty() ? "results/" + sc.name : args.out;
  scenario::prepare_output_folder(out);  // before the run, not after it
  const results::RunOutcome r = study::run_scenario(sc, !args.no_csv);
  const results::Metrics& m = r.metrics;

  std::cout << "scenario '" << sc.name << "': " << control::to_string(sc.reference.type)
            << " reference, " << node::to_string(sc.placement) << " placement, T_max "
            << sc.downlink.t_max_ms << " ms, loss " << sc.downlink.loss * 100 << " %, seed "
            << sc.seed << ", " << sc.duration_s << " s simulated in " << std::setprecision(3)
            << r.wall_s * 1e3 << " ms\n";
  if (!r.plant_note.empty()) std::cout << "  plant: " << r.plant_note << "\n";
  // each joint in its own unit: one row of them where the arm has both kinds
  const std::vector<dynamics::JointType> types = dynamics::joint_types(*sc.model);
  const bool mixed = dynamics::mixed_kinds(types);
  const auto unit = [&](dynamics::Dim d) {
    return mixed ? std::string() : cat(" [", dynamics::display_unit(types.front(), d).name, "]");
  };
  if (mixed) {
    for (const dynamics::Dim d : {dynamics::Dim::kPosition, dynamics::Dim::kEffort}) {
      std::cout << "  " << std::left << std::setw(30)
                << (d == dynamics::Dim::kPosition ? "unit of the errors" : "unit of the efforts")
                << std::right;
      for (const dynamics::JointType t : types)
        std::cout << std::setw(11) << dynamics::display_unit(t, d).name;
      std::cout << "\n";
    }
  }
  const std::string position = unit(dynamics::Dim::kPosition),
                    effort = unit(dynamics::Dim::kEffort);
  print_vec(std::cout, ("RMS error (eq. 20)" + position).c_str(), m.rms_deg);
  print_vec(std::cout,
            ("RMS after " + std::to_string(sc.settling_s).substr(0, 4) + " s" + position).c_str(),
            m.rms_settled_deg);
  print_vec(std::cout, ("max |error|" + position).c_str(), m.max_abs_deg);
  print_vec(std::cout, ("chattering index" + effort).c_str(), m.chattering_nm, 3);
  print_vec(std::cout,
            ("RMS " +
             std::string(types.front() == dynamics::JointType::kPrismatic && !mixed ? "force"
                                                                                    : "torque") +
             effort)
                .c_str(),
            m.rms_torque_nm, 2);
  if (sc.placement != node::Placement::kLocal) {
    print_link(std::cout, "uplink (samples)", m.uplink);
    print_link(std::cout, "downlink (commands)", m.downlink);
    std::cout << "  " << std::left << std::setw(30) << "age of applied command [ms]" << std::right
              << "mean " << m.command_age_ms.mean << ", p50 " << m.command_age_ms.p50 << ", p99 "
              << m.command_age_ms.p99 << ", max " << m.command_age_ms.max << "\n";
  }
  std::cout << "  saturated writes " << m.saturated_writes << ", controller faults "
            << m.controller_faults << "\n";
  std::cout << "  " << results::counters_text(m.rc) << "\n";  // every row (core/counters.hpp)
  std::cout << "  safety: " << results::counters_text(m.safety) << "\n";
  for (std::size_t k = 0; k < r.result.replicas.size(); ++k) {
    const node::ReplicaCounters& c = r.result.replicas[k];
    std::cout << "  replica " << k + 1 << ": applied " << c.applied << ", superseded "
              << c.superseded << ", late " << c.late << "\n";
  }
  if (m.end_stop_hits > 0)
    std::cout << "  END STOPS: the arm hit its joints' end stops " << m.end_stop_hits
              << " times, first joint '" << sc.model->joint(m.first_end_stop_joint).name
              << "' at t = " << m.first_end_stop_s << " s\n";
  std::cout << results::safety_text(r.result, sc.safety);
  if (!sc.safety.trip_on_limits &&
      (m.safety.velocity_violations > 0 || m.safety.position_violations > 0))
    std::cout << "  limits exceeded without a trip (safety.trip_on_limits: false): velocity in "
              << m.safety.velocity_violations << " periods, position in "
              << m.safety.position_violations << "\n";

  if (!args.no_csv) results::write_csv(out + "/log.csv", r.result.log);
  results::write_file(out + "/summary.json", results::summary_json(r).dump(2) + "\n");
  std::cout << "wrote " << out << "/summary.json" << (args.no_csv ? "" : " and log.csv") << "\n";
  return m.finite ? 0 : 1;
}

}  // namespace splitloop::app
