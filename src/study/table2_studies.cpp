// The sections of report.md that say what the studies found: where split
// holds, what the sweeps say, why the law holds, beta's tolerance, the
// integrator's check (table2_sections.hpp).

#include <cmath>
#include <sstream>

#include "splitloop/core/error.hpp"
#include "table2_sections.hpp"

namespace splitloop::study::table2_detail {

void split_limits(std::ostream& md, const Context& ctx) {
  const Table2Report& r = ctx.r;
  const std::string& guard = ctx.guard;
  const double stale_ms = static_cast<double>(ctx.base.safety.stale_after) * 1e-6;
  md << "## Beyond the paper: where split stops holding\n\n"
     << "Split swept in T_max (" << r.t_max_sweep.axes.back().values.front() << " to "
     << r.t_max_sweep.axes.back().values.back() << " ms) and, at 30 ms, in loss ("
     << fmt(100 * std::stod(r.loss_sweep.axes.back().values.front()), 0) << " to "
     << fmt(100 * std::stod(r.loss_sweep.axes.back().values.back()), 0) << " %), every reference, "
     << r.options.seeds
     << " seeds per point, twice: with the scenario's watchdog (the RC enters its safe state, "
        "holding its position, when the newest n^ is older than safety.stale_ms = "
     << fmt(stale_ms, 0)
     << " ms: docs/safety.md) and with that bound lifted to 100 s, which measures the control "
        "law alone. Holding means: mean RMS within 1.5x of central at 0 ms of the same "
        "reference (the table's case), on that joint. "
     << figure_md("sweep_t_max") << " " << figure_md("sweep_loss") << "\n\n";
  for (ReferenceType ref : {ReferenceType::kStep, ReferenceType::kSin, ReferenceType::kSpline}) {
    const CaseResult* c0 = find_case(r, ref, node::Placement::kCentral, 0);
    md << "### " << ref_name(ref) << "\n\n"
       << "With the " << guard << ": T_max: "
       << threshold_text(split_thresholds(r, r.t_max_sweep, ref), r.t_max_sweep, 1, " ms")
       << ". Loss at 30 ms: "
       << threshold_text(split_thresholds(r, r.loss_sweep, ref), r.loss_sweep, 100, " %") << ".\n\n"
       << "Watchdog lifted: T_max: "
       << threshold_text(split_thresholds(r, r.t_max_unguarded_sweep, ref), r.t_max_unguarded_sweep,
                         1, " ms")
       << ". Loss at 30 ms: "
       << threshold_text(split_thresholds(r, r.loss_unguarded_sweep, ref), r.loss_unguarded_sweep,
                         100, " %")
       << ".\n\n";
    md << md_row({"T_max [ms]", "split RMS [deg], " + guard, "ratio to central at 0 ms",
                  "periods safe", "oldest n^ [ms]", "split RMS [deg], watchdog lifted",
                  "ratio to central at 0 ms", "age of n^ p99 [ms]", "eq. 14 d: RMS [N m]",
                  "d: p99 [N m]"});
    md << md_row({"---", "---", "---", "---", "---", "---", "---", "---", "---", "---"});
    for (const std::string& tv : r.t_max_sweep.axes.back().values) {
      const std::vector<std::string> at = {ref_name(ref), tv};
      const SweepPoint* pg = point(r.t_max_sweep, at);
      const SweepPoint* pu = point(r.t_max_unguarded_sweep, at);
      if (!pg || !pu) continue;
      const results::Metrics& m = pu->runs.front().metrics;
      md << md_row(
          {tv, vec_cells(pg->mean_rms_deg),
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
    for (const std::string& lv : r.loss_sweep.axes.back().values) {
      const std::vector<std::string> at = {ref_name(ref), lv};
      const double l = std::stod(lv);
      const SweepPoint* pg = point(r.loss_sweep, at);
      const SweepPoint* pu = point(r.loss_unguarded_sweep, at);
      if (!pg || !pu) continue;
      md << md_row({fmt(l * 100, 0), vec_cells(pg->mean_rms_deg.cwiseQuotient(c0->mean_rms_deg), 2),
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
}

// What the sweeps say, from the sweeps: where each form of the sweep first
// fails, and whether the RC was in its safe state there.
void sweeps_say(std::ostream& md, const Context& ctx) {
  const Table2Report& r = ctx.r;
  const std::string& guard = ctx.guard;
  struct FirstFailure {
    std::string where;
    const SweepPoint* point = nullptr;
  };
  const auto first_failures = [&](const SweepResult& sw, const char* axis, double scale,
                                  const char* unit) {
    std::vector<FirstFailure> out;
    for (ReferenceType ref : {ReferenceType::kStep, ReferenceType::kSin, ReferenceType::kSpline}) {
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
          .push_back(cat(f.where, " (oldest n^ ", fmt(f.point ? oldest_command_ms(*f.point) : 0, 0),
                         " ms, ", fmt(f.point ? mean_safe_periods(*f.point) : 0, 0),
                         " periods safe)"));
    md << "With the " << guard << ", split first leaves the band at ";
    for (std::size_t i = 0; i < guarded.size(); ++i) md << (i ? ", " : "") << guarded[i].where;
    md << ". ";
    if (!safe.empty()) {
      md << "There the newest n^ has grown older than the watchdog's bound and the RC went to "
            "its safe state, holding its position while the reference moved on: ";
      for (std::size_t i = 0; i < safe.size(); ++i) md << (i ? "; " : "") << safe[i];
      md << ". Each trip costs the hold and then the rejoin (the time-optimal motion of the "
            "offset from the arm back onto the reference, within safety.rejoin_limits), so "
            "even a few tens of safe periods show as a large ratio. That is the guard doing its "
            "job, not the law "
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
}

void why_the_law_holds(std::ostream& md, const Context& ctx) {
  const Table2Report& r = ctx.r;
  const scenario::Scenario& base = ctx.base;
  const Mat& B0 = ctx.B0;
  const dynamics::Model& model = ctx.model;
  // The margin: the SOSM converges while W_max > 1.9 |F| (eq. 11, alpha* = 0.9), and the stale
  // n^ contributes F_d ~ beta B^-1 d (plus its rate). Estimate it from the measured d.
  const std::string top = r.t_max_unguarded_sweep.axes.back().values.back();
  const SweepPoint* sin200 = point(r.t_max_unguarded_sweep, {"sin", top});
  md << "**Why the law holds.** In split, the SOSM and tau' = B^ y run on the RC's own fresh "
        "samples whatever the network does; only n^ arrives late, and its lateness is eq. 14's "
        "disturbance d = n^(q(t-T), q'(t-T)) - n^(q(t), q'(t)), measured above on the RC every "
        "period. It grows with the age of the n^ applied, but the age grows much slower than "
        "T_max: at 1 kHz many messages are in flight and newest-wins keeps the luckiest (p99 "
        "age "
     << fmt(sin200 ? sin200->runs.front().metrics.command_age_ms.p99 : 0, 0)
     << " ms at T_max = " << top
     << " ms). And d is bounded by the range n^ sweeps along the trajectory, "
        "which the SOSM rejects while W_max > 1.9 |F| (eq. 11, alpha* = 0.9), with d's share "
        "of F about beta B^-1 d plus its rate. From the measured p99 |d| at T_max = "
     << top << " ms (watchdog lifted) and B^(0):\n\n";
  md << md_row({"reference", "1.9 beta p99(abs d_i) / B^_ii [rad/s^3] (j1 / j2 / j3)", "W_max",
                "margin W_max / that"});
  md << md_row({"---", "---", "---", "---"});
  for (ReferenceType ref : {ReferenceType::kStep, ReferenceType::kSin, ReferenceType::kSpline}) {
    const SweepPoint* p = point(r.t_max_unguarded_sweep, {ref_name(ref), top});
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
  md << "\nThe Coulomb term's sign flips make d jump by 2 Fd ("
     << fmt(2 * model.joint(0).friction.coulomb, 0)
     << " N m on joint 1) when n^ is "
        "computed from a velocity of the other sign: the rate part of F spikes there, and the "
        "SOSM rides it through. Table 1's W_max, tuned on the real robot for its whole model "
        "error, leaves this much room, so the delay only matters when it makes the disturbance "
        "comparable to W_max: faster references, heavier payloads, or a smaller W_max. "
        "Central, in contrast, applies the whole switching law late, and degrades from the "
        "first milliseconds of jitter. `controller.friction_on_rc: true` removes the friction "
        "part of d by computing it on the RC from the fresh sample (docs/design.md, "
        "\"Placements\").\n\n";
}

void beta_tolerance(std::ostream& md, const Context& ctx) {
  const Table2Report& r = ctx.r;
  md << "## The beta each SOSM form tolerates\n\n"
     << "Central at 0 ms, sinusoid, " << std::min(r.options.seeds, 3)
     << " seeds; stable = finite and max |e| < 5 deg on every seed. " << figure_md("beta")
     << "\n\n";
  const std::string paper(name_of(control::kSosmFormNames, control::SosmForm::kPaper));
  const std::string compensated(name_of(control::kSosmFormNames, control::SosmForm::kCompensated));
  md << md_row({"beta [1/s]", paper + " form RMS", compensated + " RMS"});
  md << md_row({"---", "---", "---"});
  for (const std::string& bs : r.beta_sweep.axes.back().values) {
    const SweepPoint* pp = point(r.beta_sweep, {paper, bs});
    const SweepPoint* pc = point(r.beta_sweep, {compensated, bs});
    if (!pp || !pc) continue;
    md << md_row({bs, vec_cells(pp->mean_rms_deg), vec_cells(pc->mean_rms_deg)});
  }
  for (const std::string& form : {paper, compensated}) {
    const auto b = stable_betas(r.beta_sweep, form);
    md << "\n- " << form << " form stable for beta in {";
    for (std::size_t i = 0; i < b.size(); ++i) md << (i ? ", " : "") << b[i];
    md << "}";
  }
  md << "\n\n";
}

void integrator_check(std::ostream& md, const Context& ctx) {
  const Table2Report& r = ctx.r;
  const SweepPoint* eu = point(r.integrator_sweep, {"euler"});
  const SweepPoint* rk = point(r.integrator_sweep, {"rk4"});
  if (eu && rk) {
    md << "## Plant integrator check\n\nSplit at 30 ms, sinusoid: semi-implicit Euler "
       << vec_cells(eu->mean_rms_deg) << " deg vs RK4 " << vec_cells(rk->mean_rms_deg)
       << " deg; largest relative difference "
       << fmt(100.0 *
                  ((eu->mean_rms_deg - rk->mean_rms_deg).cwiseAbs().cwiseQuotient(rk->mean_rms_deg))
                      .maxCoeff(),
              2)
       << " %.\n\n";
  }
}

}  // namespace splitloop::study::table2_detail
