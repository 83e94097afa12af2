#pragma once
// The bound the RC's model guard relies on (docs/safety.md, "The model
// guard"): how far the arm may move from the sample a held model term n^
// answers before the SOSM's gains can no longer dominate the error that
// term makes.
//
// With a held n^_h = n^(x_s) + Delta the compensated SOSM sees, beside the
// fresh model's error (tune's F fresh), eta's part -B^-1 Delta and its rate:
// w_eq gains h = beta |B^-1 Delta| + |B^-1 dn^/dt| per joint, felt through
// G as G2_i h_i + sum_j C_ij h_j. First order in the state's move since x_s,
//   |B^-1 Delta|_i <= a_i = sum_j Kq_ij |q_j - q_s,j| + Kv_ij |q'_j - q'_s,j|
// with K = max |B^-1| max |dn^/dx| (elementwise, along the reference), and
// the guard holds the term while every joint's load stays within what W_max
// covers at the guard's margin less what the fresh model already uses:
//   G2_i h_i + sum_j C_ij h_j <= W_i / (m k_i) - sum_j C_ij W_j - F_fresh,i.
// A Coulomb sign reversal is a jump of eta, not in F (as in tune()), and not
// in K either.

#include "splitloop/control/held_term_bound.hpp"
#include "splitloop/tuning/gains.hpp"

namespace splitloop::tuning {

/// The bound for `problem` (its model_term_age_s is ignored: the fresh F is
/// computed) with gains `w` at margin `margin` (>= 1). Throws
/// splitloop::Error, naming the joint, when W leaves nothing for a held
/// term (the fresh model's error and the term's own rate use it all).
control::HeldTermBound model_guard_bound(TuningProblem problem, const Vec& w, double margin,
                                         const TuningOptions& options = {});

/// How long the guard holds a term on an arm that follows the reference
/// exactly: the shortest time, over every sample time along it (every
/// `step_s`), before the load of a term held from there passes the budget,
/// capped at `cap_s` [s].
double shortest_hold_s(const TuningProblem& problem, const control::HeldTermBound& bound,
                       double cap_s = 1.0, double step_s = 0.01);

}  // namespace splitloop::tuning
