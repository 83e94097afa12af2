// The command port's rules (link/goal_server.hpp; docs/wire-protocol.md,
// "Goals"), on real datagrams: what is taken, what is answered and what is
// refused silently, each counted once; freshness, the replay window per
// commander, the commander table's limit and its reuse.

#include "splitloop/link/goal_server.hpp"

#include <limits>
#include "support/test_support.hpp"

namespace splitloop::link {
namespace {

constexpr TimeNs kStart = 1'766'000'000 * kNsPerS;  // the node started (CLOCK_REALTIME)
constexpr TimeNs kFresh = 2 * kNsPerS;

net::MacKey commander_key(std::uint8_t fill) {
  net::MacKey k;
  k.bytes.fill(fill);
  k.present = true;
  return k;
}

struct Port : ::testing::Test {
  void SetUp() override { net::crypto_init(); }
  GoalServer server{commander_key(7), kFresh, kStart};
  std::array<std::uint8_t, net::kMaxDatagram> buf{}, out{};
  net::Header h;
  net::Goal goal;
  net::GoalStatus status;

  std::span<const std::uint8_t> datagram(std::uint64_t commander, std::uint64_t seq, TimeNs sent,
                                         std::uint8_t key_fill = 7, std::uint32_t robot = 3,
                                         net::GoalKind kind = net::GoalKind::kMove) {
    net::Header g;
    g.type = net::MsgType::kGoal;
    g.joints = 3;
    g.robot_id = robot;
    g.session = commander;
    g.seq = seq;
    g.send_time = sent;
    const std::size_t n = net::encode_goal(g, {kind, 0.5, Vec3(0.1, 0.2, 0.3)},
                                           net::goal_key(commander_key(key_fill), robot), buf);
    return {buf.data(), n};
  }
  GoalServer::Verdict take(std::span<const std::uint8_t> d, TimeNs now) {
    return server.on_datagram(d, now, h, goal, status);
  }
  /// Every datagram in exactly one counter.
  std::uint64_t counted() const {
    const GoalCounters& c = server.counters();
    return c.received.total() + c.stale + c.busy;
  }
};

TEST_F(Port, AGoalThatPassesEveryCheckIsTheNodesAndItsAnswerVerifies) {
  const TimeNs now = kStart + kNsPerS;
  ASSERT_EQ(take(datagram(42, 1, now - kNsPerMs), now), GoalServer::Verdict::kGoal);
  EXPECT_EQ(goal.kind, net::GoalKind::kMove);
  EXPECT_DOUBLE_EQ(goal.min_duration_s, 0.5);
  EXPECT_EQ(h.robot_id, 3u);
  status.q = status.q_ref = Vec3(1, 2, 3);
  const std::size_t n = server.answer(h, status, now, out);
  ASSERT_GT(n, 0u);
  net::Header a;
  ASSERT_EQ(net::decode_header({out.data(), n}, a), net::WireError::kNone);
  EXPECT_EQ(a.type, net::MsgType::kGoalStatus);
  EXPECT_EQ(a.session, 42u);
  EXPECT_EQ(a.seq, 1u);
  EXPECT_EQ(net::verify({out.data(), n}, a, net::goal_key(commander_key(7), 3)),
            net::WireError::kNone);
  EXPECT_EQ(net::verify({out.data(), n}, a, net::goal_key(commander_key(7), 4)),
            net::WireError::kUnauthenticated);
  EXPECT_EQ(server.counters().goals, 1u);
  EXPECT_EQ(counted(), 1u);
}

TEST_F(Port, AnotherKeyARobotsOtherKeyOrNoTagIsRefusedSilently) {
  const TimeNs now = kStart + kNsPerS;
  EXPECT_EQ(take(datagram(42, 1, now, 8), now), GoalServer::Verdict::kDrop);
  // the key of robot 3 on a datagram for robot 4
  auto d = datagram(42, 2, now);
  std::vector<std::uint8_t> other(d.begin(), d.end());
  other[8] = 4;
  EXPECT_EQ(take(other, now), GoalServer::Verdict::kDrop);
  net::Header g;
  g.type = net::MsgType::kGoal;
  g.joints = 3;
  g.robot_id = 3;
  g.session = 42;
  g.seq = 3;
  g.send_time = now;
  const std::size_t n = net::encode_goal(g, {net::GoalKind::kStop, 0.0, Vec::Zero(3)}, {}, buf);
  EXPECT_EQ(take({buf.data(), n}, now), GoalServer::Verdict::kDrop);
  EXPECT_EQ(server.counters()
                .received.refused[static_cast<std::size_t>(net::WireError::kUnauthenticated)],
            3u);
  EXPECT_EQ(server.counters().goals, 0u);
  EXPECT_EQ(counted(), 3u);
}

TEST_F(Port, AReplayedOrTooOldNumberIsRefusedSilentlyANewOneIsTaken) {
  const TimeNs now = kStart + kNsPerS;
  const auto first = datagram(42, 100, now);
  const std::vector<std::uint8_t> copy(first.begin(), first.end());
  ASSERT_EQ(take(copy, now), GoalServer::Verdict::kGoal);
  EXPECT_EQ(take(copy, now + kNsPerMs), GoalServer::Verdict::kDrop);  // the same bytes again
  EXPECT_EQ(server.counters().received.replayed, 1u);
  EXPECT_EQ(take(datagram(42, 30, now), now), GoalServer::Verdict::kDrop);  // 70 below: too old
  EXPECT_EQ(server.counters().received.too_old, 1u);
  EXPECT_EQ(take(datagram(42, 99, now), now), GoalServer::Verdict::kGoal);  // late, unseen
  EXPECT_EQ(take(datagram(42, 101, now), now), GoalServer::Verdict::kGoal);
  // another commander's numbers are its own
  EXPECT_EQ(take(datagram(43, 100, now), now), GoalServer::Verdict::kGoal);
  EXPECT_EQ(counted(), 6u);
}

TEST_F(Port, AGoalOutsideTheFreshnessWindowOrFromBeforeTheStartIsAnsweredStale) {
  const TimeNs now = kStart + 10 * kNsPerS;
  for (const TimeNs sent : {now - kFresh - kNsPerMs, now + kFresh + kNsPerMs, kStart - kNsPerMs}) {
    ASSERT_EQ(take(datagram(42, 1, sent), sent < kStart ? kStart : now),
              GoalServer::Verdict::kAnswer);
    EXPECT_EQ(status.verdict, net::GoalVerdict::kStale);
    EXPECT_EQ(status.q.size(), 3);
    EXPECT_GT(server.answer(h, status, now, out), 0u);
  }
  EXPECT_EQ(status.detail, 1u);  // |skew| in ms: the start case
  // send times at the ends of the range: stale, their skew saturated (found by goals_fuzz:
  // the difference overflowed)
  for (const TimeNs sent :
       {std::numeric_limits<TimeNs>::max(), std::numeric_limits<TimeNs>::min()}) {
    ASSERT_EQ(take(datagram(42, 1, sent), now), GoalServer::Verdict::kAnswer);
    EXPECT_EQ(status.verdict, net::GoalVerdict::kStale);
    EXPECT_EQ(status.detail, 0xFFFFFFFFu);
  }
  EXPECT_EQ(server.counters().stale, 5u);
  // a stale goal does not use up its number: sent again, fresh, it is taken
  EXPECT_EQ(take(datagram(42, 1, now), now), GoalServer::Verdict::kGoal);
  EXPECT_EQ(counted(), 6u);
}

TEST_F(Port, WithEveryCommanderSlotInUseANewOneIsBusyUntilOneHasBeenQuiet) {
  TimeNs now = kStart + kNsPerS;
  for (int c = 1; c <= GoalServer::kCommanders; ++c)
    ASSERT_EQ(take(datagram(static_cast<std::uint64_t>(c), 1, now), now),
              GoalServer::Verdict::kGoal);
  ASSERT_EQ(take(datagram(999, 1, now), now), GoalServer::Verdict::kAnswer);
  EXPECT_EQ(status.verdict, net::GoalVerdict::kBusy);
  EXPECT_EQ(status.detail, static_cast<std::uint32_t>(GoalServer::kCommanders));
  // commanders 2.. keep talking; commander 1 goes quiet for twice the window
  now += 2 * kFresh + kNsPerMs;
  for (int c = 2; c <= GoalServer::kCommanders; ++c)
    ASSERT_EQ(take(datagram(static_cast<std::uint64_t>(c), 2, now), now),
              GoalServer::Verdict::kGoal);
  now += kNsPerMs;
  EXPECT_EQ(take(datagram(999, 2, now), now), GoalServer::Verdict::kGoal);
  // commander 1's old goal cannot come back: it is stale now
  ASSERT_EQ(take(datagram(1, 1, kStart + kNsPerS), now), GoalServer::Verdict::kAnswer);
  EXPECT_EQ(status.verdict, net::GoalVerdict::kStale);
}

TEST_F(Port, MalformedDatagramsAndOtherTypesAreCountedByReason) {
  const TimeNs now = kStart + kNsPerS;
  const auto d = datagram(42, 1, now);
  std::vector<std::uint8_t> bytes(d.begin(), d.end());
  EXPECT_EQ(take({bytes.data(), 10}, now), GoalServer::Verdict::kDrop);  // too short
  std::vector<std::uint8_t> magic = bytes;
  magic[0] ^= 1;
  EXPECT_EQ(take(magic, now), GoalServer::Verdict::kDrop);
  std::vector<std::uint8_t> longer = bytes;
  longer.push_back(0);
  EXPECT_EQ(take(longer, now), GoalServer::Verdict::kDrop);  // bad size
  net::Header sh;
  sh.type = net::MsgType::kSample;
  sh.joints = 3;
  sh.robot_id = 3;
  net::Sample smp;
  smp.q = smp.v = Vec::Zero(3);
  const std::size_t sn = net::encode_sample(sh, smp, {}, out);
  EXPECT_EQ(take({out.data(), sn}, now),
            GoalServer::Verdict::kDrop);  // a type the port never takes
  std::vector<std::uint8_t> huge(net::kMaxDatagram + 1, 0);
  EXPECT_EQ(take(huge, now), GoalServer::Verdict::kDrop);
  const ReceiveCounters& c = server.counters().received;
  EXPECT_EQ(c.refused[static_cast<std::size_t>(net::WireError::kTooShort)], 1u);
  EXPECT_EQ(c.refused[static_cast<std::size_t>(net::WireError::kBadMagic)], 1u);
  EXPECT_EQ(c.wrong_type, 1u);
  EXPECT_EQ(c.truncated, 1u);
  EXPECT_EQ(counted(), 5u);
  EXPECT_EQ(server.counters().goals, 0u);
}

}  // namespace
}  // namespace splitloop::link
