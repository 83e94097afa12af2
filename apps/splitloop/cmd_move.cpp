// splitloop move: a goal for a running robot (docs/motion.md, "Goals at run
// time"), sent to the command port of the node that generates its
// reference; then waits until the arm is there, printing progress.

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <optional>
#include <thread>

#include "commands.hpp"
#include "joint_args.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/link/commander.hpp"
#include "splitloop/rt/periodic.hpp"

namespace splitloop::app {

namespace {

/// The joint (from 1) whose |a - b| is the largest share of its tolerance,
/// and that share.
std::pair<double, int> worst(const Vec& a, const Vec& b, const Vec& tolerance) {
  double w = 0.0;
  int at = 1;
  for (int i = 0; i < a.size() && i < b.size(); ++i)
    if (std::abs(a[i] - b[i]) / tolerance[i] > w) {
      w = std::abs(a[i] - b[i]) / tolerance[i];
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
  // each joint's kind, as the node says: --deg never reads a length
  const std::vector<dynamics::JointType> types = commander.joint_types();
  std::optional<dynamics::Model> model;
  if (!a.urdf.empty()) {
    model = dynamics::load_urdf(a.urdf);
    if (model->nv() != n || dynamics::joint_types(*model) != types)
      throw Error(expected_found(
          "--urdf", cat("robot ", a.robot, "'s joints (", n, ", of the kinds its node says)"),
          cat("'", a.urdf, "' with ", model->nv(), " joints")));
  }
  Vec goal;
  if (!a.stop) {
    if (static_cast<int>(a.to.size()) != n)
      throw Error(expected_found("--to", cat(n, " values (robot ", a.robot, "'s joints)"),
                                 cat(a.to.size())));
    std::vector<std::string> names;
    if (model)
      for (int i = 0; i < model->nv(); ++i) names.push_back(model->joint(i).name);
    goal = joint_arguments(a.to, types, dynamics::Dim::kPosition, a.degrees, "--to", names);
    std::cout << "robot " << a.robot << ": goal";
    for (int i = 0; i < n; ++i)
      std::cout << (i ? ", " : " ")
                << dynamics::format_value(goal[i], types[static_cast<std::size_t>(i)],
                                          dynamics::Dim::kPosition);
    std::cout << "\n";
  }
  const net::GoalStatus answer = a.stop ? commander.stop() : commander.move(goal, a.duration);
  const dynamics::Model* m = model ? &*model : nullptr;
  if (answer.verdict != net::GoalVerdict::kAccepted) {
    std::cerr << "splitloop move: robot " << a.robot << ": " << commander.explain(answer, goal, m)
              << "\n";
    return 1;
  }
  std::cout << "robot " << a.robot << ": " << (a.stop ? "stop " : "goal ")
            << commander.explain(answer) << std::endl;
  if (a.no_wait) return 0;
  // done within the tolerance: --tolerance for every joint [rad or m], or by
  // default 0.01 rad and 1 mm
  Vec tolerance(n);
  for (int i = 0; i < n; ++i)
    tolerance[i] = a.tolerance > 0 ? a.tolerance
                   : types[static_cast<std::size_t>(i)] == dynamics::JointType::kPrismatic ? 0.001
                                                                                           : 0.01;
  const auto error_text = [&](const Vec& q, const Vec& target, int joint) {
    const auto k = static_cast<std::size_t>(joint - 1);
    return cat("max |q - goal| ",
               dynamics::format_value(std::abs(q[joint - 1] - target[joint - 1]), types[k],
                                      dynamics::Dim::kPosition, 3),
               " (joint ", joint, ", tolerance ",
               dynamics::format_value(tolerance[joint - 1], types[k], dynamics::Dim::kPosition, 3),
               ")");
  };
  // a stop ends where the reference comes to rest
  const TimeNs start = rt::now(), until = start + from_seconds(a.timeout);
  TimeNs next_print = start;
  net::GoalStatus s = answer;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    s = commander.query();
    if (s.verdict != net::GoalVerdict::kAccepted) {
      std::cerr << "splitloop move: robot " << a.robot << ": " << commander.explain(s, goal, m)
                << "\n";
      return 1;
    }
    const Vec& target = a.stop ? s.q_ref : goal;
    const auto [share, joint] = worst(s.q, target, tolerance);
    const bool moving = (s.state & net::kGoalStateMoving) != 0;
    const double elapsed = to_seconds(rt::now() - start);
    if (s.state & net::kGoalStateSafe) {
      std::cerr << "splitloop move: robot " << a.robot << " entered its safe state after "
                << elapsed << " s (docs/safety.md); the goal stays and is resumed from there\n";
      return 1;
    }
    if (!moving && share <= 1.0) {
      std::cout << "robot " << a.robot << ": there after " << elapsed << " s, "
                << error_text(s.q, target, joint) << std::endl;
      return 0;
    }
    if (rt::now() >= until) {
      std::cerr << "splitloop move: robot " << a.robot << ": timed out after " << a.timeout
                << " s: " << error_text(s.q, target, joint)
                << (moving ? ", the motion still running" : "") << "\n";
      return 1;
    }
    if (rt::now() >= next_print) {
      std::cout << "  t = " << elapsed << " s: ";
      if (moving)
        std::cout << "moving, " << s.remaining_s << " s left";
      else
        std::cout << "at rest";
      std::cout << ", " << error_text(s.q, target, joint) << std::endl;
      next_print += 500 * kNsPerMs;
    }
  }
}

}  // namespace splitloop::app
