#include "splitloop/link/commander.hpp"

#include <poll.h>

#include <array>
#include <cstdio>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/units.hpp"
#include "splitloop/rt/periodic.hpp"

namespace splitloop::link {

namespace {

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", s);
  return buf;
}

}  // namespace

Commander::Commander(CommanderConfig config)
    : config_(std::move(config)),
      socket_(net::UdpSocket::bind(config_.node.text().front() == '[' ? "[::]:0" : "0.0.0.0:0")) {
  net::crypto_init();
  if (!config_.key.present) throw Error("commander: no commander key");
  if (!config_.node.valid()) throw Error("commander: no node address");
  if (config_.attempts < 1 || config_.answer_timeout <= 0)
    throw Error(expected_found("commander attempts and answer timeout", "> 0 each",
                               cat(config_.attempts, " and ", config_.answer_timeout, " ns")));
  goal_key_ = net::goal_key(config_.key, config_.robot_id);
  do id_ = net::random_u64();
  while (id_ == 0);
}

net::GoalStatus Commander::request(net::GoalKind kind, const Vec& q, double min_duration) {
  const int n = static_cast<int>(q.size());
  if (n < 1 || n > kMaxJoints)
    throw Error(expected_found("goal joints", cat("1 to ", kMaxJoints), cat(n)));
  std::array<std::uint8_t, net::kMaxDatagram> out{}, in{};
  for (int attempt = 0; attempt < config_.attempts; ++attempt) {
    net::Header h;
    h.type = net::MsgType::kGoal;
    h.joints = static_cast<std::uint8_t>(n);
    h.robot_id = config_.robot_id;
    h.session = id_;
    h.seq = ++seq_;
    h.send_time = rt::realtime_now();
    net::Goal g{kind, min_duration, q};
    const std::size_t len = net::encode_goal(h, g, goal_key_, out);
    if (len == 0) throw Error("commander: the goal does not fit a datagram");
    (void)socket_.send_to({out.data(), len}, config_.node);
    const TimeNs until = rt::now() + config_.answer_timeout;
    for (TimeNs now = rt::now(); now < until; now = rt::now()) {
      pollfd pfd{socket_.fd(), POLLIN, 0};
      const int wait_ms = static_cast<int>((until - now) / kNsPerMs) + 1;
      if (::poll(&pfd, 1, wait_ms) <= 0) continue;
      net::Endpoint from;
      const long got = socket_.receive(in, from);
      if (got < 0) continue;
      const std::span<const std::uint8_t> d{in.data(), static_cast<std::size_t>(got)};
      net::Header a;
      net::GoalStatus s;
      if (net::decode_header(d, a) != net::WireError::kNone ||
          a.type != net::MsgType::kGoalStatus || a.robot_id != config_.robot_id ||
          a.session != id_ || a.seq != h.seq ||
          net::verify(d, a, goal_key_) != net::WireError::kNone ||
          net::decode_goal_status(d, a, s) != net::WireError::kNone) {
        ++ignored_;
        continue;
      }
      return s;
    }
  }
  throw Error(cat("no answer from the command port at ", config_.node.text(), " for robot ",
                  config_.robot_id, " after ", config_.attempts, " goals, ",
                  config_.answer_timeout / kNsPerMs,
                  " ms apart: is a node listening there (mc.yaml or rc.yaml `command.listen`), "
                  "and is this its commander key (`command.key`)?",
                  ignored_ > 0 ? cat(" (", ignored_, " answers did not verify)") : ""));
}

bool Commander::stream(const Vec& q, TimeNs sent) {
  std::array<std::uint8_t, net::kMaxDatagram> out{};
  net::Header h;
  h.type = net::MsgType::kGoal;
  h.joints = static_cast<std::uint8_t>(q.size());
  h.robot_id = config_.robot_id;
  h.session = id_;
  h.seq = ++seq_;
  h.send_time = sent;
  const std::size_t len = net::encode_goal(h, {net::GoalKind::kStream, 0.0, q}, goal_key_, out);
  return len > 0 && socket_.send_to({out.data(), len}, config_.node);
}

int Commander::joints() {
  if (joints_ > 0) return joints_;
  const net::GoalStatus s = request(net::GoalKind::kQuery, Vec::Zero(1), 0.0);
  if (s.verdict == net::GoalVerdict::kJoints)
    joints_ = static_cast<int>(s.detail);
  else if (s.verdict == net::GoalVerdict::kAccepted)
    joints_ = static_cast<int>(s.q.size());
  else
    throw Error(cat("robot ", config_.robot_id, ": ", explain(s)));
  return joints_;
}

std::vector<dynamics::JointType> Commander::joint_types() {
  if (!types_.empty()) return types_;
  const net::GoalStatus s = query();
  if (s.verdict != net::GoalVerdict::kAccepted)
    throw Error(cat("robot ", config_.robot_id, ": ", explain(s)));
  for (int i = 0; i < joints(); ++i)
    types_.push_back((s.detail >> i) & 1u ? dynamics::JointType::kPrismatic
                                          : dynamics::JointType::kRevolute);
  return types_;
}

net::GoalStatus Commander::move(const Vec& q, double min_duration) {
  return request(net::GoalKind::kMove, q, min_duration);
}

net::GoalStatus Commander::stop() {
  return request(net::GoalKind::kStop, Vec::Zero(joints()), 0.0);
}

net::GoalStatus Commander::query() {
  return request(net::GoalKind::kQuery, Vec::Zero(joints()), 0.0);
}

std::string Commander::explain(const net::GoalStatus& s, const Vec& goal,
                               const dynamics::Model* model) const {
  const std::uint32_t r = config_.robot_id;
  // the joint a refusal names: its name, the goal's value and its limits, as far as known
  const auto joint = [&](std::uint32_t j) {
    const int i = static_cast<int>(j) - 1;
    if (i < 0 || (goal.size() != 0 && i >= goal.size())) return cat("joint ", j);
    const dynamics::JointType type =
        model ? model->joint(i).type
              : (i < static_cast<int>(types_.size()) ? types_[static_cast<std::size_t>(i)]
                                                     : dynamics::JointType::kRevolute);
    std::string text = cat("joint ", j);
    if (model) text += cat(" ('", model->joint(i).name, "')");
    if (goal.size() != 0)
      text += cat(" at ", dynamics::format_value(goal[i], type, dynamics::Dim::kPosition, 6));
    if (model)
      text += cat(
          ", its limits ",
          dynamics::format_value(model->joint(i).limits.lower, type, dynamics::Dim::kPosition, 6),
          " to ",
          dynamics::format_value(model->joint(i).limits.upper, type, dynamics::Dim::kPosition, 6));
    return text;
  };
  switch (s.verdict) {
    case net::GoalVerdict::kAccepted:
      return cat("accepted, the motion takes ", seconds_text(s.duration_s));
    case net::GoalVerdict::kOutsideLimits:
      return cat("refused: the goal of ", joint(s.detail),
                 " is outside its position limits (the robot's URDF",
                 model ? "" : "; `splitloop move --urdf ROBOT.urdf` names them", ")");
    case net::GoalVerdict::kSafe:
      return cat("refused: robot ", r,
                 " is in its safe state (it resumes by itself once its "
                 "commands are fresh again; docs/safety.md)");
    case net::GoalVerdict::kUnknownRobot:
      return cat("refused: the node at ", config_.node.text(), " does not generate robot ", r,
                 "'s reference (split: send goals to its RC's command port; central: to its MC's)");
    case net::GoalVerdict::kJoints:
      return cat("refused: robot ", r, " has ", s.detail, " joints");
    case net::GoalVerdict::kStale:
      return cat("refused as stale: the node's clock and this machine's differ by ", s.detail,
                 " ms, more than its `command.freshness_s`, or the goal was sent before the node "
                 "started (synchronise the clocks, e.g. with NTP)");
    case net::GoalVerdict::kNotRunning:
      return cat("refused: robot ", r,
                 " is not running (its session has not begun, or its run ended)");
    case net::GoalVerdict::kNoSolution:
      return "refused: the motion generator found no motion to the goal";
    case net::GoalVerdict::kBadDuration:
      return "refused: the minimum duration must lie in [0, 10^6] s";
    case net::GoalVerdict::kPassesLimits:
      return cat("refused: on its way to the goal ", joint(s.detail),
                 " would pass its position limit (it moves too fast towards it to stop before); "
                 "send a stop, or a goal further from the limit");
    case net::GoalVerdict::kBusy:
      return cat("refused: the node already keeps ", s.detail,
                 " commanders; try again once one has been quiet for twice its freshness window");
  }
  return "?";
}

}  // namespace splitloop::link
