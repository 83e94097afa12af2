// 05: goals for a running robot from your own program.
//
//   goals --at HOST:PORT --key FILE [--robot ID]
//
// A commander (splitloop::link::Commander) talks to the command port of the
// node that generates the robot's reference (an RC's `command` block for a
// split robot, an MC's for a central one; docs/motion.md): it visits three
// goals, waiting at each until the arm is there, preempts a goal with
// another mid-motion, and stops one short. Every request is answered:
// accepted with the planned duration, or refused with the reason.
#include <chrono>
#include <cmath>
#include <iostream>
#include <splitloop/core/error.hpp>
#include <splitloop/link/commander.hpp>
#include <thread>

namespace sl = splitloop;

namespace {

/// Asks until no goal's motion runs and every joint is within `tol` of `goal`.
bool wait_there(sl::link::Commander& c, const sl::Vec& goal, double tol, double seconds) {
  for (int i = 0; i < seconds * 20; ++i) {
    const sl::net::GoalStatus s = c.query();
    if (s.verdict != sl::net::GoalVerdict::kAccepted) {
      std::cerr << c.explain(s) << "\n";
      return false;
    }
    if (!(s.state & sl::net::kGoalStateMoving) && (s.q - goal).cwiseAbs().maxCoeff() <= tol)
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  std::string at, key;
  std::uint32_t robot = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--at")
      at = argv[i + 1];
    else if (a == "--key")
      key = argv[i + 1];
    else if (a == "--robot")
      robot = static_cast<std::uint32_t>(std::atoi(argv[i + 1]));
  }
  if (at.empty() || key.empty()) {
    std::cerr << "usage: goals --at HOST:PORT --key FILE [--robot ID]\n";
    return 2;
  }
  try {
    sl::link::CommanderConfig cfg;
    cfg.node = sl::net::resolve(at);
    cfg.key = sl::net::load_key_file(key);
    cfg.robot_id = robot;
    sl::link::Commander c(cfg);
    // the robot's session may still be opening: ask until it runs
    for (int i = 0; i < 50 && c.query().verdict == sl::net::GoalVerdict::kNotRunning; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const int n = c.joints();
    std::cout << "robot " << robot << ": " << n << " joints\n";
    // three goals, one after the other (small offsets from where it is)
    const sl::Vec start = c.query().q_ref;
    int reached = 0;
    for (double x : {0.2, -0.2, 0.0}) {
      const sl::Vec goal = start + sl::Vec::Constant(n, x);
      const sl::net::GoalStatus s = c.move(goal);
      std::cout << "goal " << x << " rad from the start: " << c.explain(s) << "\n";
      if (s.verdict == sl::net::GoalVerdict::kAccepted && wait_there(c, goal, 0.01, 10)) ++reached;
    }
    // a goal replaced mid-motion: the new one starts from the reference's state, no jump
    (void)c.move(start + sl::Vec::Constant(n, 0.3));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const sl::net::GoalStatus pre = c.move(start - sl::Vec::Constant(n, 0.1));
    std::cout << "preempted mid-motion: " << c.explain(pre) << "\n";
    if (wait_there(c, start - sl::Vec::Constant(n, 0.1), 0.01, 10)) ++reached;
    // and a stop, short of a goal
    (void)c.move(start + sl::Vec::Constant(n, 0.3));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const sl::net::GoalStatus stop = c.stop();
    std::cout << "stop: " << c.explain(stop) << "\n";
    std::cout << "reached " << reached << " of 4 goals, then stopped\n";
    return reached == 4 && stop.verdict == sl::net::GoalVerdict::kAccepted ? 0 : 1;
  } catch (const sl::Error& e) {
    std::cerr << "goals: " << e.what() << "\n";
    return 1;
  }
}
