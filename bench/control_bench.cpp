// One controller update, splitloop beside MuJoCo computing the same model
// terms from the same state, for both robots. Every iteration takes the next
// of 1024 random states.
//
//   h_block/<model>        n^(q, q'): splitloop HBlock::update (bias + friction)
//                          vs MuJoCo kinematics + comPos + comVel + mj_rne(0) + mj_passive
//   lw_block/<model>       reference + SOSM + B^(q) y + n^ received: LwBlock::update
//                          vs MuJoCo kinematics + comPos + mj_crb + mj_mulM (B y alone)
//   central_step/<model>   reference + SOSM + B^ y + n^: InverseDynamicsController::update
//                          vs MuJoCo kinematics + comPos + comVel + mj_rne(1) + mj_passive
//   model_guard/<model>    the RC's model guard for one period: record the sample sent, judge
//                          the held n^ by the arm's distance from its sample (a new term every
//                          10 periods, looked up in the ring) vs computing n^ afresh with
//                          MuJoCo (kinematics + comPos + comVel + mj_rne(0) + mj_passive):
//                          what an RC would do to judge the held term without the bound
// MuJoCo rows do no control law: they are the model computations only.

#include <array>

#include <mujoco/mujoco.h>

#include "splitloop/control/controller.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/mujoco/oracle.hpp"
#include "splitloop/node/model_guard.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "support/bench_main.hpp"

namespace splitloop::bench {
namespace {

constexpr int kStates = 1024;

struct Fixture {
  dynamics::Model model;
  mujoco::Oracle mj;
  control::ControllerConfig config;
  std::vector<Vec> q, v, y;

  explicit Fixture(const std::string& file)
      : model(dynamics::load_urdf(std::string(SPLITLOOP_SOURCE_DIR) + "/config/robots/" + file)),
        mj(std::string(SPLITLOOP_SOURCE_DIR) + "/config/robots/" + file) {
    const int n = model.nv();
    config.identified = &model;
    config.reference = control::paper_reference(control::ReferenceType::kSin, n);
    config.law.sosm.w_max = n == 3 ? Vec(Vec3(230, 1330, 10220)) : Vec(Vec::Constant(n, 500.0));
    Rng rng(5);
    for (int k = 0; k < kStates; ++k) {
      Vec a(n), b(n), c(n);
      for (int i = 0; i < n; ++i) {
        a[i] = rng.uniform(-1.5, 1.5);
        b[i] = rng.uniform(-1, 1);
        c[i] = rng.uniform(-5, 5);
      }
      q.push_back(a);
      v.push_back(b);
      y.push_back(c);
    }
  }
  void mj_state(std::size_t k) {
    for (int i = 0; i < model.nv(); ++i) {
      mj.data()->qpos[i] = q[k][i];
      mj.data()->qvel[i] = v[k][i];
      mj.data()->qacc[i] = y[k][i];
    }
  }
};

Fixture& fixture(const std::string& name) {
  static Fixture smart3("smart3s2_planar.urdf");
  static Fixture panda("panda.urdf");
  return name == "smart3s2" ? smart3 : panda;
}

void h_block_splitloop(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  control::HBlock h;
  h.configure(f.config);
  control::ControllerOutput out;
  std::size_t k = 0;
  for (auto _ : st) {
    const std::size_t i = k++ % kStates;
    benchmark::DoNotOptimize(h.update({0, f.q[i], f.v[i], nullptr}, out));
  }
}
/// MuJoCo's share of an H block or a central step from a new state: the
/// kinematics it needs, mj_rne (with or without the acceleration term) and
/// the passive (friction) forces.
void mujoco_rne_terms(Fixture& f, int with_acceleration, mjtNum* out) {
  mj_kinematics(f.mj.model(), f.mj.data());
  mj_comPos(f.mj.model(), f.mj.data());
  mj_comVel(f.mj.model(), f.mj.data());
  mj_rne(f.mj.model(), f.mj.data(), with_acceleration, out);
  mj_passive(f.mj.model(), f.mj.data());
}

void h_block_mujoco(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  std::array<mjtNum, kMaxJoints> out{};
  std::size_t k = 0;
  for (auto _ : st) {
    f.mj_state(k++ % kStates);
    mujoco_rne_terms(f, 0, out.data());
    benchmark::DoNotOptimize(out.data());
  }
}

void lw_block_splitloop(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  control::LwBlock lw;
  lw.configure(f.config);
  control::ControllerOutput out;
  const Vec n_hat = Vec::Constant(f.model.nv(), 3.0);
  std::size_t k = 0;
  for (auto _ : st) {
    const std::size_t i = k % kStates;
    benchmark::DoNotOptimize(
        lw.update({static_cast<TimeNs>(k++) * kNsPerMs, f.q[i], f.v[i], &n_hat}, out));
  }
}
void lw_block_mujoco(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  std::array<mjtNum, kMaxJoints> out{};
  std::size_t k = 0;
  for (auto _ : st) {
    const std::size_t i = k++ % kStates;
    f.mj_state(i);
    mj_kinematics(f.mj.model(), f.mj.data());
    mj_comPos(f.mj.model(), f.mj.data());
    mj_crb(f.mj.model(), f.mj.data());
    mj_mulM(f.mj.model(), f.mj.data(), out.data(), f.y[i].data());
    benchmark::DoNotOptimize(out.data());
  }
}

void central_step_splitloop(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  control::InverseDynamicsController c;
  c.configure(f.config);
  control::ControllerOutput out;
  std::size_t k = 0;
  for (auto _ : st) {
    const std::size_t i = k % kStates;
    benchmark::DoNotOptimize(
        c.update({static_cast<TimeNs>(k++) * kNsPerMs, f.q[i], f.v[i], nullptr}, out));
  }
}
void central_step_mujoco(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  std::array<mjtNum, kMaxJoints> out{};
  std::size_t k = 0;
  for (auto _ : st) {
    f.mj_state(k++ % kStates);
    mujoco_rne_terms(f, 1, out.data());
    benchmark::DoNotOptimize(out.data());
  }
}

void model_guard_splitloop(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  const int n = f.model.nv();
  control::HeldTermBound b;
  b.k_q = Mat::Constant(n, n, 2.0);
  b.k_v = Mat::Constant(n, n, 0.5);
  b.rate = Vec::Constant(n, 1.0);
  b.load = Mat::Identity(n, n);
  b.budget = Vec::Constant(n, 1e9);  // never tripped: the whole check every period
  node::ModelGuard guard(b, 1000 * kNsPerMs, kNsPerMs);
  std::size_t k = 0;
  TimeNs held = 0;
  for (auto _ : st) {
    const std::size_t i = k % kStates;
    const TimeNs t = static_cast<TimeNs>(k++) * kNsPerMs;
    guard.record(t, f.q[i], f.v[i]);
    if (k % 10 == 0) held = t - 30 * kNsPerMs;  // a new command, answering a sample 30 ms old
    benchmark::DoNotOptimize(guard.check(held, f.q[i], f.v[i]));
  }
}
// the same as h_block's peer: n^ afresh, the RC's other way to judge a held term
void model_guard_mujoco(benchmark::State& st, const std::string& m) { h_block_mujoco(st, m); }

SPLITLOOP_MUJOCO_PAIR(h_block);
SPLITLOOP_MUJOCO_PAIR(lw_block);
SPLITLOOP_MUJOCO_PAIR(central_step);
SPLITLOOP_MUJOCO_PAIR(model_guard);

}  // namespace
}  // namespace splitloop::bench

int main(int argc, char** argv) { return splitloop::bench::run_benchmarks(argc, argv, "mujoco"); }
