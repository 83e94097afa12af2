#pragma once
// The sections of report.md (table2_report.cpp: the table, the figures, the
// engines, the time; table2_studies.cpp: what the studies found) and what
// they share. Private to the study module.

#include <ostream>
#include <string>
#include <vector>

#include "splitloop/study/table2.hpp"
#include "table2_detail.hpp"

namespace splitloop::study::table2_detail {

/// What every section reads: the report, the scenario its cases ran, and
/// what several sections derive from them.
struct Context {
  const Table2Report& r;
  const scenario::Scenario& base;
  const dynamics::Model& model;
  Mat B0;                 // the model's inertia at q = 0
  std::string plot_note;  // how the figures were made
  std::string guard;      // "watchdog 50 ms": the scenario's safety.stale_ms
};

/// One row of a markdown table.
std::string md_row(const std::vector<std::string>& cells);
/// "a / b / c", one value per joint.
std::string vec_cells(const Vec& v, int precision = 4);
/// "joint 1 holds to 30 ms, fails from 40 ms; ..." for one sweep's thresholds.
std::string threshold_text(const std::vector<Threshold>& ts, const SweepResult& sweep, double scale,
                           const char* unit);
/// A figure of the manifest as markdown.
std::string figure_md(const std::string& id);

// the studies' sections (table2_studies.cpp)
void split_limits(std::ostream& md, const Context& ctx);
void sweeps_say(std::ostream& md, const Context& ctx);
void why_the_law_holds(std::ostream& md, const Context& ctx);
void beta_tolerance(std::ostream& md, const Context& ctx);
void integrator_check(std::ostream& md, const Context& ctx);

}  // namespace splitloop::study::table2_detail
