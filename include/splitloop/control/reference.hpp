#pragma once
// Reference trajectories q_d(t) with three derivatives (docs/design.md, the
// references).
//
// step:   q_d = base + A H(t - t_step)
// sin:    q_d = base + A sin(2 pi f t)
// spline: paper eq. 19, q_d' piecewise constant +A, 0, -A, 0 over a period P
// trajectory: through waypoints from a file (control/trajectory.hpp).
// fourier: a finite Fourier series per joint (Swevers et al. 1997), the
//         excitation trajectory of identification (`splitloop excite`):
//           q_d = base + sum_l a_l / (w l) sin(w l t) - b_l / (w l) cos(w l t)
//         w = 2 pi frequency_hz, l = 1..L; a, b [rad/s] are velocity
//         amplitudes. Periodic; at rest at t = 0 (and every period) when
//         sum_l a_l = 0 and sum_l l b_l = 0.
//
// Where a derivative does not exist (the step's jump, the spline's velocity
// corners) it is a Dirac impulse, and we use 0: the SOSM's difference form of
// the integrated feed-forward (docs/design.md) then still carries the jump
// of q_d' into y through beta (q_d'_k - q_d'_(k-1)), which is exactly the
// integral of beta q_d'' across the corner.
//
// Smoothed variants (smooth_s > 0) show what the corners cost: the step
// becomes a quintic ramp over smooth_s, the sinusoid fades in over smooth_s
// (so a robot at rest can start on it), and each spline velocity corner
// becomes a quintic blend that starts at the corner and lasts smooth_s.

#include <memory>
#include <string>
#include <vector>

#include "splitloop/control/trajectory.hpp"
#include "splitloop/core/names.hpp"
#include "splitloop/core/time.hpp"
#include "splitloop/core/types.hpp"

namespace splitloop::control {

/// The reference at one instant; every vector has size n, in joint units.
struct ReferenceSample {
  Vec q;  // q_d [rad]
  Vec v;  // q_d' [rad/s]
  Vec a;  // q_d'' [rad/s^2]
  Vec j;  // q_d''' [rad/s^3]
};

enum class ReferenceType : std::uint8_t { kStep, kSin, kSpline, kFourier, kTrajectory };
inline constexpr Names<ReferenceType, 5> kReferenceTypeNames{
    {{ReferenceType::kStep, "step"},
     {ReferenceType::kSin, "sin"},
     {ReferenceType::kSpline, "spline"},
     {ReferenceType::kFourier, "fourier"},
     {ReferenceType::kTrajectory, "trajectory"}}};

struct ReferenceSpec {
  ReferenceType type = ReferenceType::kSin;
  Vec base;                    // offset [rad] (step: the level before the step; spline: q_d(0))
  Vec amplitude;               // step height / sine amplitude [rad]; spline: velocity A [rad/s]
  double frequency_hz = 0.25;  // sin
  double step_time_s = 0.5;    // step
  double period_s = 6.0;       // spline period P
  double smooth_s = 0.0;       // 0 = sharp (paper); > 0 = smoothed variant
  /// fourier: L harmonics of frequency_hz per joint; a and b row-major n x L [rad/s].
  int harmonics = 0;
  std::vector<double> fourier_a, fourier_b;
  /// trajectory (control/trajectory.hpp): waypoints row-major (count x n)
  /// [rad or m], their times [s] (empty: time-parametrised under the limits),
  /// the limits, and where they came from (named in errors).
  std::vector<double> waypoints, waypoint_times;
  WaypointLimits limits;
  std::string source;
};

/// Evaluates a reference at any time: noexcept and allocation-free.
/// The paper's reference of this type for an n = 3 arm (docs/design.md, the
/// references): step 2 deg at 0.5 s; sin (30, 30, 40) deg at 0.25 Hz; spline
/// +-(70, 40, 60) deg/s, period 6 s, q_d(0) = (-20, 0, 0) deg; further
/// joints get the last joint's kind of value.
ReferenceSpec paper_reference(ReferenceType type, int n);

class Reference {
 public:
  /// Validates the spec (sizes, finite values, positive period). Throws splitloop::Error.
  explicit Reference(ReferenceSpec spec);
  int size() const noexcept { return static_cast<int>(spec_.base.size()); }
  const ReferenceSpec& spec() const noexcept { return spec_; }
  /// Fills out (resizes to n, within capacity) with q_d and derivatives at t.
  void sample(TimeNs t, ReferenceSample& out) const noexcept;

 private:
  ReferenceSpec spec_;
  std::shared_ptr<const JerkTable> table_;  // trajectory: built once, shared by copies
};

/// One scalar quintic "smoothstep" S(x) = 6x^5 - 15x^4 + 10x^3 on [0, 1]
/// (0 below, 1 above) and its derivatives; exposed for tests.
struct Smoothstep {
  double s, d1, d2, d3;
};
Smoothstep smoothstep(double x) noexcept;
/// Integral of S from 0 to x (x clamped below at 0; linear above 1).
double smoothstep_integral(double x) noexcept;

std::string to_string(ReferenceType t);

}  // namespace splitloop::control
