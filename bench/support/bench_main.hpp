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
