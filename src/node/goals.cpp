#include "splitloop/node/goals.hpp"

namespace splitloop::node {

namespace {

net::GoalVerdict check(const dynamics::Model& model, bool safe, const net::Goal& g,
                       std::uint32_t& detail) noexcept {
  if (g.kind == net::GoalKind::kQuery) return net::GoalVerdict::kAccepted;
  if (safe) return net::GoalVerdict::kSafe;
  if (g.kind == net::GoalKind::kStop) return net::GoalVerdict::kAccepted;
  if (!(g.min_duration_s >= 0.0 && g.min_duration_s <= 1e6)) return net::GoalVerdict::kBadDuration;
  for (int i = 0; i < model.nv(); ++i) {
    const dynamics::JointLimits& l = model.joint(i).limits;
    if (!(g.q[i] >= l.lower && g.q[i] <= l.upper)) {
      detail = static_cast<std::uint32_t>(i + 1);
      return net::GoalVerdict::kOutsideLimits;
    }
  }
  return net::GoalVerdict::kAccepted;
}

}  // namespace

void apply_goal(control::Tracker* tracker, const dynamics::Model& model, bool safe, TimeNs t,
                const net::Goal& g, net::GoalStatus& out) noexcept {
  out.verdict = net::GoalVerdict::kAccepted;
  out.detail = 0;
  out.duration_s = 0.0;
  if (!tracker) {
    out.verdict = net::GoalVerdict::kUnknownRobot;
    return;
  }
  const int n = model.nv();
  if (g.q.size() != n) {
    out.verdict = net::GoalVerdict::kJoints;
    out.detail = static_cast<std::uint32_t>(n);
    return;
  }
  out.verdict = check(model, safe, g, out.detail);
  // an answered query says which joints are prismatic (bit i: joint i + 1),
  // so that a commander reads each joint's value in its own unit
  if (out.verdict == net::GoalVerdict::kAccepted && g.kind == net::GoalKind::kQuery)
    for (int i = 0; i < n; ++i)
      if (model.joint(i).type == dynamics::JointType::kPrismatic) out.detail |= 1u << i;
  if (out.verdict == net::GoalVerdict::kAccepted && g.kind == net::GoalKind::kStream) {
    Vec lower(n), upper(n);
    for (int i = 0; i < n; ++i) {
      lower[i] = model.joint(i).limits.lower;
      upper[i] = model.joint(i).limits.upper;
    }
    switch (tracker->stream(t, g.q, g.sent, g.age, lower, upper)) {
      case control::Tracker::StreamResult::kFollowed:
        break;
      case control::Tracker::StreamResult::kOld:
        out.verdict = net::GoalVerdict::kStale;
        break;
      case control::Tracker::StreamResult::kPassesLimits:
        out.verdict = net::GoalVerdict::kPassesLimits;
        break;
      case control::Tracker::StreamResult::kRefused:
        out.verdict = net::GoalVerdict::kNoSolution;
        break;
    }
  }
  if (out.verdict == net::GoalVerdict::kAccepted &&
      (g.kind == net::GoalKind::kMove || g.kind == net::GoalKind::kStop)) {
    const motion::Status s = g.kind == net::GoalKind::kStop
                                 ? tracker->plan_stop(t)
                                 : tracker->plan_move(t, g.q, g.min_duration_s);
    if (s != motion::Status::kOk) out.verdict = net::GoalVerdict::kNoSolution;
    // a move that would pass a position limit on its way (the arm moving fast
    // towards it, the goal close to it) is refused; a stop never is: it is
    // the shortest way to rest there is
    if (s == motion::Status::kOk && g.kind == net::GoalKind::kMove)
      for (int i = 0; i < n; ++i) {
        double lo = 0.0, hi = 0.0;
        tracker->planned().joint(i).position_range(lo, hi);
        const dynamics::JointLimits& l = model.joint(i).limits;
        if (lo < l.lower || hi > l.upper) {
          out.verdict = net::GoalVerdict::kPassesLimits;
          out.detail = static_cast<std::uint32_t>(i + 1);
          break;
        }
      }
    if (out.verdict == net::GoalVerdict::kAccepted) {
      tracker->take_planned(t);
      out.duration_s = tracker->goal_duration();
    }
  }
  const double remaining = tracker->goal_remaining(t);
  out.remaining_s = remaining;
  out.state = static_cast<std::uint8_t>(
      (safe ? net::kGoalStateSafe : 0) |
      (remaining > 0.0 || tracker->streaming() ? net::kGoalStateMoving : 0) |
      (tracker->commanded() ? net::kGoalStateCommanded : 0));
  out.q_ref = tracker->reference().q;
}

net::GoalVerdict apply_path(control::Tracker* tracker, const dynamics::Model& model, bool safe,
                            TimeNs t, const motion::TimedPath& path, TimeNs start) noexcept {
  if (!tracker) return net::GoalVerdict::kUnknownRobot;
  const int n = model.nv();
  if (path.joints() != n || path.size() == 0) return net::GoalVerdict::kJoints;
  if (safe) return net::GoalVerdict::kSafe;
  Vec lower(n), upper(n);
  for (int i = 0; i < n; ++i) {
    lower[i] = model.joint(i).limits.lower;
    upper[i] = model.joint(i).limits.upper;
  }
  for (int k = 0; k < path.size(); ++k)
    for (int i = 0; i < n; ++i) {
      const double q = path.point(k).q[static_cast<std::size_t>(i)];
      if (!(q >= lower[i] && q <= upper[i])) return net::GoalVerdict::kOutsideLimits;
    }
  switch (tracker->follow(t, path, start, lower, upper)) {
    case control::Tracker::PathResult::kFollowed:
      return net::GoalVerdict::kAccepted;
    case control::Tracker::PathResult::kPassesLimits:
      return net::GoalVerdict::kPassesLimits;
    case control::Tracker::PathResult::kRefused:
      break;
  }
  return net::GoalVerdict::kNoSolution;
}

}  // namespace splitloop::node
