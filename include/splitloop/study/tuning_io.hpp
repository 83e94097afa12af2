#pragma once
// `splitloop tune`'s side of a scenario (docs/controller.md, "Choosing
// W_max"): the tuning problem a scenario poses, and the scenario written
// back with the gains.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "splitloop/scenario/scenario.hpp"
#include "splitloop/scenario/tuning_problem.hpp"
#include "splitloop/tuning/gains.hpp"

namespace splitloop::study {

/// A scenario read for tuning: any law, `controller.w_max` optional.
struct TuningInput {
  scenario::Scenario scenario;
  Vec given_w_max;  // the scenario's own W_max (Table 1's for a 3-joint arm); empty if none
};
TuningInput load_for_tuning(const std::string& path,
                            const std::vector<scenario::Override>& overrides);

/// The largest age of the model term when the RC uses it, and the problem
/// a scenario poses: scenario/tuning_problem.hpp.
using scenario::model_term_age_bound_s;
using scenario::tuning_problem;
/// With model_error_pct > 0, the true robots are the model itself with every
/// inertial parameter and friction coefficient off by up to that much (and
/// the scenario's Stribeck peak): the box a designer states for an
/// identified model, whose error is not the scenario's plant profile.
tuning::TuningProblem tuning_problem(const scenario::Scenario& sc, double model_error_pct);

/// The per-joint error box an identification found: `sigmas` times each
/// joint's relative standard deviation in `identify --json`'s file (its
/// "joints"); throws splitloop::Error naming the file and what is missing.
std::vector<double> model_error_from_identification(const std::string& json_file, int joints,
                                                    double sigmas);

/// What `splitloop tune` computes for a scenario.
struct TuneOutcome {
  tuning::TuningProblem problem;
  tuning::TuningResult result;
  Vec w_max;         // result.w_max rounded up to 4 significant digits (what is written)
  Vec margin;        // of w_max, per joint
  Vec given_margin;  // of the scenario's own W_max (empty when it has none)
  /// The one robot the scenario simulates, alone: its margin with w_max, or
  /// why it is not certified.
  Vec own_margin;
  std::string own_error;
  double seconds = 0.0;
};
/// Tunes for the scenario's uncertainty profile (an empty `error_box`), or
/// for the model off by up to error_box[i] % on joint i (body and friction).
/// Throws as tuning::tune (tuning::CouplingError: the box is too large).
TuneOutcome tune_scenario(const TuningInput& in, const std::vector<double>& error_box,
                          const tuning::TuningOptions& options);
/// Whether `scale` x error_box passes tune with `options` (no CouplingError).
bool box_passes(const TuningInput& in, const std::vector<double>& error_box, double scale,
                const tuning::TuningOptions& options);
/// When `error_box` is too large for the arm (CouplingError): the largest
/// factor s < 1 (to 2 %) such that s x error_box passes with `options` (the
/// same samples and seed as the verdict, so that the advice holds when
/// followed), found by bisection; 0 if not even 1 % of it does.
double largest_passing_scale(const TuningInput& in, const std::vector<double>& error_box,
                             const tuning::TuningOptions& options);

/// The error box a designer states for the model: none (the scenario's
/// uncertainty profile), one percentage for every parameter, or an
/// identification's certainty per joint (`sigmas` times its relative
/// standard deviations in `identify --json`'s file).
struct ErrorBox {
  double flat_pct = 0;  // > 0: every parameter off by up to this much [%]
  std::string from;     // the identification's JSON ("": none)
  double sigmas = 3;
  std::vector<double> pct;  // per joint [%] (empty: the scenario's profile)
  /// "the model with every parameter off by up to 5 %", ...
  std::string text() const;
};
/// Throws splitloop::Error when both a percentage and a file are given, or
/// the file lacks what is needed.
ErrorBox error_box(double model_error_pct, const std::string& from, double sigmas, int joints);
/// tune_scenario for the box; a box too large for the arm (CouplingError)
/// becomes a splitloop::Error saying which link, why, and how much of the
/// box would pass (the option to give: --model-error-pct or --sigmas).
TuneOutcome tune_with_box(const TuningInput& in, const ErrorBox& box,
                          const tuning::TuningOptions& options);

/// What tune found, as data: W_max and the margin per joint, F, G's range,
/// the required W_max, the jumps, the coupling, the scenario's own W_max and
/// its margin, the run's plant's margin (or why it is not certified), the
/// problem (placement, the model term's age, alpha*, beta, form) and the box.
nlohmann::json tune_json(const TuningInput& in, const ErrorBox& box, const TuneOutcome& t);

/// W_max rounded up to `digits` significant digits, each exactly as the text
/// it is written as (814.3, not 814.3000000000001): the margins stay as chosen.
Vec round_up(const Vec& w, int digits = 4);

/// The scenario file `path` (with `overrides` applied) with the SOSM and the
/// tuned gains written in, its URDF paths relative to the folder of `out`
/// (where it will be written). `sc` is that file as load_for_tuning read it
/// (its paths resolved). YAML text, headed by `comment` lines.
std::string tuned_scenario(const scenario::Scenario& sc, const std::string& path,
                           const std::vector<scenario::Override>& overrides, const Vec& w_max,
                           const std::string& out, const std::vector<std::string>& comment);

}  // namespace splitloop::study
