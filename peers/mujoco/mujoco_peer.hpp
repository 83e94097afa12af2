#pragma once
// MuJoCo (Debian's libmujoco-dev 2.2.2) loading the same URDF as splitloop,
// wrapped for the oracle tests and the benchmarks.

#include <mujoco/mujoco.h>

#include <string>

#include "splitloop/core/types.hpp"

namespace splitloop::peers {

class MujocoPeer {
 public:
  /// Loads a URDF (or MJCF). Throws std::runtime_error with MuJoCo's message.
  /// Constraints (limits, frictionloss, contacts) are disabled so that
  /// mj_forward is the unconstrained forward dynamics splitloop computes.
  explicit MujocoPeer(const std::string& path);
  ~MujocoPeer();
  MujocoPeer(const MujocoPeer&) = delete;
  MujocoPeer& operator=(const MujocoPeer&) = delete;

  int nv() const { return model_->nv; }
  mjModel* model() { return model_; }
  mjData* data() { return data_; }

  void set_state(const Vec& q, const Vec& v, const Vec& a);
  /// Full inverse dynamics M a + c(q, v) (kinematics + mj_rne).
  Vec inverse_dynamics(const Vec& q, const Vec& v, const Vec& a);
  /// Joint-space inertia matrix (kinematics + mj_crb + mj_fullM).
  Mat mass_matrix(const Vec& q);

 private:
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
};

}  // namespace splitloop::peers
