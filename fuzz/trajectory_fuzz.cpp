// JointTrajectory messages as a ROS 2 sender may send them, any content:
// dds::to_path checks them (names matched, sizes, times, limits, every
// segment), node::apply_path hands what passes to the law's Tracker, and the
// reference is sampled between messages. Input: records of [clock step:
// 1 byte, 0..255 x 10 ms][joint-name picks: 1 byte, 2 bits per name, 0..3
// names][points: 1 byte, 0..15][flags: 1 byte: velocities, stamp][per
// point: time 2 bytes (1 ms steps, cumulative or not by bit 7 of the first),
// 3 x 2-byte positions, 3 x 1-byte velocities]. Nothing may crash, a refusal
// must say why, and the reference stays finite, within the URDF's position
// limits and the goal limits' velocity.
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "splitloop/dds/bridge.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/node/goals.hpp"

namespace {

using namespace splitloop;

struct World {
  dynamics::Model model{
      dynamics::load_urdf_spec(SPLITLOOP_SOURCE_DIR "/config/robots/smart3s2_planar.urdf")};
  motion::Limits limits{Vec3(1, 1.5, 2), Vec3(5, 6, 7), Vec3(50, 60, 70)};
  dds::RobotJoints robot = [this] {
    dds::RobotJoints j;
    j.robot_id = 1;
    j.lower = j.upper = Vec::Zero(3);
    for (int i = 0; i < 3; ++i) {
      j.names.push_back(model.joint(i).name);
      j.lower[i] = model.joint(i).limits.lower;
      j.upper[i] = model.joint(i).limits.upper;
    }
    j.limits = limits;
    return j;
  }();
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const World w;
  static const char* const kPool[4] = {"joint1", "joint2", "joint3", "elbow"};
  control::Tracker tracker;
  control::LawSpec law;
  law.sosm.w_max = Vec3(230, 1330, 10220);
  control::ReferenceSpec ref;
  ref.type = control::ReferenceType::kStep;
  ref.base = Vec::Zero(3);
  ref.amplitude = Vec::Zero(3);
  tracker.configure(ref, law, 3, 1e-3, w.limits, w.limits);
  static motion::TimedPath path;
  Vec q = Vec::Zero(3), v = Vec::Zero(3), y = Vec::Zero(3);
  TimeNs t = 0;
  std::size_t at = 0;
  const auto byte = [&]() -> std::uint8_t { return at < size ? data[at++] : 0; };
  while (at + 4 <= size) {
    const TimeNs step = byte() * 10 * kNsPerMs;
    const std::uint8_t picks = byte(), points = byte() & 15, flags = byte();
    dds::TrajectoryMessage m;
    for (int k = 0; k < 3 && (picks >> 6) != 0; ++k)
      m.joint_names.push_back(kPool[(picks >> (2 * k)) & 3]);
    if ((picks >> 6) == 0)
      for (const char* n : {"joint3", "joint1", "joint2"}) m.joint_names.push_back(n);
    double time = 0;
    for (int k = 0; k < points; ++k) {
      auto& p = m.points.emplace_back();
      const std::uint8_t hi = byte();
      const double dt = ((hi & 0x7f) * 256 + byte()) * 1e-3;
      time = (hi & 0x80) ? dt : time + dt;
      p.sec = static_cast<std::int32_t>(time);
      p.nanosec = static_cast<std::uint32_t>((time - p.sec) * 1e9);
      for (int i = 0; i < 3; ++i) {
        const int raw = byte() * 256 + byte();
        p.positions.push_back((raw - 32768) * 1e-4);  // +-3.3 rad
      }
      if (flags & 1)
        for (int i = 0; i < 3; ++i) p.velocities.push_back((byte() - 128) * 0.02);
    }
    if (flags & 2) m.stamp_sec = 1;
    TimeNs start_realtime = 0;
    const std::string why = dds::to_path(m, w.robot, path, start_realtime);
    if (why.empty()) {
      const net::GoalVerdict verdict = node::apply_path(&tracker, w.model, (flags & 4) != 0, t,
                                                        path, t - (flags & 8 ? kNsPerS / 2 : 0));
      if (verdict == net::GoalVerdict::kNoSolution && (flags & 4) == 0)
        std::abort();  // checked: must plan
    }
    // the law follows, between messages: the reference must stay sane
    for (TimeNs until = t + step; t <= until; t += 5 * kNsPerMs) {
      (void)tracker.update(t, q, v, y);
      const control::ReferenceSample& r = tracker.reference();
      if (!r.q.allFinite() || !r.v.allFinite() || !r.a.allFinite()) std::abort();
      for (int i = 0; i < 3; ++i) {
        const dynamics::JointLimits& l = w.model.joint(i).limits;
        if (r.q[i] < l.lower - 1e-9 || r.q[i] > l.upper + 1e-9) std::abort();
        if (std::abs(r.v[i]) > w.limits.velocity[i] * (1 + 1e-7)) std::abort();
      }
    }
  }
  return 0;
}
