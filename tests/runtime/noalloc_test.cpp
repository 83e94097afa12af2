// Every real-time entry point allocates nothing after construction. A
// replaced global operator new counts allocations made while a counter is
// alive; the first test proves the counter itself sees allocations.

#include <memory>
#include <thread>
#include <vector>

#include "splitloop/control/controller.hpp"
#include "splitloop/control/velocity_estimator.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/link/commander.hpp"
#include "splitloop/net/auth.hpp"
#include "splitloop/net/channel.hpp"
#include "splitloop/net/udp.hpp"
#include "splitloop/net/wire.hpp"
#include "splitloop/node/nodes.hpp"
#include "splitloop/plant/simulated_robot.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/scenario/system.hpp"
#include "support/alloc_counter.hpp"
#include "support/test_support.hpp"

namespace splitloop {
namespace {

using test::AllocCounter;

TEST(AllocCounter, SeesAllocations) {
  AllocCounter c;
  auto p = std::make_unique<std::vector<int>>(100);
  EXPECT_GE(c.count(), 2u);
}

class NoAlloc : public ::testing::TestWithParam<const char*> {
 protected:
  dynamics::Model model = [] {
    dynamics::ModelSpec s = dynamics::load_urdf_spec(test::robot_path(GetParam()));
    for (auto& j : s.joints) j.friction.sign_smoothing = 0.05;
    return dynamics::Model(s);
  }();
  dynamics::Data data{model};
  int n = model.nv();
  Rng rng{test::test_seed()};
};

TEST_P(NoAlloc, DynamicsAlgorithms) {
  const Vec q = test::random_vec(rng, n, -1, 1), v = test::random_vec(rng, n, -1, 1),
            a = test::random_vec(rng, n, -1, 1);
  AllocCounter c;
  double sink = 0.0;
  int solved = 0;  // the solves succeeded (an early error allocates nothing)
  for (int k = 0; k < 10; ++k) {
    sink += dynamics::rnea(model, data, q, v, a)[0];
    sink += dynamics::bias(model, data, q, v)[0];
    sink += dynamics::gravity(model, data, q)[0];
    sink += dynamics::crba(model, data, q)(0, 0);
    sink += dynamics::friction_torque(model, data, v)[0];
    solved += ok(dynamics::forward_dynamics(model, data, q, v, a));
    solved += ok(dynamics::friction_implicit_step(model, data, q, v, a, 1e-4));
    sink += dynamics::friction_slope(model.joint(0).friction, v[0]);
    dynamics::forward_kinematics(model, data, q);
    sink += dynamics::kinetic_energy(model, data, q, v);
    sink += dynamics::potential_energy(model, data, q);
  }
  EXPECT_EQ(c.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_EQ(solved, 20);
}

TEST_P(NoAlloc, SimulatedRobotReadWriteAdvance) {
  for (const plant::Integrator integ :
       {plant::Integrator::kRk4, plant::Integrator::kSemiImplicitEuler,
        plant::Integrator::kImplicitFriction}) {
    plant::PlantConfig cfg;
    cfg.integrator = integ;
    cfg.quantisation = Vec::Constant(n, 1e-5);
    cfg.noise_std = Vec::Constant(n, 1e-6);
    cfg.actuator_time_constant = Vec::Constant(n, 1e-3);
    plant::SimulatedRobot robot(model, cfg, Vec::Zero(n), Vec::Zero(n));
    robot::JointMeasurement m;
    m.q = Vec::Zero(n);
    const Vec u = test::random_vec(rng, n, -1, 1);
    AllocCounter c;
    int failed = 0;
    for (TimeNs t = 0; t < 20 * kNsPerMs; t += kNsPerMs) {
      failed += !ok(robot.read(t, m));
      failed += !ok(robot.write(t + 50'000, u));
    }
    EXPECT_EQ(c.count(), 0u);
    EXPECT_EQ(failed, 0);
  }
}

TEST_P(NoAlloc, EveryLawAndBlockUpdate) {
  for (const auto type : {control::LawSpec::Type::kSosm, control::LawSpec::Type::kPd,
                          control::LawSpec::Type::kSmc, control::LawSpec::Type::kSuperTwisting}) {
    control::ControllerConfig cfg;
    cfg.identified = &model;
    cfg.reference = control::paper_reference(control::ReferenceType::kSpline, n);
    cfg.reference.smooth_s = 0.1;
    cfg.law.type = type;
    cfg.law.sosm.w_max = Vec::Constant(n, 100.0);
    cfg.law.pd = {Vec::Constant(n, 100.0), Vec::Constant(n, 20.0)};
    cfg.law.smc.k = Vec::Constant(n, 10.0);
    cfg.law.super_twisting.k1 = Vec::Constant(n, 5.0);
    cfg.law.super_twisting.k2 = Vec::Constant(n, 50.0);
    cfg.sign_smoothing = Vec::Constant(n, 0.01);
    control::InverseDynamicsController full;
    control::HBlock h;
    control::LwBlock lw;
    full.configure(cfg);
    h.configure(cfg);
    lw.configure(cfg);
    control::ControllerOutput out{Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
    const Vec v = test::random_vec(rng, n, -1, 1);
    // the calls did their work (an early error allocates nothing): each
    // full, H and LW update with n^ is ok, LW without one says so
    int ok_calls = 0, no_data = 0;
    AllocCounter c;
    for (int k = 0; k < 20; ++k) {
      const Vec q = test::random_vec(rng, n, -1, 1);
      const TimeNs t = k * kNsPerMs;
      ok_calls += ok(full.update({t, q, v, nullptr}, out));
      ok_calls += ok(h.update({t, q, v, nullptr}, out));
      ok_calls += ok(lw.update({t, q, v, &out.n_hat}, out));
      no_data += lw.update({t, q, v, nullptr}, out) == Status::kNoData;
    }
    EXPECT_EQ(c.count(), 0u) << control::to_string(type);
    EXPECT_EQ(ok_calls, 60) << control::to_string(type);
    EXPECT_EQ(no_data, 20) << control::to_string(type);
  }
}

TEST_P(NoAlloc, EstimatorsReferencesChannels) {
  control::VelocityEstimator fd({control::EstimatorType::kFilteredDifference, 100, {}, 1}, n, 1e-3);
  control::VelocityEstimator lev({control::EstimatorType::kLevant, 0, Vec::Constant(n, 10), 10}, n,
                                 1e-3);
  const control::Reference ref(control::paper_reference(control::ReferenceType::kSin, n));
  control::ReferenceSample rs{Vec::Zero(n), Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
  net::ChannelSpec spec;
  spec.t_max_ms = 10;
  spec.loss = 0.1;
  spec.burst.enabled = true;
  net::ChannelModel ch(spec, 1);
  // netem's model with a table and correlation, and traces in both indexings
  net::ChannelSpec netem;
  netem.netem = true;
  netem.delay_ms = 20;
  netem.jitter_ms = 5;
  netem.correlation = 0.3;
  netem.distribution = net::DelayDistribution::kParetoNormal;
  netem.table = net::load_delay_table(netem.distribution);
  net::ChannelModel netem_ch(netem, 1);
  net::ChannelSpec traced;
  traced.trace = net::parse_delay_trace("delay_ms\n3\nlost\n5\n", "t.csv");
  net::ChannelModel trace_ch(traced, 1);
  traced.trace = net::parse_delay_trace("t_s,delay_ms\n0,3\n0.01,lost\n0.02,5\n", "t.csv");
  net::ChannelModel timed_ch(traced, 1);
  net::Latest<net::Sample> slot;
  net::Sample sample{0, 0, Vec::Zero(n), Vec::Zero(n)};
  AllocCounter c;
  for (int k = 0; k < 50; ++k) {
    const Vec q = Vec::Constant(n, 0.01 * k);
    fd.update(q);
    lev.update(q);
    ref.sample(k * kNsPerMs, rs);
    (void)ch.next();
    (void)netem_ch.next(k * kNsPerMs);
    (void)trace_ch.next(k * kNsPerMs);
    (void)timed_ch.next(k * kNsPerMs);
    sample.seq = static_cast<std::uint64_t>(k % 7);
    slot.offer(sample);
  }
  EXPECT_EQ(c.count(), 0u);
}

TEST_P(NoAlloc, NodeTicksAndReceives) {
  struct Case {
    node::Placement p;
    node::Watchdog watchdog;
  };
  for (const Case& cs : {Case{node::Placement::kLocal, node::Watchdog::kAge},
                         Case{node::Placement::kCentral, node::Watchdog::kAge},
                         Case{node::Placement::kSplit, node::Watchdog::kAge},
                         Case{node::Placement::kSplit, node::Watchdog::kModel}}) {
    const node::Placement p = cs.p;
    SCOPED_TRACE(name_of(node::kWatchdogNames, cs.watchdog));
    control::ControllerConfig cfg;
    cfg.identified = &model;
    cfg.reference = control::paper_reference(control::ReferenceType::kSin, n);
    cfg.law.sosm.w_max = Vec::Constant(n, 100.0);
    node::SafetyConfig safety;
    safety.watchdog = cs.watchdog;
    if (cs.watchdog == node::Watchdog::kModel) {
      // a bound every period checks against (and passes: the ticks stay ok),
      // with a sample lookup for each new command
      control::HeldTermBound& b = safety.held_term;
      b.k_q = Mat::Constant(n, n, 1.0);
      b.k_v = Mat::Constant(n, n, 0.1);
      b.rate = Vec::Constant(n, 1.0);
      b.load = Mat::Identity(n, n);
      b.budget = Vec::Constant(n, 1e6);
    }
    node::RcNode rc({p, cfg, {}, safety});
    std::unique_ptr<node::McNode> mc;
    if (p != node::Placement::kLocal)
      mc = std::make_unique<node::McNode>(node::McNodeConfig{p, cfg});
    robot::JointMeasurement m{0, Vec::Zero(n)};
    node::RcTick rt;
    node::McTick mt;
    rt.u = Vec::Zero(n);
    // inside every joint's limits (q = 0 is beyond the Panda's fourth), so
    // that the law runs, not the guard's safe state
    Vec inside(n);
    for (int i = 0; i < n; ++i) {
      const auto& l = model.joint(i).limits;
      inside[i] = std::isfinite(l.lower) ? 0.5 * (l.lower + l.upper) : 0.0;
    }
    // statuses counted: the ticks did their work (only the first RC period
    // of a networked placement has no command yet)
    int rc_ok = 0, mc_ok = 0, taken = 0;
    AllocCounter c;
    for (int k = 0; k < 30; ++k) {
      m.t = k * kNsPerMs;
      m.q = inside + Vec::Constant(n, 0.001 * k);
      rc_ok += ok(rc.tick(m, rt));
      if (mc) {
        mc->receive(rt.sample);
        mc_ok += ok(mc->tick(m.t, mt));
        if (mt.send) taken += rc.receive(mt.command);
      }
    }
    EXPECT_EQ(c.count(), 0u) << node::to_string(p);
    EXPECT_EQ(rc_ok, p == node::Placement::kLocal ? 30 : 29) << node::to_string(p);
    EXPECT_EQ(mc_ok, mc ? 30 : 0) << node::to_string(p);
    EXPECT_EQ(taken, mc ? 30 : 0) << node::to_string(p);
  }
}

TEST(NoAllocNet, CodecMacReplayWindowAndBatches) {
  net::crypto_init();
  net::MacKey key;
  key.present = true;
  net::Header h;
  h.joints = 3;
  h.robot_id = 1;
  net::Sample s{1, 0, Vec3(1, 2, 3), Vec3(4, 5, 6)}, sd;
  net::Command c{net::CommandKind::kModelTerm, 1, 1, 0, Vec3(1, 2, 3)}, cd;
  std::array<std::uint8_t, net::kMaxDatagram> buf;
  net::ReplayWindow window;
  net::UdpSocket a = net::UdpSocket::bind("127.0.0.1:0"), b = net::UdpSocket::bind("[::1]:0");
  net::UdpSocket c4 = net::UdpSocket::bind("127.0.0.1:0");
  const net::Endpoint to = c4.local();
  net::RecvBatch rb;
  net::SendBatch sb;
  int decoded = 0;  // every decode and check passed: the work was done
  test::AllocCounter count;
  for (int k = 0; k < 100; ++k) {
    h.seq = static_cast<std::uint64_t>(k);
    std::size_t n = net::encode_sample(h, s, key, buf);
    net::Header d;
    decoded += net::decode_header({buf.data(), n}, d) == net::WireError::kNone;
    decoded += net::verify({buf.data(), n}, d, key) == net::WireError::kNone;
    decoded += net::decode_sample({buf.data(), n}, d, sd) == net::WireError::kNone;
    n = net::encode_command(h, c, key, buf);
    decoded += net::decode_header({buf.data(), n}, d) == net::WireError::kNone;
    decoded += net::decode_command({buf.data(), n}, d, cd) == net::WireError::kNone;
    window.check_and_mark(static_cast<std::uint64_t>(k % 70));
    a.send_to({buf.data(), n}, to);
    std::span<std::uint8_t> slot = sb.next();
    std::copy(buf.begin(), buf.begin() + static_cast<long>(n), slot.begin());
    sb.commit(n, to);
    a.send_batch(sb);
    c4.receive_batch(rb);
  }
  EXPECT_EQ(count.count(), 0u);
  EXPECT_EQ(decoded, 500);
  EXPECT_EQ(sd.q, s.q);
  EXPECT_EQ(cd.values, c.values);
  EXPECT_GT(rb.size(), 0);  // the datagrams did go through
}

INSTANTIATE_TEST_SUITE_P(ShippedRobots, NoAlloc,
                         ::testing::Values("smart3s2_planar.urdf", "panda.urdf"),
                         test::FileStemName{});

}  // namespace
}  // namespace splitloop
