#pragma once
// The figures of runs, sweeps, plans and Table 2: made by the plot scripts
// installed as data (share/splitloop/plots/, from plots/ in the source
// tree) with the system python3, where Debian's matplotlib lives.

#include <string>
#include <vector>

namespace splitloop::results {

struct PlotOutcome {
  bool ok = false;
  std::string command;  // as run
  std::string output;   // what it printed (stdout and stderr)
  double seconds = 0;
};

/// Runs plots/`script` (found by scenario::data_path) with /usr/bin/python3
/// on `args`. Never throws for the script's failure: `ok` says.
PlotOutcome run_plot(const std::string& script, const std::vector<std::string>& args);

}  // namespace splitloop::results
