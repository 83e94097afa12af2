// The command port end to end on any sequence of datagrams: link::GoalServer
// decides, node::apply_goal checks, the law's Tracker plans, and the
// reference is sampled between datagrams. Records: [how: 1 byte][length:
// 1 byte][bytes]; `how` bit 0 re-tags with robot 1's goal key (so the fuzzer
// reaches the payload, freshness and the tracker), bit 1 puts the current
// time in the send time, bits 2-4 advance the clock (0..7 x 100 ms), bit 5
// puts the robot in its safe state. Nothing may crash, every datagram is
// counted once, and the reference stays finite and within the URDF's
// position limits and the goal limits' velocity.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "fuzz_support.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/link/goal_server.hpp"
#include "splitloop/node/goals.hpp"

namespace {

using namespace splitloop;

constexpr TimeNs kStart = 1'766'000'000 * kNsPerS;

struct World {
  dynamics::Model model{
      dynamics::load_urdf_spec(SPLITLOOP_SOURCE_DIR "/config/robots/smart3s2_planar.urdf")};
  net::MacKey key = [] {
    net::crypto_init();
    net::MacKey k;
    k.bytes.fill(0x42);
    k.present = true;
    return k;
  }();
  net::MacKey goal_key = net::goal_key(key, 1);
  motion::Limits limits{Vec3(1, 1.5, 2), Vec3(5, 6, 7), Vec3(50, 60, 70)};
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const World w;
  control::Tracker tracker;
  control::LawSpec law;
  law.sosm.w_max = Vec3(230, 1330, 10220);
  control::ReferenceSpec ref;
  ref.type = control::ReferenceType::kStep;
  ref.base = Vec::Zero(3);
  ref.amplitude = Vec::Zero(3);
  tracker.configure(ref, law, 3, 1e-3, w.limits, w.limits);
  link::GoalServer server(w.key, 2 * kNsPerS, kStart);
  TimeNs now = kStart + kNsPerS;
  net::Header h;
  net::Goal goal;
  net::GoalStatus status;
  std::array<std::uint8_t, net::kMaxDatagram> out{};
  std::uint64_t datagrams = 0;
  Vec q = Vec::Zero(3), v = Vec::Zero(3), y = Vec::Zero(3);
  for (std::size_t at = 0; at + 2 <= size;) {
    const std::uint8_t how = data[at];
    const std::size_t len = std::min<std::size_t>(data[at + 1], size - at - 2);
    std::vector<std::uint8_t> d(data + at + 2, data + at + 2 + len);
    at += 2 + len;
    now += ((how >> 2) & 7) * 100 * kNsPerMs;
    if ((how & 2) && d.size() >= net::kHeaderSize) {
      for (int i = 0; i < 8; ++i)
        d[28 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(now >> (8 * i));
    }
    if ((how & 1) && d.size() >= net::kHeaderSize + net::kTagSize) {
      std::array<std::uint8_t, net::kTagSize> tag;
      net::mac(w.goal_key, {d.data(), d.size() - net::kTagSize}, tag);
      std::memcpy(d.data() + d.size() - net::kTagSize, tag.data(), tag.size());
    }
    ++datagrams;
    const link::GoalServer::Verdict verdict = server.on_datagram(d, now, h, goal, status);
    const TimeNs t = now - kStart;
    if (verdict == link::GoalServer::Verdict::kGoal) {
      if (!goal.q.allFinite() || !std::isfinite(goal.min_duration_s)) std::abort();
      if (h.robot_id == 1)
        node::apply_goal(&tracker, w.model, (how & 32) != 0, t, goal, status);
      else
        status.verdict = net::GoalVerdict::kUnknownRobot;
    }
    if (verdict != link::GoalServer::Verdict::kDrop) (void)server.answer(h, status, now, out);
    // the law follows: the reference must stay sane whatever was accepted
    (void)tracker.update(t, q, v, y);
    {
      const control::ReferenceSample& r = tracker.reference();
      if (!r.q.allFinite() || !r.v.allFinite() || !r.a.allFinite()) std::abort();
      for (int i = 0; i < 3; ++i) {
        const dynamics::JointLimits& l = w.model.joint(i).limits;
        if (r.q[i] < l.lower - 1e-9 || r.q[i] > l.upper + 1e-9) std::abort();
        // (preempting a motion that cruises at the limit, rounding leaves
        // a few 1e-9 relative: nothing a drive could see)
        if (std::abs(r.v[i]) > w.limits.velocity[i] * (1 + 1e-7)) std::abort();
      }
    }
  }
  const link::GoalCounters& c = server.counters();
  if (c.received.total() + c.stale + c.busy != datagrams) std::abort();
  return 0;
}
