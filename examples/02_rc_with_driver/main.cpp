// 02: a Remote Controller driving your own robot driver.
//
//   rc_with_driver --mc HOST:PORT --key FILE [--scenario FILE] [--seconds S]
//
// The driver is yours: a class implementing splitloop::robot::Robot. Here it
// stands in for hardware with a thread of its own that runs the arm (a
// simulated one, so that the example runs anywhere) at 4 kHz and applies
// each torque 0.3 ms after it is commanded, as a fieldbus would. The RC's
// real-time loop calls read() and write() once per period; they must not
// block, allocate or lock, so the two threads meet in lock-free mailboxes.
// Run `splitloop mc` with the same scenario and key first.
#include <algorithm>
#include <atomic>
#include <cstring>
#include <iostream>
#include <limits>
#include <splitloop/core/error.hpp>
#include <splitloop/net/auth.hpp>
#include <splitloop/rt/periodic.hpp>
#include <splitloop/runtime/rc_runtime.hpp>
#include <splitloop/scenario/scenario.hpp>
#include <splitloop/scenario/system.hpp>
#include <thread>

#include "rc_example.hpp"

namespace sl = splitloop;

/// The newest value from one thread to another, without a lock or a data
/// race: a triple buffer. The writer fills its own slot and swaps it with
/// the "ready" one; the reader swaps the ready one for its own when a newer
/// value is there. Neither ever waits.
template <typename T>
class Latest {
 public:
  void put(const T& value) noexcept {  // the writer's thread only
    slots_[write_] = value;
    write_ = ready_.exchange(write_ | kFresh, std::memory_order_acq_rel) & kSlot;
  }
  const T& get() noexcept {  // the reader's thread only
    if (ready_.load(std::memory_order_relaxed) & kFresh)
      read_ = ready_.exchange(read_, std::memory_order_acq_rel) & kSlot;
    return slots_[read_];
  }

 private:
  static constexpr int kSlot = 3, kFresh = 4;
  T slots_[3]{};
  std::atomic<int> ready_{0};
  int write_ = 1, read_ = 2;
};

/// The stand-in for your hardware and its driver.
class StandInArm final : public sl::robot::Robot {
 public:
  explicit StandInArm(std::unique_ptr<sl::plant::SimulatedRobot> arm) : arm_(std::move(arm)) {
    readings_.put({arm_->q(), true, sl::rt::now()});
    hardware_ = std::thread([this] { run(); });
  }
  ~StandInArm() override {
    stop_.store(true);
    hardware_.join();
  }
  int dof() const noexcept override { return arm_->dof(); }

  // the RC's loop: the newest reading the hardware published (never blocks)
  sl::Status read(sl::TimeNs t, sl::robot::JointMeasurement& out) noexcept override {
    const Reading& r = readings_.get();
    // stamped when the hardware sampled it, on the RC's clock: a reading the
    // hardware has not refreshed (its thread stalled) is not new, and the
    // velocity is estimated over the time that really passed. The RC's t is
    // its period's deadline; this call comes a wake-up latency after it, so
    // the offset between the two clocks is the smallest (now - t) seen, not
    // this call's (a late wake-up would make the reading look older than it
    // is, and the next one a fraction of a period newer: a velocity spike)
    offset_ = std::min(offset_, sl::rt::now() - t);
    out.t = r.at - offset_;
    out.q = r.q;
    return r.ok ? sl::Status::kOk : sl::Status::kNoData;
  }
  // the RC's loop: hand the torque to the hardware thread (never blocks)
  sl::Status write(sl::TimeNs, const sl::Vec& u) noexcept override {
    if (u.size() != dof() || !sl::all_finite(u)) return sl::Status::kNotFinite;
    commands_.put({u, sl::rt::now()});
    return sl::Status::kOk;
  }

 private:
  struct Reading {
    sl::Vec q;
    bool ok = false;    // nothing read yet
    sl::TimeNs at = 0;  // when the hardware sampled it (sl::rt::now()'s clock)
  };
  struct Command {
    sl::Vec u;
    sl::TimeNs at = 0;
  };
  void run() {
    // the hardware: 4 kHz, each command applied 0.3 ms after it was sent
    sl::rt::PeriodicTask task(250'000);
    const sl::TimeNs start = sl::rt::now();
    sl::robot::JointMeasurement m;
    m.q = sl::Vec::Zero(arm_->dof());
    while (!stop_.load()) {
      const sl::TimeNs now = task.wait();
      const Command& c = commands_.get();
      if (c.u.size() == arm_->dof() && now - c.at >= 300'000) (void)arm_->write(now - start, c.u);
      // stamped with the time the arm was sampled at (this period's
      // deadline), not when the thread got to it: after a stall the late
      // periods run back to back, and wake-up stamps would be a fraction of
      // the time their states are apart (a velocity spike at the RC)
      if (sl::ok(arm_->read(now - start, m))) readings_.put({m.q, true, now});
      task.done();
    }
  }
  std::unique_ptr<sl::plant::SimulatedRobot> arm_;
  sl::TimeNs offset_ = std::numeric_limits<sl::TimeNs>::max();  // rt::now() - the RC's t
  Latest<Reading> readings_;                                    // hardware -> RC
  Latest<Command> commands_;                                    // RC -> hardware
  std::atomic<bool> stop_{false};
  std::thread hardware_;
};

int main(int argc, char** argv) {
  rc_example::Args args;
  if (!rc_example::parse(
          argc, argv, "rc_with_driver",
          std::string(SPLITLOOP_DATA_DIR) + "/config/experiments/split_sin_30ms.yaml", args))
    return 2;
  const std::string &mc = args.mc, &key = args.key;
  const double seconds = args.seconds;
  try {
    sl::net::crypto_init();
    const sl::scenario::Scenario sc = rc_example::short_run(args);
    // the RC's part for robot 1 from the scenario, with your driver as the robot
    // (a real arm's truth is not known: the log shows the readings)
    sl::runtime::RcRobotSetup setup = sl::scenario::rc_robot_setup(
        sc, 1, std::make_unique<StandInArm>(sl::scenario::make_plant(sc)));
    setup.mc = sl::net::resolve(mc);
    setup.psk = sl::net::load_key_file(key);
    sl::runtime::RcRuntimeConfig cfg;
    cfg.period = sc.timing.rc_period;
    cfg.duration = sl::from_seconds(sc.duration_s);
    cfg.robots.push_back(std::move(setup));
    sl::runtime::RcRuntime rc(std::move(cfg));
    const sl::runtime::RcRunResult r = rc.run();
    const sl::runtime::RcRobotResult& robot = r.robots.at(0);
    if (!robot.failure.empty()) {
      std::cerr << "the RC failed: " << robot.failure << "\n";
      return 1;
    }
    // the error against the reference, from the readings the RC logged
    const sl::node::RunLog& log = robot.run.log;
    double worst = 0;
    for (std::size_t k = log.rows() / 2; k < log.rows(); ++k)
      for (int i = 0; i < log.n; ++i)
        worst = std::max(worst, std::abs(log.qd[k * log.n + i] - log.q[k * log.n + i]));
    std::cout << "drove robot 1 for " << seconds << " s: " << robot.link.sessions << " session(s), "
              << robot.link.received.accepted << " commands accepted, " << robot.run.safety.trips
              << " safe-state trips";
    for (const auto& e : robot.run.events)
      if (e.entered)
        std::cout << " (" << sl::node::to_string(e.reason) << " at " << e.t / 1e9 << " s)";
    std::cout << ", round trip p99 " << robot.round_trip.percentile(0.99) / 1000
              << " us, worst error in the second "
              << "half " << worst * 180 / 3.14159265358979 << " deg\n";
    return r.ok && worst * 180 / 3.14159265358979 < 5 ? 0 : 1;
  } catch (const sl::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}
