// 03: a driver that owns its control loop.
//
//   driver_owns_loop --mc HOST:PORT --key FILE [--scenario FILE] [--seconds S]
//
// The shape of libfranka's Robot::control(callback) and ros2_control's
// read -> update -> write: the hardware's driver runs the 1 kHz loop and
// calls you once per period with the joint reading; you return the torque.
// Here the "driver" is a loop of this program around a simulated arm; the
// callback hands the reading to a robot::HandoffRobot, steps the RC
// (runtime::RcRuntime::step: receive, control, send; no sleeping), and takes the
// torque it produced. Run `splitloop mc` with the same scenario and key first.
#include <iostream>
#include <splitloop/core/error.hpp>
#include <splitloop/net/auth.hpp>
#include <splitloop/robot/handoff_robot.hpp>
#include <splitloop/rt/periodic.hpp>
#include <splitloop/runtime/rc_runtime.hpp>
#include <splitloop/scenario/scenario.hpp>
#include <splitloop/scenario/system.hpp>

#include "rc_example.hpp"

namespace sl = splitloop;

int main(int argc, char** argv) {
  rc_example::Args args;
  if (!rc_example::parse(
          argc, argv, "driver_owns_loop",
          std::string(SPLITLOOP_DATA_DIR) + "/config/experiments/split_sin_30ms.yaml", args))
    return 2;
  const std::string &mc = args.mc, &key = args.key;
  try {
    sl::net::crypto_init();
    const sl::scenario::Scenario sc = rc_example::short_run(args);
    const int n = sc.model->nv();
    // the "hardware" the driver talks to: a simulated arm
    std::unique_ptr<sl::plant::SimulatedRobot> arm = sl::scenario::make_plant(sc);

    // the RC, with a handoff robot between it and the driver
    // (simulated here, so the log can show the truth)
    auto handoff = std::make_unique<sl::robot::HandoffRobot>(n);
    sl::robot::HandoffRobot& port = *handoff;
    sl::runtime::RcRobotSetup setup =
        sl::scenario::rc_robot_setup(sc, 1, std::move(handoff), arm.get());
    setup.mc = sl::net::resolve(mc);
    setup.psk = sl::net::load_key_file(key);
    sl::runtime::RcRuntimeConfig cfg;
    cfg.period = sc.timing.rc_period;
    cfg.duration = sl::from_seconds(sc.duration_s);
    cfg.robots.push_back(std::move(setup));
    sl::runtime::RcRuntime rc(std::move(cfg));
    rc.begin();

    // the driver's loop and its per-period callback
    sl::rt::PeriodicTask loop(sc.timing.rc_period);
    const sl::TimeNs start = sl::rt::now();
    sl::robot::JointMeasurement reading;
    bool running = true;
    while (running) {
      const sl::TimeNs now = loop.wait();
      // the driver read the joints...
      const sl::Status read = arm->read(now - start, reading);
      // ...and calls back: reading in, one RC period, torque out
      port.measured(reading.q, read);
      running = rc.step(now);
      // ...and commands the torque
      (void)arm->write(now - start, port.torque());
      loop.done();
    }
    const sl::runtime::RcRunResult r = rc.finish();
    const sl::runtime::RcRobotResult& robot = r.robots.at(0);
    if (!robot.failure.empty()) {
      std::cerr << "the RC failed: " << robot.failure << "\n";
      return 1;
    }
    const sl::node::RunLog& log = robot.run.log;
    double worst = 0;
    for (std::size_t k = log.rows() / 2; k < log.rows(); ++k)
      for (int i = 0; i < n; ++i)
        worst = std::max(worst, std::abs(log.qd[k * n + i] - log.q[k * n + i]));
    std::cout << "the driver's loop ran " << loop.stats().cycles << " periods ("
              << loop.stats().missed_periods << " missed); the RC: " << robot.link.sessions
              << " session(s), " << robot.link.received.accepted << " commands, "
              << robot.run.safety.trips << " safe-state trips; worst error in the second half "
              << worst * 180 / 3.14159265358979 << " deg\n";
    return r.ok && worst * 180 / 3.14159265358979 < 5 ? 0 : 1;
  } catch (const sl::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}
