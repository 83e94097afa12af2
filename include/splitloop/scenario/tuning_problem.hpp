#pragma once
// The tuning problem a scenario poses (docs/controller.md, "Choosing
// W_max"), and the bound its model guard relies on (docs/safety.md, "The
// model guard"): both read the same model, box, reference and timing.

#include <vector>

#include "splitloop/scenario/scenario.hpp"
#include "splitloop/tuning/gains.hpp"

namespace splitloop::scenario {

/// The largest age of the model term when the RC uses it [s]: in the split
/// placement, both channels' base latency and T_max (and reordering's extra
/// delay), one MC period and its execution, one RC period; with the age
/// watchdog, its bound when a channel loses datagrams (the newest n^ may be
/// that old; the model guard bounds a held term by the arm's motion
/// instead). 0 in the local placement. The central placement has no model
/// term: its delay is inside the loop, which no bound on s'' covers; 0 there
/// too.
double model_term_age_bound_s(const Scenario& sc);

/// The problem: the scenario's model, true robot, uncertainty, reference
/// over its duration, beta, alpha* and form, and the age bound above. With
/// the model's error stated per joint (size n; empty: the scenario's plant
/// profile), the true robots are the model itself with its body and
/// friction, each parameter off by up to that much (and the scenario's
/// Stribeck peak): the box a designer states for an identified model.
tuning::TuningProblem tuning_problem(const Scenario& sc,
                                     const std::vector<double>& model_error_pct_per_joint = {});

/// safety.watchdog: model in the split placement: the bound of
/// tuning::model_guard_bound for the scenario's gains at
/// safety.model_margin, into sc.safety.held_term. Throws splitloop::Error
/// naming the key when the law has no such bound (only the sub-optimal SOSM
/// does) or W_max leaves no room for a held term.
void set_model_guard(Scenario& sc);

}  // namespace splitloop::scenario
