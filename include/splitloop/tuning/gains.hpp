#pragma once
// Gain design for the sub-optimal SOSM (docs/controller.md, "Choosing
// W_max"): a bound on the uncertain part of s'' along the reference, from
// the model, the true robot's uncertainty read as bounds, and the age of the
// model term in the split placement, and the W_max that dominates it.
//
// Along the reference, with perfect tracking, inverse dynamics needs the
// acceleration command y* = B^-1 (B q_d'' + n + f - n^ - f^) (hats: the
// controller's model; B, n, f: a true robot). With eta = y* - q_d'' and
// G = B^-1 B^, the compensated SOSM (laws.hpp) sees
//   s'' = G (w_eq - w),   w_eq = eta' + beta eta   (paper form: - beta y*)
// so, per joint, s_i'' = f_i + g_i v_i with f_i = (G w_eq)_i - sum_(j != i)
// G_ij w_j, g_i = G_ii, and Bartolini-Ferrara-Usai's sufficient condition
//   W_max,i > max(F_i / (alpha* G1_i), 4 F_i / (3 G1_i - alpha* G2_i)),
// |f_i| <= F_i, G1_i <= g_i <= G2_i, couples the joints through the
// off-diagonal G_ij W_max,j; tune() solves that linear condition.
//
// What is not smooth is not in F: a Coulomb sign reversal and a corner of
// the reference are jumps of eta (a new reaching phase of the SOSM, no
// bound on s''), and so is a change of the model term's age from packet to
// packet. tune() reports their size separately. Where the reference rests
// or reverses, though, the arm may stick, and W_max must be able to pull
// each joint free of its whole breakaway friction there (w_hold, a floor):
// an arm that cannot hold still is not certified.

#include <cstdint>
#include <string>
#include <vector>

#include "splitloop/control/laws.hpp"
#include "splitloop/control/reference.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/model.hpp"
#include "splitloop/plant/uncertainty.hpp"

namespace splitloop::tuning {

/// What the controller is designed for.
struct TuningProblem {
  dynamics::ModelSpec model;              // the controller's (identified) model
  dynamics::ModelSpec plant;              // the true robot before the uncertainty profile
  plant::UncertaintyProfile uncertainty;  // every percent read as a +- bound
  control::ReferenceSpec reference;
  double duration_s = 12.0;  // how much of the reference [s]
  double beta = 10.0;        // [1/s]
  double alpha_star = 0.9;
  control::SosmForm form = control::SosmForm::kCompensated;
  /// The largest age of the model term n^ when the RC uses it [s]: 0 for the
  /// local placement, the round trip's bound for split.
  double model_term_age_s = 0.0;
  bool friction_on_rc = false;  // split: the RC adds the friction from its own sample
  double period_s = 1e-3;       // the law's period delta [s] (its limit cycle: W delta^2)
};

struct TuningOptions {
  int samples = 64;  // true robots drawn from the uncertainty box (the first: the profile itself)
  std::uint64_t seed = 1;
  double step_s = 1e-3;  // grid along the reference [s]
  /// Every joint's W_max is `margin` times its sufficient bound, with the
  /// other joints at their chosen W_max (so the coupling grows with it too).
  double margin = 2.0;
};

/// Per joint, size n.
struct TuningResult {
  Vec f;        // F: bound of |(G w_eq)_i| along the reference [rad/s^3]
  Vec f_model;  // the part of F with a fresh model term (age 0)
  /// The W_max that holds each joint against its own breakaway friction
  /// where the reference rests or reverses (the joint may stick there while
  /// the compensation fades: controller.sign_smoothing): beta a / alpha*, a
  /// the acceleration that friction is worth (compensated form; 0 for the
  /// paper's) [rad/s^3 or m/s^3]. A floor of w_required and w_max where
  /// `held` says so.
  Vec w_hold;
  /// Per joint: whether w_hold is a floor. Not for a joint so light that
  /// the SOSM's own limit cycle at that gain (about 2 W delta^2 / beta in
  /// position) would pass the tolerance of a rest (0.1 deg, 1 mm): such a
  /// joint sticks where its motion left it, which its tracking bounds.
  std::vector<bool> held;
  Vec g_min, g_max;  // G1, G2: range of G_ii
  Mat coupling;      // max |G_ij|, i != j (zero diagonal)
  Vec w_required;    // the sufficient W_max (margin 1) with the coupling solved
  Vec w_max;         // chosen: margin x the sufficient bound at these W_max
  Vec eta_jump;      // largest jump of eta at a sign reversal or reference corner [rad/s^2]
  Vec age_jump;      // largest jump of eta when the model term's age changes by its bound
  double alpha_star = 0.9;
  int samples = 0;
  int grid_points = 0;
  int excluded_points = 0;  // grid points next to a jump, left out of F
  /// Each joint's margin with gains w: w_i over its sufficient bound with the
  /// other joints at w_j. Below 1: joint i is not certified.
  Vec margin_of(const Vec& w) const;
};

/// The uncertainty box is too large for the arm: no W_max can be certified
/// for it (a smaller box may pass). Its two kinds below; joint: 0-based, the
/// one that fails.
class BoxTooLarge : public splitloop::Error {
 public:
  BoxTooLarge(const std::string& what, int joint_) : splitloop::Error(what), joint(joint_) {}
  int joint;
};

/// G_ii's range over the box is too wide for the SOSM's condition on joint
/// `joint` (alpha* < 3 G1 / G2 fails): the spread grows with the box.
class GainRangeError : public BoxTooLarge {
 public:
  using BoxTooLarge::BoxTooLarge;
};

/// The joints' coupling through G = B^-1 B^ is too strong for any W_max to
/// dominate with the margin asked for: the uncertainty box is too large for
/// the arm (a light link, whose column of B^-1 is large, feels every other
/// link's error). Which pair couples most, for the message a user needs.
class CouplingError : public BoxTooLarge {
 public:
  CouplingError(const std::string& what, double radius_, int joint_, int by_, double coupling_)
      : BoxTooLarge(what, joint_), radius(radius_), by(by_), coupling(coupling_) {}
  double radius;    // spectral radius of margin k C (>= 1)
  int by;           // 0-based: joint `joint` is coupled most by joint `by`
  double coupling;  // max |G_joint,by| over the box
};

/// Samples the uncertainty box and the reference, and chooses W_max. Throws
/// splitloop::Error when the problem is malformed (sizes, non-finite
/// values), GainRangeError when the condition cannot be met (alpha* >= 3 G1
/// / G2 on a joint), and CouplingError when the coupling is too strong for
/// any W_max (both BoxTooLarge).
TuningResult tune(const TuningProblem& problem, const TuningOptions& options = {});

/// The sufficient W_max for F, G1, G2 and alpha* on one joint, without coupling.
double sufficient_w_max(double f, double g_min, double g_max, double alpha_star);

}  // namespace splitloop::tuning
