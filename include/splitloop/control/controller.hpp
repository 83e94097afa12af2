#pragma once
// The paper's controller (section 4) as three blocks of one shape.
//
//   u = tau' + tau'',  tau' = B^(q) y,  tau'' = n^(q, q')          (eq. 12)
//   n^ = C^ q' + Fv^ q' + Fd^ sgn(q') + g^(q)   (identified model)
//
// - InverseDynamicsController: everything in one place (placements `local`
//   on the RC and `central` on the MC): reference, law -> y, u = B^ y + n^.
// - HBlock ("heavy", MC in `split`): n^(q, q') from the newest sample.
// - LwBlock ("lightweight", RC in `split`): reference, law -> y,
//   tau' = B^(q) y, u = tau' + the newest n^ received. With friction_on_rc
//   the RC adds Fv^ q' + Fd^ sgn(q') from its fresh sample and the MC's n^
//   leaves them out (docs/design.md, placements).
//
// Each block has configure() (not real time: it validates and allocates)
// and update(in, out) (real time: noexcept, allocation-free, returns a
// Status; it never applies a non-finite output: kNotFinite, output left
// unchanged). The RC and the MC node pick the block their placement needs;
// nothing dispatches on a base class.

#include <memory>

#include "splitloop/control/laws.hpp"
#include "splitloop/control/reference.hpp"
#include "splitloop/core/status.hpp"
#include "splitloop/core/time.hpp"
#include "splitloop/dynamics/data.hpp"
#include "splitloop/dynamics/model.hpp"
#include "splitloop/motion/otg.hpp"
#include "splitloop/motion/path.hpp"

namespace splitloop::control {

/// Which velocity the friction compensation is computed from.
enum class FrictionVelocity : std::uint8_t {
  kEstimated,  // the estimated joint velocity: the paper's n^(q, q')
  kReference,  // the reference's while it moves (friction feedforward: no lag, no noise at
               // the reversals); the estimate where it rests (q_d' = 0 exactly)
};
inline constexpr Names<FrictionVelocity, 2> kFrictionVelocityNames{
    {{FrictionVelocity::kEstimated, "estimated"}, {FrictionVelocity::kReference, "reference"}}};

struct ControllerConfig {
  const dynamics::Model* identified = nullptr;  // the controller's model (kept by value inside)
  ReferenceSpec reference;
  LawSpec law;
  double dt = 1e-3;  // control period [s]
  /// v_eps of the compensated Coulomb sign tanh(v / v_eps), per joint
  /// [rad/s or m/s]; empty or 0: the exact sign (the paper). Below v_eps the
  /// compensation fades to zero, so that at rest, where the estimate's sign
  /// is noise, it cannot push the arm (docs/controller.md).
  Vec sign_smoothing;
  bool friction_on_rc = false;  // split: friction terms computed on the RC
  /// kReference needs the reference where the friction is computed: local,
  /// central, or split with friction_on_rc (the MC's H block has no reference).
  FrictionVelocity friction_velocity = FrictionVelocity::kEstimated;
  /// The share of the model's Coulomb friction the controller compensates
  /// (0..1): an identified model's Coulomb term is the arm's, and at the
  /// reversals a full compensation overshoots (docs/controller.md).
  double coulomb_fraction = 1.0;
  /// After a resume, the offset from the arm back onto the reference moves
  /// within these (the time-optimal motion, docs/safety.md); empty: no
  /// offset (the law restarts on the reference).
  motion::Limits rejoin;
  /// Goals at run time (Tracker::move_to) move within these; empty: the
  /// rejoin limits.
  motion::Limits goals;
  /// A stream (Tracker::stream) that sent nothing for this long stops.
  TimeNs stream_timeout = 100 * kNsPerMs;
};

struct ControllerInput {
  TimeNs t;                       // time the sample was taken [ns]
  const Vec& q;                   // measured positions [rad], size n
  const Vec& v;                   // estimated velocities [rad/s], size n
  const Vec* remote_n = nullptr;  // LwBlock only: newest n^ from the MC [N m]; none yet: nullptr
};

struct ControllerOutput {
  Vec u;      // torque command [N m] (InverseDynamicsController, LwBlock)
  Vec n_hat;  // model term [N m] (HBlock)
  Vec y;      // acceleration command [rad/s^2] (where a law runs)
};

/// The model as the controller compensates with it: its Coulomb sign
/// smoothed over `sign_smoothing` per joint [rad/s or m/s] (empty or 0:
/// exact) and `coulomb_fraction` of its Coulomb and Stribeck friction.
/// Throws splitloop::Error on values out of range.
dynamics::ModelSpec compensated_model(dynamics::ModelSpec spec, const Vec& sign_smoothing,
                                      double coulomb_fraction);

/// The identified model's terms, with the controller's Coulomb sign.
class ModelTerms {
 public:
  ModelTerms() = default;
  /// `coulomb_fraction` of the model's Coulomb (and Stribeck) friction is compensated.
  void configure(const dynamics::Model& identified, const Vec& sign_smoothing,
                 double coulomb_fraction = 1.0);
  int nv() const noexcept { return model_ ? model_->nv() : 0; }
  /// n^ = C^ v + g^ (+ Fv^ v + Fd^ sgn v if with_friction).
  const Vec& n_hat(const Vec& q, const Vec& v, bool with_friction) noexcept;
  /// Fv^ v + Fd^ sgn v.
  const Vec& friction(const Vec& v) noexcept;
  /// g^(q).
  const Vec& gravity(const Vec& q) noexcept;
  /// B^(q) y.
  const Vec& inertia_times(const Vec& q, const Vec& y) noexcept;
  const dynamics::Model& model() const { return *model_; }

 private:
  std::unique_ptr<dynamics::Model> model_;
  std::unique_ptr<dynamics::Data> data_;
  Vec n_;
};

/// Reference + acceleration law: y for a sample taken at time t.
class Tracker {
 public:
  void configure(const ReferenceSpec& ref, const LawSpec& law, int n, double dt,
                 const motion::Limits& rejoin, const motion::Limits& goals = {});
  Status update(TimeNs t, const Vec& q, const Vec& v, Vec& y) noexcept;
  void restart() noexcept { started_ = false; }
  /// Restarts the law and rejoins the reference from (q, v) at time t: the
  /// reference followed is q_d + o(t), o the time-optimal jerk-limited motion
  /// (splitloop::motion) from (q - q_d(t), v - q_d'(t), -q_d''(t)) to rest at
  /// 0 within the rejoin limits: it starts on the arm, and reaches q_d as soon
  /// as those limits allow.
  void rejoin(TimeNs t, const Vec& q, const Vec& v) noexcept;
  /// The rejoin's duration [s] (0 before any, or without rejoin limits).
  double rejoin_duration() const noexcept { return offset_.duration(); }

  // ---- goals at run time (docs/motion.md). Each is planned from the
  // reference's own state at t (q_d, q_d', q_d'': no jump, whatever the
  // reference was doing: the scenario's, a rejoin, or an earlier goal's
  // motion, which it preempts), within the goal limits (configure's; the
  // rejoin limits when none), and the reference then holds where it ends.
  // Real time.

  /// To rest at `goal` in the time-optimal motion lasting at least
  /// `min_duration` [s]: plan_move and take_planned.
  motion::Status move_to(TimeNs t, const Vec& goal, double min_duration) noexcept;
  /// To rest as fast as the limits allow, each joint on its own.
  motion::Status stop(TimeNs t) noexcept;
  /// In two steps, for a caller that checks the motion first (node::apply_goal:
  /// where it goes on its way): plan aside (the reference is unchanged)...
  motion::Status plan_move(TimeNs t, const Vec& goal, double min_duration) noexcept;
  motion::Status plan_stop(TimeNs t) noexcept;
  /// ... look at it ...
  const motion::Trajectory& planned() const noexcept { return planned_; }
  /// ... and make it the reference from t (nothing if the last plan failed).
  void take_planned(TimeNs t) noexcept;

  // ---- streaming (docs/motion.md, "Streaming"): setpoints at up to the
  // control rate, from an operator's device or a planner, across a network
  // that delays, loses, duplicates and reorders them.
  enum class StreamResult : std::uint8_t {
    kFollowed,      // the reference now moves to the setpoint
    kOld,           // not newer (by its send time) than the last one followed: dropped
    kPassesLimits,  // even at rest there, the motion would pass a position limit: dropped
    kRefused,       // wrong size, not finite, no motion found
  };
  /// A setpoint q_sp sent at `sent` (the commander's clock [ns]) taken at t.
  /// Its velocity is estimated from the last setpoint's (by their send
  /// times, so the network's jitter does not enter it), kept below the
  /// velocity limit, and dropped where the arm could not stop within
  /// [lower, upper] after moving on at it for the stream timeout. The
  /// reference moves from its own state to (q_sp, v_sp), time-optimal, then
  /// on at v_sp until the next setpoint; no setpoint for the stream timeout
  /// and it stops (update() plans the stop).
  /// `age`: how old the setpoint is when it arrives (the node's clock less
  /// `sent`; 0 when unknown): the target is where the setpoint has moved on
  /// to by now at its velocity, so the network's delay is not a lag.
  StreamResult stream(TimeNs t, const Vec& q_sp, TimeNs sent, TimeNs age, const Vec& lower,
                      const Vec& upper) noexcept;
  // ---- timed paths (docs/motion.md, "ROS 2"): waypoints each reached at
  // its time, as a JointTrajectory gives them.
  enum class PathResult : std::uint8_t {
    kFollowed,      // the reference now follows the path
    kPassesLimits,  // the motion to its first point would pass a position limit
    kRefused,       // wrong size, empty, or no motion found
  };
  /// Follows `path` (checked first by motion::check_path), whose t = 0 is
  /// `start` on this clock [ns]: from the reference's own state (no jump,
  /// preempting whatever it followed) to the first point not yet due,
  /// arriving at its time (or as soon as the limits allow), then from point
  /// to point, each planned as the one before ends and timed to arrive at
  /// its own time; at rest at the last (its velocity taken as 0). Points
  /// already due are skipped (all due: to the last).
  PathResult follow(TimeNs t, const motion::TimedPath& path, TimeNs start, const Vec& lower,
                    const Vec& upper) noexcept;
  /// Whether a path is being followed (until its last segment ends).
  bool on_path() const noexcept { return on_path_; }
  /// No setpoint for this long [ns] and a stream's reference stops (default 100 ms).
  void set_stream_timeout(TimeNs timeout) noexcept { stream_timeout_ = timeout; }
  bool streaming() const noexcept { return streaming_; }
  /// Whether a goal's motion is the reference (from the first goal on).
  bool commanded() const noexcept { return commanded_; }
  /// The current goal's motion: its duration, and what is left of it at t [s].
  double goal_duration() const noexcept { return commanded_ ? goal_.duration() : 0.0; }
  double goal_remaining(TimeNs t) const noexcept;
  /// The reference (with the rejoin offset, or the goal's motion) at t.
  void reference_at(TimeNs t, ReferenceSample& out) noexcept;
  /// Once commanded(): the goal's motion (or the stream's) at t, for a log
  /// row of a period whose law did not run (a refused reading). Const.
  void commanded_reference(TimeNs t, ReferenceSample& out) const noexcept {
    goal_.sample(to_seconds(t - goal_t0_), out.q, out.v, out.a, out.j);
  }
  const ReferenceSample& reference() const noexcept { return ref_sample_; }
  const TrackingError& error() const noexcept { return error_; }
  const AccelerationLaw& law() const noexcept { return *law_; }

 private:
  std::unique_ptr<Reference> reference_;
  std::unique_ptr<AccelerationLaw> law_;
  ReferenceSample ref_sample_;
  TrackingError error_;
  bool started_ = false;
  // the rejoin offset o(t - offset_t0_), active while t < offset_until_
  motion::Limits rejoin_limits_;
  motion::Trajectory offset_;
  motion::State offset_from_;
  motion::Target offset_to_;
  TimeNs offset_t0_ = 0, offset_until_ = 0;
  Vec o_q_, o_v_, o_a_, o_j_;
  // the goal's motion goal_(t - goal_t0_), once commanded_; goal_to_ is where it ends
  motion::Limits goal_limits_;
  bool commanded_ = false;
  motion::Trajectory goal_;
  motion::State goal_from_;
  motion::Target goal_to_, goal_next_;
  motion::Trajectory planned_;  // a goal's motion before it is taken
  bool have_planned_ = false;
  // the stream: the last setpoint followed (its send time), when it arrived
  bool streaming_ = false, stream_seen_ = false;
  TimeNs stream_timeout_ = 100 * kNsPerMs, stream_arrived_ = 0, stream_sent_ = 0;
  Vec stream_q_;
  motion::State stream_end_;  // scratch: the state a stream stop would start from
  TimeNs goal_t0_ = 0;
  // the path followed: goal_ is its segment to point path_next_ - 1
  void advance_path(TimeNs t) noexcept;
  std::unique_ptr<motion::TimedPath> path_;
  bool on_path_ = false;
  int path_next_ = 0;
  TimeNs path_start_ = 0;
  ReferenceSample now_;  // scratch: the reference's state when a goal arrives
};

class InverseDynamicsController {
 public:
  void configure(const ControllerConfig& config);
  Status update(const ControllerInput& in, ControllerOutput& out) noexcept;
  void rejoin(TimeNs t, const Vec& q, const Vec& v) noexcept { tracker_.rejoin(t, q, v); }
  const Tracker& tracker() const noexcept { return tracker_; }
  Tracker& tracker() noexcept { return tracker_; }
  ModelTerms& terms() noexcept { return terms_; }

 private:
  ModelTerms terms_;
  Tracker tracker_;
  Vec y_, u_;
  bool friction_on_reference_ = false;
};

class HBlock {
 public:
  void configure(const ControllerConfig& config);
  Status update(const ControllerInput& in, ControllerOutput& out) noexcept;

 private:
  ModelTerms terms_;
  bool friction_ = true;
};

class LwBlock {
 public:
  void configure(const ControllerConfig& config);
  /// Without a remote n^ yet (in.remote_n == nullptr) the RC uses its own
  /// g^(q) in its place, and says so with Status::kNoData.
  Status update(const ControllerInput& in, ControllerOutput& out) noexcept;
  const Tracker& tracker() const noexcept { return tracker_; }
  Tracker& tracker() noexcept { return tracker_; }
  ModelTerms& terms() noexcept { return terms_; }
  /// After a safe-state hold: the law restarts and rejoins the reference from (q, v).
  void rejoin(TimeNs t, const Vec& q, const Vec& v) noexcept { tracker_.rejoin(t, q, v); }

 private:
  ModelTerms terms_;
  Tracker tracker_;
  bool friction_on_rc_ = false;
  bool friction_on_reference_ = false;
  Vec y_, u_;
};

}  // namespace splitloop::control
