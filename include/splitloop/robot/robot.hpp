#pragma once
// The robot as the Remote Controller sees it: sensors to read, torques to
// write. The simulated plant implements it; a hardware driver can too. Both
// calls run in the RC's real-time loop: noexcept, allocation-free, non-blocking.

#include "splitloop/core/status.hpp"
#include "splitloop/core/time.hpp"
#include "splitloop/core/types.hpp"

namespace splitloop::robot {

/// One reading of the joint sensors.
struct JointMeasurement {
  TimeNs t = 0;  // when the sensors were sampled [ns]
  Vec q;         // measured joint positions [rad] (or [m] for prismatic joints), size n
};

class Robot {
 public:
  virtual ~Robot() = default;

  /// Number of joints n.
  virtual int dof() const noexcept = 0;

  /// The newest joint reading at time t. Calls come with non-decreasing t.
  /// out.t is when the sensors were sampled (<= t; a driver whose hardware
  /// samples on its own clock gives t minus the reading's age): the RC
  /// estimates velocity over these stamps and refuses a reading not newer
  /// than the last.
  virtual Status read(TimeNs t, JointMeasurement& out) noexcept = 0;

  /// Commands joint torques u [N m], size n, from time t until the next write.
  /// A non-finite or wrongly sized u is refused (kNotFinite / kBadSize) and the
  /// previous command stays; a u beyond the torque limits is clipped (kSaturated).
  virtual Status write(TimeNs t, const Vec& u) noexcept = 0;
};

}  // namespace splitloop::robot
