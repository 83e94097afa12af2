#pragma once
// What one robot's run leaves: the log at the log rate, the link
// statistics, and the counters the nodes and the plant keep. The
// virtual-time co-simulation and the real RC fill it through the same
// RunRecorder calls, so the two worlds report the same figures in the same
// form (compute_metrics reads either).

#include <cstdint>
#include <vector>

#include "splitloop/control/controller.hpp"
#include "splitloop/node/nodes.hpp"
#include "splitloop/plant/simulated_robot.hpp"

namespace splitloop::node {

struct LinkStats {
  std::uint64_t sent = 0;
  std::uint64_t lost = 0;       // dropped by the channel (or the injected impairment)
  std::uint64_t delivered = 0;  // arrived and became the newest
  std::uint64_t stale = 0;      // arrived after a newer one: discarded
  std::uint64_t in_flight = 0;  // still travelling when the run ended
};

/// Time series at the log period; joint quantities row-major (n per row).
struct RunLog {
  int n = 0;
  /// Each joint's type, size n (empty: all revolute): a prismatic joint's
  /// positions are in m, and its errors are reported in mm, not degrees.
  std::vector<dynamics::JointType> types;
  std::vector<double> t;      // [s]
  std::vector<double> qd, q;  // reference and true position [rad] (a hardware robot: measured)
  /// The sensors' reading at the row's time [rad] (a simulated robot's
  /// resolver grid and noise applied to its true position); may be empty.
  std::vector<double> qm;
  std::vector<double> u;  // torque commanded to the robot [N m]
  /// Torque the actuators apply [N m] (a simulated robot's lagged command);
  /// empty when the robot does not report it.
  std::vector<double> tau;
  /// Sliding variable and acceleration command of the law; NaN where the law
  /// runs in another process (central, on a real RC: the MC logs them).
  std::vector<double> s, y;
  std::vector<double>
      age_ms;  // age of the command of the last RC period (central: u, split: n^); -1 none
  std::size_t rows() const noexcept { return t.size(); }
};

/// An entry into the safe state (with its reason), or an exit from it (with
/// the reason that ended: kStale resumes on a fresh command stream, kSensor
/// on good readings; the others are latched and never end).
struct SafetyEvent {
  TimeNs t = 0;  // experiment time [ns]
  bool entered = true;
  SafeReason reason = SafeReason::kNone;
  /// An entry's joint (0-based; -1: none, or the whole arm) and value (RcTick::trip_value).
  int joint = -1;
  double value = 0;
};

struct RunRecord {
  RunLog log;
  LinkStats uplink, downlink;
  /// A stream of setpoints (co-simulation): delivered = followed, stale =
  /// arrived but dropped (overtaken by a newer one, or refused).
  LinkStats command;
  plant::PlantCounters plant;             // the simulated robot's (all 0 for a hardware robot)
  RcCounters rc;                          // the RC node's own
  SafetyCounters safety;                  // the RC's guard
  McCounters mc;                          // the MC node's own (the co-simulation's; 0 on a real RC)
  std::vector<ReplicaCounters> replicas;  // per replicated MC (empty: one MC)
  std::vector<double> tick_age_ms;        // per RC period, the applied command's age (>= 0 only)
  std::vector<SafetyEvent> events;        // entries into and exits from the safe state
  /// diagnose_model_term (co-simulation, split): |d_i| per RC period, n per row [N m].
  std::vector<double> model_term_error;
  /// What did not fit the room allocated before the run (never silently lost).
  std::uint64_t dropped_rows = 0, dropped_events = 0;
  /// Periods whose law refused its inputs or gave NaN/Inf, on either node.
  std::uint64_t controller_faults() const noexcept { return rc.law_faults + mc.law_faults; }
};

class RunRecorder {
 public:
  /// Records into `record` (which must outlive the recorder), with room for
  /// `rows` log rows of the model's joints and `periods` RC periods: nothing
  /// allocates after this (rows beyond the room are dropped, and counted).
  RunRecorder(RunRecord& record, const dynamics::Model& model, std::size_t rows,
              std::size_t periods);
  /// After every RC period: the applied command's age, safe-state entries and exits.
  void rc_period(TimeNs t, const RcTick& tick) noexcept;
  /// What one log row holds; the pointers may be null (the value is then
  /// unknown: NaN in qm, tau, s and y).
  struct Row {
    const Vec& qd;                          // reference
    const Vec& q;                           // true position (or measured, on hardware)
    const Vec* qm;                          // sensor reading
    const Vec& u;                           // commanded torque
    const Vec* tau;                         // applied torque
    const control::Tracker* law = nullptr;  // where this process runs the law: s
    const Vec* y = nullptr;                 // and y
  };
  /// One log row at time t.
  void row(TimeNs t, const Row& r) noexcept;
  /// The counters the nodes and the plant kept, copied in at the end.
  void finish(const RcNode& rc, const McNode* mc, const plant::PlantCounters* plant) noexcept;

 private:
  RunRecord& rec_;
  double last_age_ms_ = -1.0;
  bool was_safe_ = false;
  SafeReason last_reason_ = SafeReason::kNone;
  Vec nan_;
};

}  // namespace splitloop::node
