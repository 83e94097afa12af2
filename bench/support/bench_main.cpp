#include "bench_main.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

namespace splitloop::bench {
namespace {

double percentile(const std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  const double rank = p * static_cast<double>(s.size() - 1);
  const auto lo = static_cast<std::size_t>(rank);
  const std::size_t hi = std::min(lo + 1, s.size() - 1);
  return s[lo] + (rank - static_cast<double>(lo)) * (s[hi] - s[lo]);
}

struct Row {
  double median = 0, p99 = 0, max = 0;
};

/// Console output as usual, plus the aggregates kept for the ratio table.
class TableReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.error_occurred) errors_.push_back(r.benchmark_name() + ": " + r.error_message);
      if (r.run_type != Run::RT_Aggregate) continue;
      const std::string name = r.run_name.function_name;
      Row& row = rows_[name];
      const double ns = r.GetAdjustedRealTime();  // time unit set to ns below
      if (r.aggregate_name == "median") row.median = ns;
      if (r.aggregate_name == "p99") row.p99 = ns;
      if (r.aggregate_name == "max") row.max = ns;
    }
  }

  /// The runs that ended with an error (SkipWithError): each a failure.
  const std::vector<std::string>& errors() const { return errors_; }

  void print_table(const char* peer) const {
    // p99 and max are over the repetitions' means (each repetition times a
    // batch of calls): the spread of the mean, not a single call's tail
    std::printf("\n%-34s %12s %12s %9s %12s %12s   (%s / splitloop)\n", "algorithm/model",
                "splitloop", peer, "ratio", "p99 of reps", "max of reps", peer);
    for (const auto& [name, row] : rows_) {
      const auto slash = name.rfind('/');
      if (slash == std::string::npos || name.substr(slash + 1) != "splitloop") continue;
      const std::string key = name.substr(0, slash);
      const auto it = rows_.find(key + "/" + peer);
      if (it == rows_.end()) continue;
      std::printf("%-34s %12.1f %12.1f %8.2fx %12.1f %12.1f   ns, medians; splitloop's spread\n",
                  key.c_str(), row.median, it->second.median, it->second.median / row.median,
                  row.p99, row.max);
    }
    std::printf("\nother rows (median ns):\n");
    for (const auto& [name, row] : rows_) {
      const std::string impl = name.substr(name.rfind('/') + 1);
      if (impl != "splitloop" && impl != peer)
        std::printf("  %-40s %10.1f (p99 %.1f, max %.1f)\n", name.c_str(), row.median, row.p99,
                    row.max);
    }
  }

 private:
  std::map<std::string, Row> rows_;
  std::vector<std::string> errors_;
};

}  // namespace

int run_benchmarks(int argc, char** argv, const char* peer) {
  // splitloop's defaults unless the command line says otherwise.
  std::vector<char*> args(argv, argv + argc);
  const auto has = [&](const char* flag) {
    return std::any_of(args.begin(), args.end(), [&](const char* a) {
      return std::strncmp(a, flag, std::strlen(flag)) == 0;
    });
  };
  static char reps[] = "--benchmark_repetitions=30";
  static char min_time[] = "--benchmark_min_time=0.01";
  static char aggregates[] = "--benchmark_report_aggregates_only=true";
  if (!has("--benchmark_repetitions")) args.push_back(reps);
  if (!has("--benchmark_min_time")) args.push_back(min_time);
  if (!has("--benchmark_report_aggregates_only")) args.push_back(aggregates);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;

  TableReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_table(peer);
  benchmark::Shutdown();
  for (const std::string& e : reporter.errors()) std::printf("FAILED: %s\n", e.c_str());
  return reporter.errors().empty() ? 0 : 1;
}

/// Statistics added to every benchmark: median (built in), p99, max.
void add_statistics(benchmark::internal::Benchmark* b) {
  b->Unit(benchmark::kNanosecond)
      ->ComputeStatistics("p99", [](const std::vector<double>& v) { return percentile(v, 0.99); })
      ->ComputeStatistics("max", [](const std::vector<double>& v) {
        return *std::max_element(v.begin(), v.end());
      });
}

}  // namespace splitloop::bench
