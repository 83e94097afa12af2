#pragma once
// Shared main() for splitloop's Google Benchmark programs.
//
// Each benchmark is named <algorithm>/<model>/<implementation>. Every one runs
// as repeated batches (default 30 repetitions of >= 10 ms); the console shows
// the median, p99 and max of the per-call time across batches, and a closing
// table sets each splitloop row beside its peer rows with the ratio of medians
// (peer / splitloop: > 1 means splitloop is faster).

#include <benchmark/benchmark.h>

namespace splitloop::bench {

/// Registers ns units and the p99 / max statistics: BENCHMARK(f)->Apply(add_statistics).
void add_statistics(benchmark::internal::Benchmark* b);

/// Runs the registered benchmarks with splitloop's defaults and prints the
/// ratio table. `peer` names the implementation to compare against.
int run_benchmarks(int argc, char** argv, const char* peer);

}  // namespace splitloop::bench

/// Registers `algo##_splitloop` and `algo##_mujoco` (functions taking the
/// model name) on both shipped arms, as <algo>/<model>/<implementation>.
#define SPLITLOOP_MUJOCO_PAIR(algo)                                      \
  BENCHMARK_CAPTURE(algo##_splitloop, smart3s2, std::string("smart3s2")) \
      ->Name(#algo "/smart3s2/splitloop")                                \
      ->Apply(add_statistics);                                           \
  BENCHMARK_CAPTURE(algo##_mujoco, smart3s2, std::string("smart3s2"))    \
      ->Name(#algo "/smart3s2/mujoco")                                   \
      ->Apply(add_statistics);                                           \
  BENCHMARK_CAPTURE(algo##_splitloop, panda, std::string("panda"))       \
      ->Name(#algo "/panda/splitloop")                                   \
      ->Apply(add_statistics);                                           \
  BENCHMARK_CAPTURE(algo##_mujoco, panda, std::string("panda"))          \
      ->Name(#algo "/panda/mujoco")                                      \
      ->Apply(add_statistics)
