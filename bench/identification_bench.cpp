// The identification path's time budgets (docs/identification.md):
// identification from a 30 s log at 1 kHz in under 1 s, an excitation
// design in under 30 s; and how long `tune` takes (a design-time step, no
// budget). The logs are real closed-loop runs (the excitation
// on the true plant, in the co-simulation), made once before timing.
// No peer ships an identification of these arms, so the rows are budgets,
// not ratios.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/identification/excitation.hpp"
#include "splitloop/identification/identify.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/study/identification_io.hpp"
#include "splitloop/study/runner.hpp"
#include "splitloop/study/tuning_io.hpp"
#include "support/bench_main.hpp"

namespace splitloop::bench {
namespace {

struct Arm {
  std::string urdf, base;
};

Arm arm(const std::string& name) {
  const std::string root = SPLITLOOP_SOURCE_DIR;
  if (name == "smart3s2")
    return {root + "/config/robots/smart3s2_planar.urdf", root + "/config/experiments/table2.yaml"};
  return {root + "/config/robots/" + name + ".urdf",
          root + "/config/experiments/" + name + "_true_plant.yaml"};
}

/// A 30 s, 1 kHz log of the arm's excitation on its true plant.
const identification::MotionLog& log_of(const std::string& name) {
  static std::map<std::string, identification::MotionLog> logs;
  auto it = logs.find(name);
  if (it != logs.end()) return it->second;
  const Arm a = arm(name);
  const dynamics::Model prior(dynamics::load_urdf(a.urdf));
  identification::ExcitationOptions o;
  o.evaluations = 300;
  const auto x = identification::design_excitation(prior, o);
  const std::string file =
      (std::filesystem::temp_directory_path() / ("identification_bench_" + name + ".yaml"))
          .string();
  results::write_file(file, study::excitation_scenario(x.reference, a.urdf, a.base, 30.0, file));
  const auto run = study::run_scenario(scenario::load_scenario(file));
  return logs[name] = study::motion_log(run.result.log, {});
}

void identify(benchmark::State& st, const std::string& name) {
  const identification::MotionLog& log = log_of(name);
  const dynamics::Model prior(dynamics::load_urdf(arm(name).urdf));
  const identification::IdentifyOptions o;
  for (auto _ : st) {
    const auto data = identification::prepare(log, o);
    benchmark::DoNotOptimize(identification::estimate(prior, data, o).value.data());
  }
  st.counters["log_rows"] = static_cast<double>(log.rows());
}

void excite(benchmark::State& st, const std::string& name) {
  const dynamics::Model prior(dynamics::load_urdf(arm(name).urdf));
  identification::ExcitationOptions o;  // the command's defaults: 2000 candidates
  for (auto _ : st) benchmark::DoNotOptimize(identification::design_excitation(prior, o).condition);
}

/// `splitloop tune`'s computation on a shipped scenario: 64 true robots
/// along 12 s of the sinusoid at 1 ms.
void tune(benchmark::State& st, const std::string& name) {
  const std::string root = SPLITLOOP_SOURCE_DIR;
  const scenario::Scenario sc =
      name == "smart3s2"
          ? study::load_for_tuning(root + "/config/experiments/table2.yaml", {}).scenario
          : scenario::load_scenario(root + "/config/experiments/" + name + "_sosm.yaml");
  const tuning::TuningProblem p = study::tuning_problem(sc, name == "smart3s2" ? 0.0 : 5.0);
  for (auto _ : st) benchmark::DoNotOptimize(tuning::tune(p).w_max.data());
}

}  // namespace
}  // namespace splitloop::bench

int main(int argc, char** argv) {
  using namespace splitloop::bench;
  for (const char* m : {"smart3s2", "panda", "ur5e"}) {
    benchmark::RegisterBenchmark((std::string("identify_30s_log/") + m + "/budget").c_str(),
                                 identify, std::string(m))
        ->Apply(add_statistics)
        ->Iterations(1);
    benchmark::RegisterBenchmark((std::string("excite_2000/") + m + "/budget").c_str(), excite,
                                 std::string(m))
        ->Apply(add_statistics)
        ->Iterations(1);
    benchmark::RegisterBenchmark((std::string("tune_64_robots/") + m + "/design_time").c_str(),
                                 tune, std::string(m))
        ->Apply(add_statistics)
        ->Iterations(1);
  }
  // seconds per call: 10 repetitions unless the command line says otherwise
  std::vector<char*> args(argv, argv + argc);
  static char reps[] = "--benchmark_repetitions=10";
  bool has_reps = false;
  for (char* a : args) has_reps |= std::string(a).rfind("--benchmark_repetitions", 0) == 0;
  if (!has_reps) args.push_back(reps);
  return run_benchmarks(static_cast<int>(args.size()), args.data(), "none");
}
