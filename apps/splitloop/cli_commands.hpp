#pragma once
// The command line's parts (CLI11 in cli.cpp and cli_studies.cpp only: its
// header alone costs seconds per file that includes it): each add_*_command
// declares a subcommand's flags and returns the function that runs it.

#include <CLI/CLI.hpp>
#include <functional>

namespace splitloop::app {

using Command = std::function<int()>;

// cli_studies.cpp: the simulated runs and the studies
Command add_run_command(CLI::App& app);
Command add_sweep_command(CLI::App& app);
Command add_networks_command(CLI::App& app);
Command add_table2_command(CLI::App& app);
Command add_tune_command(CLI::App& app);

}  // namespace splitloop::app
