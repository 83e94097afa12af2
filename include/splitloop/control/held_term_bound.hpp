#pragma once
// The bound a held model term n^ must stay within (docs/safety.md, "The
// model guard"): computed by tuning::model_guard_bound from the gains, tested
// by the RC each period (node::ModelGuard). Per joint, size n.

#include "splitloop/core/types.hpp"

namespace splitloop::control {

struct HeldTermBound {
  Mat k_q;     // [1/s^2]: |B^-1 dn^/dq| bound (n x n)
  Mat k_v;     // [1/s]:   |B^-1 dn^/dq'| bound (n x n)
  Vec rate;    // |B^-1 dn^/dt| along the reference [rad/s^3]
  Mat load;    // diag(G2) + C: how h reaches each joint's s''
  Vec budget;  // W_i / (m k_i) - sum_j C_ij W_j - F_fresh,i [rad/s^3]: > 0
  double beta = 10.0;
  /// The load of a held term whose sample is `dq`, `dv` away from now
  /// ([rad or m], [rad/s or m/s], absolute values), into `out` (size n).
  void load_of(const Vec& dq, const Vec& dv, Vec& scratch, Vec& out) const noexcept;
  bool valid() const noexcept { return budget.size() > 0; }
};

}  // namespace splitloop::control
