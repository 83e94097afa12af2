#pragma once
// A goal for the reference a node generates (docs/motion.md, "Goals at run
// time"): checked, then handed to the law's Tracker. Real time: noexcept,
// allocation-free.

#include "splitloop/control/controller.hpp"
#include "splitloop/dynamics/model.hpp"
#include "splitloop/motion/path.hpp"
#include "splitloop/net/messages.hpp"

namespace splitloop::node {

/// Applies `g` at time t to `tracker` (nullptr: this node does not generate
/// the robot's reference: kUnknownRobot) and fills out's verdict, detail,
/// duration, remaining time, state bits and q_ref (not q: the caller's
/// measurement). Refused: a goal of another joint count (kJoints), outside
/// the model's position limits (kOutsideLimits, detail = the joint from 1),
/// a minimum duration out of [0, 10^6] s (kBadDuration), while `safe`
/// (kSafe; a query is always answered), and a move whose motion would pass a
/// position limit on its way (kPassesLimits). A stream setpoint goes to
/// Tracker::stream (kStale when overtaken). A refused goal changes nothing.
void apply_goal(control::Tracker* tracker, const dynamics::Model& model, bool safe, TimeNs t,
                const net::Goal& g, net::GoalStatus& out) noexcept;

/// A timed path (a ROS 2 JointTrajectory, checked by motion::check_path
/// where it was built) for `tracker`, its t = 0 at `start` on the node's
/// clock: Tracker::follow. Refused: no tracker here (kUnknownRobot), another
/// joint count (kJoints), while `safe` (kSafe), a point outside the model's
/// position limits (kOutsideLimits), a first motion that would pass one
/// (kPassesLimits), or none found (kNoSolution). A refused path changes nothing.
net::GoalVerdict apply_path(control::Tracker* tracker, const dynamics::Model& model, bool safe,
                            TimeNs t, const motion::TimedPath& path, TimeNs start) noexcept;

}  // namespace splitloop::node
