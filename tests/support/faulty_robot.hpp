#pragma once
// A robot whose sensors fail on purpose: it wraps the simulated plant and,
// inside the given windows of time, returns an error (kFail), an old reading
// (kStale: stamped with the window's start, again and again), or blocks the
// caller before answering (kStall, real time only: `block` per read, or the
// whole window once when `block` is 0).

#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "splitloop/plant/simulated_robot.hpp"

namespace splitloop::test {

struct SensorFault {
  enum Kind { kFail, kStale, kStall } kind = kFail;
  TimeNs from = 0, to = 0;  // [from, to) of the time the RC asks for
  TimeNs block = 0;         // kStall: how long each read in the window blocks
};

class FaultyRobot final : public robot::Robot {
 public:
  FaultyRobot(std::unique_ptr<plant::SimulatedRobot> inner, std::vector<SensorFault> faults)
      : inner_(std::move(inner)), faults_(std::move(faults)), stalled_(faults_.size(), false) {}
  int dof() const noexcept override { return inner_->dof(); }
  Status read(TimeNs t, robot::JointMeasurement& out) noexcept override {
    for (std::size_t i = 0; i < faults_.size(); ++i) {
      const SensorFault& f = faults_[i];
      if (t < f.from || t >= f.to) continue;
      ++faulty_reads_;
      switch (f.kind) {
        case SensorFault::kFail:
          return Status::kInvalid;
        case SensorFault::kStale:  // the window's first reading, again and again
          if (!stalled_[i]) {
            stalled_[i] = true;
            if (!ok(inner_->read(t, old_))) return Status::kInvalid;
          }
          inner_->advance_to(t);
          out = old_;
          return Status::kOk;
        case SensorFault::kStall:
          if (f.block > 0) {
            std::this_thread::sleep_for(std::chrono::nanoseconds(f.block));
          } else if (!stalled_[i]) {
            stalled_[i] = true;
            std::this_thread::sleep_for(std::chrono::nanoseconds(f.to - f.from));
          }
          break;
      }
    }
    return inner_->read(t, out);
  }
  Status write(TimeNs t, const Vec& u) noexcept override { return inner_->write(t, u); }
  plant::SimulatedRobot& inner() { return *inner_; }
  std::uint64_t faulty_reads() const { return faulty_reads_; }

 private:
  std::unique_ptr<plant::SimulatedRobot> inner_;
  std::vector<SensorFault> faults_;
  std::vector<bool> stalled_;  // the window's one stall (or first reading) is done
  robot::JointMeasurement old_;
  std::uint64_t faulty_reads_ = 0;
};

}  // namespace splitloop::test
