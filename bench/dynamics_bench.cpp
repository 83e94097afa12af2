// Dynamics and plant stepping, splitloop beside MuJoCo 2.2.2 (Debian) on the
// same URDFs, in the same process.
//
// Every iteration starts from the next of 1024 random states (q, q', q'', u),
// so nothing is cached between calls: MuJoCo's rows include the kinematics
// they need (mj_kinematics, mj_comPos, mj_comVel), as splitloop's include
// its joint transforms. Extra row: mj_rne alone, kinematics already done.
// MuJoCo's constraints are disabled, so mj_forward is the unconstrained
// forward dynamics splitloop computes; plant_step is one 0.1 ms RK4 step in
// both (mj_step with mjINT_RK4, timestep 1e-4).

#include <array>
#include <string>

#include <mujoco/mujoco.h>

#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/mujoco/oracle.hpp"
#include "splitloop/plant/simulated_robot.hpp"
#include "support/bench_main.hpp"

namespace splitloop::bench {
namespace {

constexpr int kStates = 1024;

struct State {
  Vec q, v, a, u;
};

struct Fixture {
  std::string name;
  dynamics::Model model;
  std::vector<State> states;
  mujoco::Oracle mj;

  Fixture(std::string n, const std::string& file)
      : name(std::move(n)),
        model(dynamics::load_urdf(std::string(SPLITLOOP_SOURCE_DIR) + "/config/robots/" + file)),
        mj(std::string(SPLITLOOP_SOURCE_DIR) + "/config/robots/" + file) {
    Rng rng(42);
    const int nv = model.nv();
    for (int k = 0; k < kStates; ++k) {
      State s{Vec(nv), Vec(nv), Vec(nv), Vec(nv)};
      for (int i = 0; i < nv; ++i) {
        s.q[i] = rng.uniform(-2.0, 2.0);
        s.v[i] = rng.uniform(-1.0, 1.0);
        s.a[i] = rng.uniform(-5.0, 5.0);
        s.u[i] = rng.uniform(-10.0, 10.0);
      }
      states.push_back(s);
    }
  }

  void mj_load(const State& s, bool with_acc) {
    mjData* d = mj.data();
    const int nv = model.nv();
    for (int i = 0; i < nv; ++i) {
      d->qpos[i] = s.q[i];
      d->qvel[i] = s.v[i];
      if (with_acc) d->qacc[i] = s.a[i];
    }
  }
};

Fixture& fixture(const std::string& name) {
  static Fixture smart3("smart3s2", "smart3s2_planar.urdf");
  static Fixture panda("panda", "panda.urdf");
  return name == "smart3s2" ? smart3 : panda;
}

// ---- rnea: inverse dynamics with velocity and acceleration
void rnea_splitloop(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  dynamics::Data data(f.model);
  std::size_t k = 0;
  for (auto _ : st) {
    const State& s = f.states[k++ % kStates];
    benchmark::DoNotOptimize(dynamics::rnea(f.model, data, s.q, s.v, s.a).data());
  }
}
void rnea_mujoco(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  mjModel* mm = f.mj.model();
  mjData* d = f.mj.data();
  std::array<mjtNum, kMaxJoints> out{};
  std::size_t k = 0;
  for (auto _ : st) {
    f.mj_load(f.states[k++ % kStates], true);
    mj_kinematics(mm, d);
    mj_comPos(mm, d);
    mj_comVel(mm, d);
    mj_rne(mm, d, 1, out.data());
    benchmark::DoNotOptimize(out.data());
  }
}
void rnea_mujoco_rne_only(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  mjModel* mm = f.mj.model();
  mjData* d = f.mj.data();
  f.mj_load(f.states[0], true);
  mj_kinematics(mm, d);
  mj_comPos(mm, d);
  mj_comVel(mm, d);
  std::array<mjtNum, kMaxJoints> out{};
  std::size_t k = 0;
  for (auto _ : st) {
    const State& s = f.states[k++ % kStates];
    for (int i = 0; i < mm->nv; ++i) d->qacc[i] = s.a[i];
    mj_rne(mm, d, 1, out.data());
    benchmark::DoNotOptimize(out.data());
  }
}

// ---- mass_matrix: B(q)
void mass_matrix_splitloop(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  dynamics::Data data(f.model);
  std::size_t k = 0;
  for (auto _ : st) {
    const State& s = f.states[k++ % kStates];
    benchmark::DoNotOptimize(dynamics::crba(f.model, data, s.q).data());
  }
}
void mass_matrix_mujoco(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  mjModel* mm = f.mj.model();
  mjData* d = f.mj.data();
  std::size_t k = 0;
  for (auto _ : st) {
    f.mj_load(f.states[k++ % kStates], false);
    mj_kinematics(mm, d);
    mj_comPos(mm, d);
    mj_crb(mm, d);  // sparse qM; splitloop's row returns the dense matrix
    benchmark::DoNotOptimize(d->qM);
  }
}

// ---- bias: n(q, v) = C v + g
void bias_splitloop(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  dynamics::Data data(f.model);
  std::size_t k = 0;
  for (auto _ : st) {
    const State& s = f.states[k++ % kStates];
    benchmark::DoNotOptimize(dynamics::bias(f.model, data, s.q, s.v).data());
  }
}
void bias_mujoco(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  mjModel* mm = f.mj.model();
  mjData* d = f.mj.data();
  std::array<mjtNum, kMaxJoints> out{};
  std::size_t k = 0;
  for (auto _ : st) {
    f.mj_load(f.states[k++ % kStates], false);
    mj_kinematics(mm, d);
    mj_comPos(mm, d);
    mj_comVel(mm, d);
    mj_rne(mm, d, 0, out.data());
    benchmark::DoNotOptimize(out.data());
  }
}

// ---- forward_dynamics: q'' = B^-1 (u - n - friction)
void forward_dynamics_splitloop(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  dynamics::Data data(f.model);
  std::size_t k = 0;
  for (auto _ : st) {
    const State& s = f.states[k++ % kStates];
    benchmark::DoNotOptimize(dynamics::forward_dynamics(f.model, data, s.q, s.v, s.u));
    benchmark::DoNotOptimize(data.qdd.data());
  }
}
void forward_dynamics_mujoco(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  mjModel* mm = f.mj.model();
  mjData* d = f.mj.data();
  std::size_t k = 0;
  for (auto _ : st) {
    const State& s = f.states[k++ % kStates];
    f.mj_load(s, false);
    for (int i = 0; i < mm->nv; ++i) d->qfrc_applied[i] = s.u[i];
    mj_forward(mm, d);
    benchmark::DoNotOptimize(d->qacc);
  }
}

// ---- plant_step: one 0.1 ms RK4 step from a new state
void plant_step_splitloop(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  dynamics::ModelSpec spec = f.model.spec();
  for (auto& j : spec.joints) j.friction = {};  // MuJoCo's frictionloss is a constraint: off
  plant::PlantConfig cfg;
  cfg.integrator = plant::Integrator::kRk4;
  cfg.torque_limit = Vec::Constant(f.model.nv(), 1e9);
  plant::SimulatedRobot robot(dynamics::Model(spec), cfg, f.states[0].q, f.states[0].v);
  std::size_t k = 0;
  TimeNs t = 0;
  for (auto _ : st) {
    const State& s = f.states[k++ % kStates];
    benchmark::DoNotOptimize(robot.reset_state(s.q, s.v));
    benchmark::DoNotOptimize(robot.write(t, s.u));
    t += cfg.substep;
    robot.advance_to(t);
    benchmark::DoNotOptimize(robot.q().data());
  }
}
void plant_step_mujoco(benchmark::State& st, const std::string& m) {
  Fixture& f = fixture(m);
  mjModel* mm = f.mj.model();
  mjData* d = f.mj.data();
  const mjtNum saved_step = mm->opt.timestep;
  const int saved_integrator = mm->opt.integrator;
  mm->opt.timestep = 1e-4;
  mm->opt.integrator = mjINT_RK4;
  std::size_t k = 0;
  for (auto _ : st) {
    const State& s = f.states[k++ % kStates];
    f.mj_load(s, false);
    for (int i = 0; i < mm->nv; ++i) d->qfrc_applied[i] = s.u[i];
    mj_step(mm, d);
    benchmark::DoNotOptimize(d->qpos);
  }
  mm->opt.timestep = saved_step;
  mm->opt.integrator = saved_integrator;
}

SPLITLOOP_MUJOCO_PAIR(rnea);
SPLITLOOP_MUJOCO_PAIR(mass_matrix);
SPLITLOOP_MUJOCO_PAIR(bias);
SPLITLOOP_MUJOCO_PAIR(forward_dynamics);
SPLITLOOP_MUJOCO_PAIR(plant_step);
BENCHMARK_CAPTURE(rnea_mujoco_rne_only, smart3s2, std::string("smart3s2"))
    ->Name("rnea/smart3s2/mujoco_rne_only")
    ->Apply(add_statistics);
BENCHMARK_CAPTURE(rnea_mujoco_rne_only, panda, std::string("panda"))
    ->Name("rnea/panda/mujoco_rne_only")
    ->Apply(add_statistics);

}  // namespace
}  // namespace splitloop::bench

int main(int argc, char** argv) { return splitloop::bench::run_benchmarks(argc, argv, "mujoco"); }
