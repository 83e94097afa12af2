#pragma once
// The Robot a driver hands its measurements to, for a driver that owns its
// control loop (libfranka's `Robot::control(callback)`, ros2_control's
// read -> update -> write): each period the driver puts the joint reading it
// got from the hardware here, lets the RC step (runtime::RcRuntime::step), and
// takes the torque to send to the hardware. Real time: noexcept, no
// allocation, no lock (driver and RC run in the same thread).

#include "splitloop/robot/robot.hpp"

namespace splitloop::robot {

class HandoffRobot final : public Robot {
 public:
  /// n joints; the torque is zero until the first step.
  explicit HandoffRobot(int n) : n_(n), q_(Vec::Zero(n)), torque_(Vec::Zero(n)) {}

  /// The driver: this period's joint positions [rad], size n, and how the
  /// hardware read went (anything but kOk: the RC counts a sensor fault).
  /// The reading belongs to the period the RC steps next.
  void measured(const Vec& q, Status read = Status::kOk) noexcept {
    q_ = q;
    status_ = read;
  }
  /// The driver, after the RC stepped: the torque to command [N m], size n.
  const Vec& torque() const noexcept { return torque_; }
  /// What the RC last wrote was refused (wrong size, not finite): the torque kept.
  bool refused() const noexcept { return refused_; }

  int dof() const noexcept override { return n_; }
  Status read(TimeNs t, JointMeasurement& out) noexcept override {
    out.t = t;  // handed over for this very period
    out.q = q_;
    return status_;
  }
  Status write(TimeNs, const Vec& u) noexcept override {
    refused_ = u.size() != n_ || !all_finite(u);
    if (refused_) return u.size() != n_ ? Status::kBadSize : Status::kNotFinite;
    torque_ = u;
    return Status::kOk;
  }

 private:
  int n_;
  Vec q_;
  Status status_ = Status::kNoData;
  Vec torque_;
  bool refused_ = false;
};

}  // namespace splitloop::robot
