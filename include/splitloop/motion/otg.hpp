#pragma once
// Online trajectory generation (docs/motion.md): from any current state
// (q, q', q'' per joint) to a target (q, q' per joint, q'' = 0) under
// per-joint limits on |q'|, |q''| and |q'''|, every joint finishing at the
// same time, that time the smallest any synchronised motion within the
// limits can take. The result is piecewise-constant jerk per joint.
//
// Our own implementation of the time-optimal extremal-curve method
// (Berscheid & Kroeger, RSS 2021; Kroeger's Type IV): per joint, the fastest
// motions that end at the target velocity form two one-parameter families
// (the "sides": the most and the least displacement reachable in each
// time); a joint can finish at T exactly when its displacement lies between
// the two sides' positions at T, and any such motion is a convex blend of
// the two. The common duration is the smallest T every joint can reach.
//
// plan() is noexcept and allocation-free: it runs inside the 1 kHz loop.

#include <array>
#include <cstdint>
#include <string_view>

#include "splitloop/core/names.hpp"
#include "splitloop/core/types.hpp"

namespace splitloop::motion {

/// Per-joint limits: |q'| <= velocity, |q''| <= acceleration, |q'''| <= jerk,
/// every value > 0 and finite (joint units: rad or m per s^k).
struct Limits {
  Vec velocity;
  Vec acceleration;
  Vec jerk;
};

/// Where the motion starts: any state, also one beyond the limits (a joint
/// moving or accelerating faster than allowed first brakes into them with the
/// largest jerk; docs/motion.md).
struct State {
  Vec q, v, a;
};

/// Where the motion ends: position and velocity per joint (|v| within the
/// velocity limit), acceleration 0.
struct Target {
  Vec q, v;
};

enum class Status : std::uint8_t {
  kOk,
  kBadSize,        // vectors of different sizes, empty, or beyond kMaxJoints
  kNotFinite,      // a NaN or infinity in the state, the target or the limits
  kBadLimits,      // a limit <= 0
  kTargetTooFast,  // |target v| above the velocity limit
  kNoSolution,     // the solver found no duration (a defect: please report the case)
};
inline constexpr Names<Status, 6> kStatusNames{{{Status::kOk, "ok"},
                                                {Status::kBadSize, "bad-size"},
                                                {Status::kNotFinite, "not-finite"},
                                                {Status::kBadLimits, "bad-limits"},
                                                {Status::kTargetTooFast, "target-too-fast"},
                                                {Status::kNoSolution, "no-solution"}}};

/// One joint's motion: arcs of constant jerk from a start state; after the
/// last arc the joint moves on at its final velocity with zero acceleration.
class JointProfile {
 public:
  static constexpr int kCapacity = 32;

  /// Empty profile at rest in (q, v, a) with zero duration.
  void reset(double q, double v, double a) noexcept;
  /// Appends an arc of `duration` s at jerk `jerk`; false when full.
  bool append(double duration, double jerk) noexcept;
  /// Sets the end state to what the arcs were planned to reach (the target:
  /// sums of arcs leave it off by rounding); snap() tells by how much.
  void finish(double q, double v) noexcept;
  /// The largest |difference| finish() removed from the integrated end q, q', q''.
  double snap() const noexcept { return snap_; }

  int arcs() const noexcept { return count_; }
  double duration() const noexcept { return count_ == 0 ? 0.0 : t_end_[count_ - 1]; }
  double arc_end(int i) const noexcept { return t_end_[i]; }
  double arc_jerk(int i) const noexcept { return jerk_[i]; }
  /// State at the start of arc i (i == arcs(): the end state).
  double q_at(int i) const noexcept { return q_[i]; }
  double v_at(int i) const noexcept { return v_[i]; }
  double a_at(int i) const noexcept { return a_[i]; }

  /// q, q', q'', q''' at time t (clamped to [0, oo)).
  void sample(double t, double& q, double& v, double& a, double& j) const noexcept;
  /// The lowest and highest position over the motion (the arcs' ends and
  /// every velocity zero inside an arc): where it goes on its way, not only
  /// where it ends.
  void position_range(double& lo, double& hi) const noexcept;

 private:
  int count_ = 0;
  double snap_ = 0.0;
  std::array<double, kCapacity> t_end_{};
  std::array<double, kCapacity> jerk_{};
  std::array<double, kCapacity + 1> q_{}, v_{}, a_{};
};

/// The planned motion of every joint.
class Trajectory {
 public:
  int size() const noexcept { return n_; }
  double duration() const noexcept { return duration_; }
  const JointProfile& joint(int i) const noexcept { return joints_[static_cast<std::size_t>(i)]; }
  /// Fills q, v, a, j (resized to n) at time t since the start; past the
  /// duration the target state, moving on at the target velocity.
  void sample(double t, Vec& q, Vec& v, Vec& a, Vec& j) const noexcept;

 private:
  friend Status plan(const State&, const Target&, const Limits&, Trajectory&, double) noexcept;
  friend Status plan_stop(const State&, const Limits&, Trajectory&) noexcept;
  friend Status plan_each(const State&, const Target&, const Limits&, Trajectory&) noexcept;
  friend Status plan_intercept(const State&, const Target&, const Limits&, Trajectory&) noexcept;
  int n_ = 0;
  double duration_ = 0.0;
  std::array<JointProfile, kMaxJoints> joints_{};
};

/// The time-optimal synchronised motion from `from` to `to`; on kOk `out`
/// holds it, otherwise `out` is left at rest in `from` (where finite). With
/// `min_duration` > 0 [s], the shortest such motion that lasts at least that
/// long (a joint cannot always arrive at every later time: then the first
/// one after it at which every joint can).
Status plan(const State& from, const Target& to, const Limits& limits, Trajectory& out,
            double min_duration = 0.0) noexcept;

/// Every joint to its target on its own, each as fast as its limits allow
/// (not synchronised: the trajectory's duration is the slowest joint's; a
/// joint that arrives sooner moves on at its target velocity). What a
/// stream of setpoints needs: no joint waits for another.
Status plan_each(const State& from, const Target& to, const Limits& limits,
                 Trajectory& out) noexcept;

/// Every joint on its own (as plan_each) to meet a target that moves at the
/// constant velocity `moving.v` from `moving.q` at t = 0: where it meets it,
/// it moves on with it. Planned in the target's frame, within the velocity
/// limit less the target's speed, so that |q'| <= V holds in the world; a
/// joint behind a moving target catches up without first turning back.
/// What a stream of setpoints with velocities needs.
Status plan_intercept(const State& from, const Target& moving, const Limits& limits,
                      Trajectory& out) noexcept;

/// The fastest stop: every joint brought to rest (q' = q'' = 0) as fast as
/// its limits allow, each on its own (a stop does not wait for the slowest
/// joint); the trajectory's duration is the slowest joint's.
Status plan_stop(const State& from, const Limits& limits, Trajectory& out) noexcept;

/// The time-optimal duration of one joint alone (the building block of plan;
/// exposed for tests and the benchmark); negative when the inputs are invalid.
double joint_duration(double q0, double v0, double a0, double q1, double v1, double v_max,
                      double a_max, double j_max) noexcept;

}  // namespace splitloop::motion
