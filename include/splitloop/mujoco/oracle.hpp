#pragma once
// MuJoCo (Debian's libmujoco 2.2.2) on the same URDF as splitloop, as an
// oracle: its mass matrix and inverse dynamics, which the oracle tests
// compare splitloop's with and the benchmarks time beside it. Constraints
// (limits, frictionloss, contacts) are disabled, so mj_forward is the
// unconstrained forward dynamics splitloop computes. The same module steps
// the true plant with MuJoCo (mujoco_physics.hpp); both load through one
// loader (MuJoCo's XML parser keeps global state: one load at a time).
//
// Built when SPLITLOOP_WITH_MUJOCO is ON (the default).

#include <string>

#include "splitloop/core/types.hpp"

struct mjModel_;  // MuJoCo's own (mujoco/mujoco.h), for a caller that uses it directly
struct mjData_;

namespace splitloop::mujoco {

class Oracle {
 public:
  /// Loads a URDF (or MJCF) file. Throws splitloop::Error with MuJoCo's message.
  explicit Oracle(const std::string& path);
  ~Oracle();
  Oracle(const Oracle&) = delete;
  Oracle& operator=(const Oracle&) = delete;

  int nv() const noexcept;
  /// MuJoCo's model and data, for a caller that calls MuJoCo itself.
  mjModel_* model() noexcept { return model_; }
  mjData_* data() noexcept { return data_; }

  /// Full inverse dynamics M a + c(q, v) (kinematics + mj_rne).
  Vec inverse_dynamics(const Vec& q, const Vec& v, const Vec& a);
  /// Joint-space inertia matrix (kinematics + mj_crb + mj_fullM).
  Mat mass_matrix(const Vec& q);

 private:
  void set_state(const Vec& q, const Vec& v, const Vec& a);
  mjModel_* model_ = nullptr;
  mjData_* data_ = nullptr;
};

}  // namespace splitloop::mujoco
