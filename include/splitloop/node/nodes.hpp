#pragma once
// The two nodes of the paper's system as step functions: they get inputs
// (a sensor reading, an arrived message, the time of a tick) and return
// outputs (a torque, a message to send). They never read a clock, sleep or
// touch a socket, so the virtual-time co-simulation and the real-time UDP
// runtime drive the very same code, and a driver that owns its loop can call
// RcNode::tick from its own callback. tick() and receive() are real time:
// noexcept and allocation-free. Each node keeps its own counters, so every
// runtime reports the same figures (run_record.hpp).
//
// Placements (docs/design.md, placements):
//   local   - RC computes everything (paper's "standard structure", 500 Hz)
//   central - MC computes u = B^ y + n^ from the newest sample; RC forwards it
//   split   - MC computes n^ (H); RC computes the reference, the SOSM and
//             tau' = B^ y and adds the newest n^ (LW)

#include <array>
#include <cstdint>
#include <string>

#include "splitloop/control/controller.hpp"
#include "splitloop/control/velocity_estimator.hpp"
#include "splitloop/core/counters.hpp"
#include "splitloop/core/names.hpp"
#include "splitloop/net/channel.hpp"
#include "splitloop/net/messages.hpp"
#include "splitloop/node/model_guard.hpp"
#include "splitloop/robot/robot.hpp"

namespace splitloop::node {

enum class Placement : std::uint8_t { kLocal, kCentral, kSplit };
inline constexpr Names<Placement, 3> kPlacementNames{
    {{Placement::kLocal, "local"}, {Placement::kCentral, "central"}, {Placement::kSplit, "split"}}};
std::string to_string(Placement p);

/// When the MC computes. The H block (split) is stateless: the same sample
/// gives the same n^, so the MC answers each new sample as it arrives. The
/// central law integrates y at its period, so the MC ticks it on its clock,
/// from the newest sample it holds (the paper's periodic task).
constexpr bool mc_serves_on_arrival(Placement p) noexcept { return p == Placement::kSplit; }
/// Parses "local" | "central" | "split"; throws splitloop::Error otherwise.
Placement parse_placement(const std::string& s);

enum class SafeMode : std::uint8_t {
  kHold,   // PD to the position where the safe state began, plus the RC's own g^(q)
  kBrake,  // g^(q) - kd q', reached with a bounded torque rate: a controlled stop
};
inline constexpr Names<SafeMode, 2> kSafeModeNames{
    {{SafeMode::kHold, "hold"}, {SafeMode::kBrake, "brake"}}};

enum class SafeReason : std::uint8_t {
  kNone = 0,
  kStale,      // the newest valid command is older than stale_after (resumes on a fresh stream)
  kVelocity,   // |q'| beyond the limit (latched)
  kPosition,   // q beyond the limits (latched)
  kNotFinite,  // the controller produced NaN/Inf (latched)
  kSensor,     // no good sensor reading for longer than sensor_stale_after (resumes on good ones)
  kModel,  // the held n^ no longer within the gains' bound (model guard; resumes on a fresh stream)
  kTracking,  // |q_d - q| beyond safety.max_error (latched)
};
inline constexpr Names<SafeReason, 8> kSafeReasonNames{
    {{SafeReason::kNone, "none"},
     {SafeReason::kStale, "stale-commands"},
     {SafeReason::kVelocity, "velocity-limit"},
     {SafeReason::kPosition, "position-limit"},
     {SafeReason::kNotFinite, "non-finite-torque"},
     {SafeReason::kSensor, "sensor-fault"},
     {SafeReason::kModel, "model-term"},
     {SafeReason::kTracking, "tracking-error"}}};

/// What judges a held command (docs/safety.md): its age (the paper's
/// watchdog), or, in the split placement, how far the arm moved since the
/// sample its model term answers (the model guard; a hard age limit beside).
enum class Watchdog : std::uint8_t { kAge, kModel };
inline constexpr Names<Watchdog, 2> kWatchdogNames{
    {{Watchdog::kAge, "age"}, {Watchdog::kModel, "model"}}};
const char* to_string(SafeReason r) noexcept;
/// A reason that never ends by itself (the others resume on a fresh command
/// stream or good readings).
constexpr bool latched(SafeReason r) noexcept {
  return r == SafeReason::kVelocity || r == SafeReason::kPosition || r == SafeReason::kNotFinite ||
         r == SafeReason::kTracking;
}

/// The RC's guard between its controller and the robot (networked
/// placements; `local` has no network to lose but keeps the limits).
struct SafetyConfig {
  bool enabled = true;
  Watchdog watchdog = Watchdog::kAge;
  TimeNs stale_after = 50 * kNsPerMs;  // age watchdog: age of the newest valid command [ns]
  /// The model guard: the held n^'s bound (scenario::set_model_guard), its
  /// margin over the sufficient condition, and the hard age limit beside it
  /// (an MC that is gone is gone) [ns]. The age watchdog's stale_after still
  /// bounds the wait for a session's first command.
  control::HeldTermBound held_term;
  double model_margin = 1.0;
  TimeNs stale_max = 1000 * kNsPerMs;
  /// |q_d - q| beyond this trips (latched), per joint [rad or m]; empty: no such trip.
  Vec max_error;
  /// Sensor watchdog: time since the last good reading (read returned ok,
  /// finite, newer than the one before, not older than this) [ns].
  TimeNs sensor_stale_after = 10 * kNsPerMs;
  SafeMode mode = SafeMode::kHold;
  Vec hold_kp;                  // [N m/rad]; empty: B^_ii(q0) * 15^2
  Vec hold_kd;                  // [N m s/rad]; empty: B^_ii(q0) * 2 * 0.9 * 15
  double torque_rate = 2000.0;  // brake: |du/dt| bound [N m/s]
  Vec torque_limit;             // |u| clamp [N m]; empty: the model's effort limits
  Vec velocity_limit;           // |q'| trip [rad/s]; empty: the model's velocity limits
  /// Trip this far beyond the model's joint limits, per joint [rad or m];
  /// empty: 0.05 rad for a revolute joint, 5 mm for a prismatic one.
  Vec position_margin;
  /// Velocity / position limits trip the safe state (true), or are only
  /// counted (false: for experiments that measure a controller past them).
  bool trip_on_limits = true;
  int resume_after = 10;  // fresh commands (and good readings) in a row that end a stale trip
  /// after a resume: the time the offset from the arm back onto the
  /// reference should take at most; it sets the default rejoin limits [s]
  double rejoin_s = 1.0;
};

struct RcNodeConfig {
  Placement placement = Placement::kSplit;
  /// The RC's controller: the whole law (local), LW (split), or only the
  /// model for holding against gravity until the first command (central).
  control::ControllerConfig control;
  control::EstimatorSpec estimator;
  SafetyConfig safety;
  /// MCs serving this RC at once, each over its own path (docs/networks.md,
  /// "Replicated MCs"): the freshest command from any of them is applied.
  int replicas = 1;
};

/// Most replicated MCs one RC takes commands from.
inline constexpr int kMaxReplicas = 8;

/// What became of one replica's commands at the RC.
struct ReplicaCounters {
  std::uint64_t applied = 0;     // fresher than the held command: applied
  std::uint64_t superseded = 0;  // applied, then replaced by another replica's fresher one
  std::uint64_t late = 0;        // no fresher than the held command (another's, or its own)
};

/// Counters of the RC's guard.
struct SafetyCounters {
  std::uint64_t trips = 0;  // entries into the safe state
  std::uint64_t resumes = 0;
  std::uint64_t safe_ticks = 0;           // periods spent in the safe state
  std::uint64_t clamped_ticks = 0;        // periods whose torque hit the clamp
  std::uint64_t nonfinite = 0;            // controller outputs refused as NaN/Inf
  std::uint64_t velocity_violations = 0;  // periods with |q'| beyond the limit
  std::uint64_t position_violations = 0;  // periods with q beyond the limits
};

/// Counters the RC node keeps itself: what any runtime around it reports.
struct RcCounters {
  std::uint64_t ticks = 0;             // periods run
  std::uint64_t without_command = 0;   // periods before any command of the session arrived
  std::uint64_t law_faults = 0;        // periods whose law refused its inputs or gave NaN/Inf
  std::uint64_t sensor_faults = 0;     // periods whose reading failed, was stale or not finite
  std::uint64_t writes_refused = 0;    // torques the robot refused (robot::Robot::write not ok)
  std::uint64_t writes_saturated = 0;  // torques the robot clipped (kSaturated)
};

}  // namespace splitloop::node

namespace splitloop {
template <>
struct CounterTable<node::SafetyCounters> {
  using S = node::SafetyCounters;
  static constexpr std::string_view group = "safety";
  static constexpr std::array<CounterRow<S>, 7> rows{{
      {"trips", "entries", "Entries into the safe state.", &S::trips},
      {"resumes", "resumes", "Resumes from the safe state onto the reference.", &S::resumes},
      {"safe_ticks", "periods", "Periods spent in the safe state.", &S::safe_ticks},
      {"clamped_ticks", "periods", "Periods whose torque hit the clamp.", &S::clamped_ticks},
      {"nonfinite", "outputs", "Controller outputs refused as NaN or Inf.", &S::nonfinite},
      {"velocity_violations", "periods", "Periods with a joint's speed beyond its limit.",
       &S::velocity_violations},
      {"position_violations", "periods", "Periods with a joint beyond its position limits.",
       &S::position_violations},
  }};
};
template <>
struct CounterTable<node::RcCounters> {
  using S = node::RcCounters;
  static constexpr std::string_view group = "";
  static constexpr std::array<CounterRow<S>, 6> rows{{
      {"ticks", "periods", "RC periods run.", &S::ticks},
      {"ticks_without_command", "periods",
       "Networked RC periods before any command of the session arrived.", &S::without_command},
      {"law_faults", "periods", "RC periods whose law refused its inputs or gave NaN or Inf.",
       &S::law_faults},
      {"sensor_faults", "periods", "Periods whose reading failed, was stale or not finite.",
       &S::sensor_faults},
      {"writes_refused", "torques", "Torques the robot refused (Robot::write not ok).",
       &S::writes_refused},
      {"writes_saturated", "torques", "Torques the robot clipped (Robot::write kSaturated).",
       &S::writes_saturated},
  }};
};
}  // namespace splitloop

namespace splitloop::node {

/// What one RC period produced.
struct RcTick {
  Vec u;              // torque to apply [N m]
  Vec y;              // acceleration command, where the law runs on the RC [rad/s^2]
  bool send = false;  // a sample to send to the MC
  net::Sample sample;
  /// kNoData: no command yet; kStale: in the safe state; kInvalid: this
  /// period's reading was refused (the previous torque is held, no sample sent).
  Status status = Status::kOk;
  TimeNs command_age = -1;  // now - sample time of the command applied; -1 if none
  bool safe = false;        // the torque came from the safe-state law
  SafeReason reason = SafeReason::kNone;
  /// The trip's joint (0-based; -1: none or all) and value: a command's age
  /// [ms], a held term's load over its budget, a position [rad or m], a
  /// speed, a tracking error; NaN where none applies.
  int trip_joint = -1;
  double trip_value = 0;
};

class RcNode {
 public:
  explicit RcNode(const RcNodeConfig& config);
  /// One RC period at time t: the sensor reading (and the Status the robot
  /// returned with it) in, the torque to apply out. A reading that is not ok,
  /// not finite, not newer than the last one, or older than
  /// sensor_stale_after is refused and counted: the previous torque is held,
  /// and once no good reading came for longer than that bound the RC enters
  /// its safe state (SafeReason::kSensor) on the last good position.
  Status tick(TimeNs t, const robot::JointMeasurement& m, Status read, RcTick& out) noexcept;
  /// The same for a reading known to be good at its own time m.t.
  Status tick(const robot::JointMeasurement& m, RcTick& out) noexcept {
    return tick(m.t, m, Status::kOk, out);
  }
  /// What robot::Robot::write returned for this period's torque (counted).
  void wrote(Status s) noexcept;
  /// A command from the MC arrived (newest-wins by sequence number). False
  /// if it is not this placement's kind or older than the newest held. With
  /// replicas, `replica` (0-based) names its MC, and the freshest wins by
  /// the time of the sample it answers (each MC numbers its own).
  bool receive(const net::Command& c, int replica = 0) noexcept;
  /// A new session (the MC may have restarted and counts from 1 again):
  /// forget the newest command, number samples from 1 again. The watchdog
  /// keeps running: a session that brings no command within the bound is as
  /// stale as a dead MC.
  void begin_session() noexcept {
    inbox_.clear();
    no_command_since_ = -1;
    next_seq_ = 1;
  }
  /// A new session with another MC while the run goes on (a hand-over to a
  /// standby): the held command stays applied, aging under the watchdog, until
  /// the new MC's first command replaces it; samples are numbered from 1.
  void continue_session() noexcept {
    inbox_.renumber();
    next_seq_ = 1;
  }

  Placement placement() const noexcept { return config_.placement; }
  const net::Latest<net::Command>& inbox() const noexcept { return inbox_; }
  /// The law running on the RC (local, split), or nullptr (central).
  const control::Tracker* tracker() const noexcept;
  /// A goal for the reference at t (node/goals.hpp): local and split, where
  /// the law runs here; central answers kUnknownRobot (the MC's is the law).
  void goal(TimeNs t, const net::Goal& g, net::GoalStatus& out) noexcept;
  /// A timed path for the reference from t (node/goals.hpp, apply_path).
  net::GoalVerdict follow(TimeNs t, const motion::TimedPath& path, TimeNs start) noexcept;
  const Vec& velocity() const noexcept { return estimator_.velocity(); }

  int replica_count() const noexcept { return config_.replicas; }
  /// Per replica (the first replica_count()).
  const std::array<ReplicaCounters, kMaxReplicas>& replicas() const noexcept { return replica_; }
  bool safe() const noexcept { return safe_reason_ != SafeReason::kNone; }
  SafeReason safe_reason() const noexcept { return safe_reason_; }
  const SafetyCounters& safety() const noexcept { return safety_counters_; }
  const RcCounters& counters() const noexcept { return counters_; }

  /// Diagnostics (split only, not for the real-time path): the disturbance
  /// of paper eq. 14, d = n^ applied (computed by the MC from an older
  /// sample) - n^ of the RC's newest sample, for the last tick [N m].
  /// False if there is nothing to compare yet.
  bool model_term_error(Vec& d) noexcept;

 private:
  control::Tracker* own_tracker() noexcept;  // the law's (nullptr: central)
  // tick's parts: the law on a good reading (u_, the sample to send, the
  // command's age); the guard (watchdog, resume, limits, safe torque,
  // clamp); what goes out
  Status compute(const robot::JointMeasurement& m, RcTick& out) noexcept;
  Status guard(bool good, TimeNs now, const robot::JointMeasurement& m, const Vec& v,
               Status status) noexcept;
  Status finish_tick(Status status, RcTick& out) noexcept;
  RcNodeConfig config_;
  control::VelocityEstimator estimator_;
  control::InverseDynamicsController full_;  // local
  control::LwBlock lw_;                      // split
  control::ModelTerms hold_;                 // central: gravity until the first command
  net::Latest<net::Command> inbox_;
  control::ControllerOutput out_;
  std::uint64_t next_seq_ = 1;
  Vec u_;
  Vec last_q_;  // the newest good reading (model_term_error, the safe state on a sensor fault)
  TimeNs last_t_ = -1;     // its time: the estimator divides by the actual interval
  TimeNs last_good_ = -1;  // the period of the last good reading (sensor watchdog)
  TimeNs first_tick_ = -1;
  RcCounters counters_;
  /// Is this period's reading usable? Counts and, past the bound, trips.
  bool reading_ok(TimeNs t, const robot::JointMeasurement& m, Status read) noexcept;

  // safety
  void trip(SafeReason r, const Vec& q, int joint = -1, double value = 0) noexcept;
  /// The watchdog's verdict on the held command this period: fresh (a
  /// healthy period if also newer), or it trips.
  bool command_fresh(TimeNs now, const net::Command& c, const robot::JointMeasurement& m,
                     const Vec& v, bool good) noexcept;
  void check_limits(const robot::JointMeasurement& m, const Vec& v) noexcept;
  ModelGuard model_guard_;
  int trip_joint_ = -1;
  double trip_value_ = 0;
  void safe_torque(const Vec& q, const Vec& v) noexcept;
  control::ModelTerms guard_;  // the RC's own model for the safe state
  SafeReason safe_reason_ = SafeReason::kNone;
  SafetyCounters safety_counters_;
  Vec hold_q_, kp_, kd_, tau_limit_, vel_limit_, pos_lo_, pos_hi_, last_u_, zero_v_;
  bool have_position_ = false;  // a good reading has come at least once
  std::uint64_t last_command_seq_ = 0;
  TimeNs last_command_t_ = -1;  // with replicas: the held command's sample, for "newer"
  std::array<ReplicaCounters, kMaxReplicas> replica_{};
  int held_from_ = -1;  // the replica whose command is held
  int fresh_in_row_ = 0;
  TimeNs no_command_since_ = -1;  // the first tick of this session without any command
};

struct McNodeConfig {
  Placement placement = Placement::kSplit;  // central or split
  control::ControllerConfig control;        // its rejoin limits: central, after the RC was safe
};

/// Counters the MC node keeps itself.
struct McCounters {
  std::uint64_t ticks = 0;       // computations asked for
  std::uint64_t law_faults = 0;  // samples whose command was not finite (nothing sent)
};

}  // namespace splitloop::node

namespace splitloop {
template <>
struct CounterTable<node::McCounters> {
  using S = node::McCounters;
  static constexpr std::string_view group = "";
  static constexpr std::array<CounterRow<S>, 2> rows{{
      {"ticks", "computations", "Commands the MC's law was asked to compute.", &S::ticks},
      {"nonfinite_outputs", "computations",
       "Computations whose command was not finite, none sent (a split robot's samples; a "
       "central robot's MC periods, while one absurd sample stays the newest).",
       &S::law_faults},
  }};
};
}  // namespace splitloop

namespace splitloop::node {

struct McTick {
  bool send = false;
  net::Command command;
  Vec y;  // acceleration command (central) [rad/s^2]
  Status status = Status::kNoData;
};

class McNode {
 public:
  explicit McNode(const McNodeConfig& config);
  /// A sample from the RC arrived (newest-wins). True if it became the newest.
  bool receive(const net::Sample& s) noexcept;
  /// A new session: sequence numbers restart, so forget the newest sample.
  void begin_session() noexcept {
    inbox_.clear();
    next_seq_ = 1;
  }
  /// One MC period: computes from the newest sample (if any) the command to send.
  Status tick(TimeNs now, McTick& out) noexcept;

  const net::Latest<net::Sample>& inbox() const noexcept { return inbox_; }
  /// The law running on the MC (central), or nullptr (split).
  const control::Tracker* tracker() const noexcept;
  /// A goal for the reference (node/goals.hpp), central only (split answers
  /// kUnknownRobot: the RC's is the law), at the newest sample's time: the
  /// law's next update is at that time or later. No sample yet: kNotRunning.
  void goal(const net::Goal& g, net::GoalStatus& out) noexcept;
  /// A timed path (node/goals.hpp, apply_path), central only, at the newest
  /// sample's time; its t = 0 at `start_realtime` on CLOCK_REALTIME (0: now),
  /// `realtime_now` this node's CLOCK_REALTIME now.
  net::GoalVerdict follow(const motion::TimedPath& path, TimeNs start_realtime,
                          TimeNs realtime_now) noexcept;
  const McCounters& counters() const noexcept { return counters_; }

 private:
  McCounters counters_;
  McNodeConfig config_;
  control::InverseDynamicsController full_;  // central
  control::HBlock h_;                        // split
  net::Latest<net::Sample> inbox_;
  control::ControllerOutput out_;
  std::uint64_t next_seq_ = 1;
};

}  // namespace splitloop::node
