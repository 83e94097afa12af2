// splitloop move: a goal for a running robot (docs/motion.md, "Goals at run
// time"), sent to the command port of the node that generates its
// reference; then waits until the arm is there, printing progress.

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <thread>

#include "commands.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/link/commander.hpp"
#include "splitloop/rt/periodic.hpp"

namespace splitloop::app {

namespace {

/// The largest |a - b| and its joint (from 1).
std::pair<double, int> worst(const Vec& a, const Vec& b) {
  double w = 0.0;
  int at = 1;
  for (int i = 0; i < a.size() && i < b.size(); ++i)
    if (std::abs(a[i] - b[i]) > w) {
      w = std::abs(a[i] - b[i]);
      at = i + 1;
    }
  return {w, at};
}

}  // namespace

int run_move(const MoveArgs& a) {
  if (a.stop == !a.to.empty())
    throw Error(expected_found("splitloop move", "either --to q_1 .. q_n or --stop",
                               a.stop ? "both" : "neither"));
  link::CommanderConfig cc;
  cc.node = net::resolve(a.at);
  cc.key = net::load_key_file(a.key);
  cc.robot_id = a.robot;
  link::Commander commander(cc);
  std::cout << std::fixed << std::setprecision(3);
  const int n = commander.joints();
  Vec goal;
  if (!a.stop) {
    if (static_cast<int>(a.to.size()) != n)
      throw Error(expected_found("--to", cat(n, " values (robot ", a.robot, "'s joints)"),
                                 cat(a.to.size())));
    goal = Eigen::Map<const Eigen::VectorXd>(a.to.data(), n);
    if (a.degrees) goal *= M_PI / 180.0;
  }
  const net::GoalStatus answer = a.stop ? commander.stop() : commander.move(goal, a.duration);
  if (answer.verdict != net::GoalVerdict::kAccepted) {
    std::cerr << "splitloop move: robot " << a.robot << ": " << commander.explain(answer) << "\n";
    return 1;
  }
  std::cout << "robot " << a.robot << ": " << (a.stop ? "stop " : "goal ") << commander.explain(answer)
            << std::endl;
  if (a.no_wait) return 0;
  // a stop ends where the reference comes to rest
  const TimeNs start = rt::now(), until = start + from_seconds(a.timeout);
  TimeNs next_print = start;
  net::GoalStatus s = answer;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    s = commander.query();
    if (s.verdict != net::GoalVerdict::kAccepted) {
      std::cerr << "splitloop move: robot " << a.robot << ": " << commander.explain(s) << "\n";
      return 1;
    }
    const Vec& target = a.stop ? s.q_ref : goal;
    const auto [err, joint] = worst(s.q, target);
    const bool moving = (s.state & net::kGoalStateMoving) != 0;
    const double elapsed = to_seconds(rt::now() - start);
    if (s.state & net::kGoalStateSafe) {
      std::cerr << "splitloop move: robot " << a.robot << " entered its safe state after "
                << elapsed << " s (docs/safety.md); the goal stays and is resumed from there\n";
      return 1;
    }
    if (!moving && err <= a.tolerance) {
      std::cout << "robot " << a.robot << ": there after " << elapsed << " s, max |q - goal| "
                << err << " (joint " << joint << ", tolerance " << a.tolerance << ")" << std::endl;
      return 0;
    }
    if (rt::now() >= until) {
      std::cerr << "splitloop move: robot " << a.robot << ": timed out after " << a.timeout
                << " s: max |q - goal| " << err << " at joint " << joint << " (tolerance "
                << a.tolerance << ")" << (moving ? ", the motion still running" : "") << "\n";
      return 1;
    }
    if (rt::now() >= next_print) {
      std::cout << "  t = " << elapsed << " s: ";
      if (moving) std::cout << "moving, " << s.remaining_s << " s left";
      else std::cout << "at rest";
      std::cout << ", max |q - goal| " << err << " (joint " << joint << ")" << std::endl;
      next_print += 500 * kNsPerMs;
    }
  }
}

}  // namespace splitloop::app
