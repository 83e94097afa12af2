// `splitloop tune SCENARIO.yaml [--out tuned.yaml]`: W_max of the SOSM for
// the scenario's robot, uncertainty, reference and placement, with the margin
// per joint (docs/controller.md, "Choosing W_max").

#include <iomanip>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/study/tuning_io.hpp"
#include "splitloop/tuning/model_guard.hpp"
#include "warnings.hpp"

namespace splitloop::app {
namespace {

std::string fixed(double x, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

void print_table(const study::TuneOutcome& t, const study::TuningInput& in) {
  const tuning::TuningResult& r = t.result;
  const int n = in.scenario.model->nv();
  const bool given = t.given_margin.size() == n;
  const auto col = [](std::ostream& os, int w) -> std::ostream& { return os << std::setw(w); };
  std::cout << std::left << std::setw(8) << "joint" << std::right;
  for (const char* h :
       {"F fresh", "F", "G1", "G2", "W needed", "W_max", "margin", "eta jump", "age jump"})
    col(std::cout, 11) << h;
  col(std::cout, 13) << "run's plant";
  if (given) col(std::cout, 12) << "given W_max" << std::setw(8) << "margin";
  std::cout << "\n" << std::left << std::setw(8) << "" << std::right;
  for (const char* u : {"rad/s3", "rad/s3", "", "", "rad/s3", "rad/s3", "", "rad/s2", "rad/s2"})
    col(std::cout, 11) << u;
  col(std::cout, 13) << "margin";
  if (given) col(std::cout, 12) << "rad/s3";
  std::cout << "\n";
  for (int i = 0; i < n; ++i) {
    std::cout << std::left << std::setw(8) << i + 1 << std::right;
    for (const auto& [x, digits] : {std::pair{r.f_model[i], 1},
                                    {r.f[i], 1},
                                    {r.g_min[i], 3},
                                    {r.g_max[i], 3},
                                    {r.w_required[i], 0},
                                    {t.w_max[i], 0},
                                    {t.margin[i], 2},
                                    {r.eta_jump[i], 2},
                                    {r.age_jump[i], 2}})
      col(std::cout, 11) << fixed(x, digits);
    col(std::cout, 13) << (t.own_error.empty() ? fixed(t.own_margin[i], 2) : std::string("-"));
    if (given) {
      col(std::cout, 12) << fixed(in.given_w_max[i], 0);
      col(std::cout, 8) << fixed(t.given_margin[i], 2);
    }
    std::cout << "\n";
  }
  double worst = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) worst = std::max(worst, r.coupling(i, j));
  std::cout << "\nF: bound of |(G w_eq)_i| along the reference, w_eq = eta' + beta eta; G = B^-1 B^"
               " (G1..G2 its diagonal's range, largest off-diagonal "
            << fixed(worst, 3)
            << ", solved as coupling); margin: W_max over the sufficient bound with the other "
               "joints at their W_max (< 1: not certified); run's plant: the margin on the one "
               "robot the scenario simulates\n";
  // at rest: each joint pulled free of its breakaway friction, or too light to be
  for (int i = 0; i < n; ++i) {
    if (!(r.w_hold[i] > 0.0)) continue;
    const std::string name = in.scenario.model->joint(i).name;
    if (r.held[static_cast<std::size_t>(i)])
      std::cout << "at rest: joint " << i + 1 << " ('" << name << "') pulled free of its breakaway "
                << "friction from W_max " << fixed(r.w_hold[i], 0) << " on (its floor)\n";
    else
      std::cout << "at rest: joint " << i + 1 << " ('" << name
                << "') is too light to be pulled free"
                << " of its breakaway friction (W_max " << fixed(r.w_hold[i], 0)
                << ", whose limit cycle would pass a rest's 0.1 deg / 1 mm): it sticks where its "
                << "motion leaves it, within its tracking error\n";
  }
  if (!t.own_error.empty())
    std::cout << "the run's plant is not certified: " << t.own_error << "\n";
}

/// safety.watchdog: model: the bound the guard relies on with the tuned
/// gains (and the given ones), and how long it holds a term on this
/// reference; refused (thrown) when W_max leaves it no room.
void print_model_guard(const study::TuneOutcome& t, const study::TuningInput& in,
                       const tuning::TuningOptions& options) {
  const double m = in.scenario.safety.model_margin;
  const auto show = [&](const char* which, const Vec& w) {
    const control::HeldTermBound b = tuning::model_guard_bound(t.problem, w, m, options);
    std::cout << "model guard with the " << which << " W_max (margin " << m << "): budget";
    for (int i = 0; i < b.budget.size(); ++i)
      std::cout << (i ? ", " : " ") << fixed(b.budget[i], 1);
    std::cout << " rad/s3 beside F fresh; a held n^ lasts at least "
              << fixed(tuning::shortest_hold_s(t.problem, b) * 1e3, 0)
              << " ms anywhere along the reference (an arm at rest: until safety.stale_ms_max)\n";
  };
  std::cout << "\n";
  show("tuned", t.w_max);
  if (in.given_w_max.size() == t.w_max.size()) show("given", in.given_w_max);
}

void write_tuned(const TuneArgs& a, const study::TuningInput& in,
                 const std::vector<scenario::Override>& overrides, const study::TuneOutcome& t) {
  std::ostringstream cmd;
  cmd << "splitloop tune " << a.scenario;
  for (const auto& s : a.set) cmd << " --set " << s;
  if (a.options.margin != tuning::TuningOptions{}.margin) cmd << " --margin " << a.options.margin;
  if (a.model_error_pct > 0) cmd << " --model-error-pct " << a.model_error_pct;
  if (!a.errors_from.empty())
    cmd << " --model-error-from " << a.errors_from << " --sigmas " << a.sigmas;
  std::vector<std::string> comment = {
      cat("W_max written by `", cmd.str(), "` (docs/controller.md, \"Choosing W_max\")."),
      cat("Margin per joint over the sufficient bound:")};
  for (int i = 0; i < t.margin.size(); ++i)
    comment.back() += cat(i ? ", " : " ", fixed(t.margin[i], 2));
  scenario::prepare_output_file(a.out);
  results::write_file(
      a.out, study::tuned_scenario(in.scenario, a.scenario, overrides, t.w_max, a.out, comment));
  const scenario::Scenario check = scenario::load_scenario(a.out);  // it must load as written
  std::cout << "wrote " << a.out << " (" << check.name << ", law sosm, W_max for "
            << check.model->nv() << " joints)\n";
}

}  // namespace

int run_tune(TuneArgs a) {
  std::vector<scenario::Override> overrides;
  for (const auto& s : a.set) overrides.push_back(scenario::parse_override(s));
  const study::TuningInput in = study::load_for_tuning(a.scenario, overrides);
  report_warnings(in.scenario.warnings);
  const scenario::Scenario& sc = in.scenario;
  const study::ErrorBox box =
      study::error_box(a.model_error_pct, a.errors_from, a.sigmas, sc.model->nv());
  if (!a.out.empty()) scenario::prepare_output_file(a.out);  // before the work, not after
  a.options.step_s = a.step_ms * 1e-3;
  const study::TuneOutcome t = study::tune_with_box(in, box, a.options);
  const tuning::TuningResult& r = t.result;
  std::cout << "tune '" << sc.name << "': " << control::to_string(sc.reference.type)
            << " reference over " << sc.duration_s << " s (" << r.grid_points << " points, "
            << r.excluded_points << " next to a sign reversal or corner left out of F), "
            << node::to_string(sc.placement) << " placement";
  if (sc.placement == node::Placement::kSplit)
    std::cout << ", model term up to " << fixed(t.problem.model_term_age_s * 1e3, 1) << " ms old";
  if (sc.placement == node::Placement::kCentral)
    std::cout << " (its delay is inside the loop, which no bound on s'' covers: W_max as for a "
                 "fresh model)";
  std::cout << "\n"
            << r.samples << " true robots: " << box.text() << "; alpha* " << t.problem.alpha_star
            << ", beta " << t.problem.beta << " 1/s, " << control::to_string(t.problem.form)
            << " form, margin " << a.options.margin << "; " << fixed(t.seconds, 2) << " s\n\n";
  print_table(t, in);
  if (sc.safety.watchdog == node::Watchdog::kModel && sc.placement == node::Placement::kSplit)
    print_model_guard(t, in, a.options);
  if (!a.out.empty()) write_tuned(a, in, overrides, t);
  return 0;
}

}  // namespace splitloop::app
