#pragma once
// The simulated robot ("true plant"): rigid-body dynamics with friction,
// integrated at a fixed substep, behind the Robot interface, with the
// imperfections of a real arm: torque saturation, first-order actuator lag,
// resolver quantisation and sensor noise.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "splitloop/core/names.hpp"
#include "splitloop/core/random.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/data.hpp"
#include "splitloop/dynamics/model.hpp"
#include "splitloop/robot/robot.hpp"

namespace splitloop::plant {

enum class Integrator : std::uint8_t {
  kRk4,                // classical 4th-order Runge-Kutta
  kSemiImplicitEuler,  // v += h a(q, v); q += h v (MuJoCo's "Euler")
  /// (B + h D) dv = h (u - n - friction), q += h v: the friction's slope D
  /// implicit, stable for any friction (dynamics::friction_implicit_step)
  kImplicitFriction,
};
inline constexpr Names<Integrator, 3> kIntegratorNames{
    {{Integrator::kRk4, "rk4"},
     {Integrator::kSemiImplicitEuler, "euler"},
     {Integrator::kImplicitFriction, "implicit"}}};

struct PlantConfig {
  /// Integration substep [ns] (default 0.1 ms). Time spans that are not a
  /// multiple of it end with one shorter step, so event times are exact.
  TimeNs substep = 100'000;
  Integrator integrator = Integrator::kRk4;
  /// Per joint, size n; an empty vector means "off" for every joint.
  Vec quantisation;            // resolver step [rad]; 0 = continuous
  Vec quantisation_offset;     // where the grid sits, in counts, within [0, 1)
  Vec noise_std;               // Gaussian position noise [rad]; 0 = none
  Vec actuator_time_constant;  // first-order torque lag [s]; 0 = instantaneous
  Vec torque_limit;            // |u| limit [N m]; empty = the model's effort limits
  /// The joints' position limits are hard stops: a joint that reaches one
  /// stays there, its velocity into it taken away (an inelastic stop), as a
  /// real arm's end stop does; each arrival counted. Off: it passes freely.
  bool end_stops = false;
  std::uint64_t seed = 0;  // sensor noise stream
};

/// Rigid-body physics someone else wrote (MuJoCo: splitloop/mujoco/): the
/// robot keeps its sensors, actuators and counters and hands each substep to
/// it, so a controller can be judged against physics splitloop did not write.
/// Both calls are real-time safe in an implementation (no allocation).
class ExternalPhysics {
 public:
  virtual ~ExternalPhysics() = default;
  virtual std::string_view name() const noexcept = 0;
  /// Moves the state to (q, v).
  virtual void set_state(const Vec& q, const Vec& v) noexcept = 0;
  /// Advances h [s] with the joint torques tau held and writes the new state;
  /// false if the step failed (the state is then unchanged).
  virtual bool step(double h, const Vec& tau, Vec& q, Vec& v) noexcept = 0;
};

/// Counters a run reports; never reset by the plant itself.
struct PlantCounters {
  std::uint64_t substeps = 0;
  std::uint64_t writes = 0;
  std::uint64_t saturated_writes = 0;   // a write clipped by the torque limit
  std::uint64_t rejected_writes = 0;    // NaN/Inf or wrong size: previous command kept
  std::uint64_t dynamics_failures = 0;  // forward dynamics failed: step skipped
  /// Arrivals at an end stop (PlantConfig::end_stops), all joints, and the
  /// first one's time [ns] and joint (-1: none).
  std::uint64_t end_stop_hits = 0;
  TimeNs first_end_stop_t = -1;
  int first_end_stop_joint = -1;
};

class SimulatedRobot final : public robot::Robot {
 public:
  /// Starts at rest-or-moving state (q0, v0) at time 0 with zero torque.
  /// Throws splitloop::Error on a config that does not fit the model. A
  /// friction too stiff for an explicit integrator at the substep (a light
  /// link's Coulomb friction) is integrated implicitly instead, and said so
  /// by integrator() and integrator_note() (docs/plant.md). With `physics`,
  /// the substeps are its own (config.integrator does not apply) and `model`
  /// is what it simulates (for energy() and the logs).
  SimulatedRobot(dynamics::Model model, PlantConfig config, const Vec& q0, const Vec& v0,
                 std::unique_ptr<ExternalPhysics> physics = nullptr);
  /// The physics that steps it: "splitloop" or the external one's name.
  std::string_view physics_name() const noexcept;
  /// The integrator it uses: the configured one, or kImplicitFriction where
  /// the friction was too stiff for it.
  Integrator integrator() const noexcept { return integrator_; }
  /// Why it differs from the configured one ("" when it does not).
  const std::string& integrator_note() const noexcept { return integrator_note_; }

  int dof() const noexcept override { return model_.nv(); }
  Status read(TimeNs t, robot::JointMeasurement& out) noexcept override;
  Status write(TimeNs t, const Vec& u) noexcept override;

  /// Integrates up to time t with the held command (no-op if t <= time()).
  void advance_to(TimeNs t) noexcept;

  /// What the sensors read now, without advancing: the true position through
  /// the resolver's grid, plus noise drawn from `noise` (read() uses the
  /// robot's own stream; a logger passes its own, so logging draws nothing
  /// from the robot's).
  void measure(Vec& out, Rng& noise) const noexcept;

  /// Places the robot at (q, v) now, keeping time and command (tests,
  /// benchmarks, and scenarios that start the arm on its reference).
  Status reset_state(const Vec& q, const Vec& v) noexcept;

  // Ground truth, for logs and tests.
  TimeNs time() const noexcept { return time_; }
  const Vec& q() const noexcept { return q_; }
  const Vec& v() const noexcept { return v_; }
  const Vec& commanded_torque() const noexcept { return command_; }
  const Vec& applied_torque() const noexcept { return applied_; }
  const PlantCounters& counters() const noexcept { return counters_; }
  const dynamics::Model& model() const noexcept { return model_; }
  const PlantConfig& config() const noexcept { return config_; }
  /// Kinetic + potential energy of the true state [J].
  double energy() noexcept;

 private:
  void step(double h) noexcept;
  void step_rk4(double h) noexcept;
  void step_euler(double h) noexcept;
  void step_implicit(double h) noexcept;
  void step_external(double h) noexcept;
  void lag_step(double h) noexcept;  // the exact first-order actuator response over h
  /// After a substep: a joint beyond its limit is stopped there (ours; an
  /// external physics has its own stops) and each arrival counted.
  void end_stops() noexcept;
  /// Acceleration at (q, v) with actuator torque tau; false if dynamics failed.
  bool accel(const Vec& q, const Vec& v, const Vec& tau, Vec& out) noexcept;

  dynamics::Model model_;
  PlantConfig config_;
  dynamics::Data data_;
  Rng rng_;
  TimeNs time_ = 0;
  Vec q_, v_;
  Vec command_;   // held torque command (after saturation)
  Vec applied_;   // actuator output (lags the command)
  Vec lag_rate_;  // 1/T per joint, 0 where there is no lag
  bool has_lag_ = false;
  PlantCounters counters_;
  std::uint64_t at_stop_ = 0;  // bit i: joint i at one of its stops
  std::unique_ptr<ExternalPhysics> physics_;
  Integrator integrator_;
  std::string integrator_note_;
};

}  // namespace splitloop::plant
