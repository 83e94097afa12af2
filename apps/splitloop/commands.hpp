#pragma once
// Each subcommand of `splitloop` registers itself on the CLI11 app and returns
// the function that runs it (returning the process exit code).

#include <CLI/CLI.hpp>
#include <functional>

namespace splitloop::app {

using Command = std::function<int()>;

Command add_init_command(CLI::App& app);
Command add_model_command(CLI::App& app);
Command add_run_command(CLI::App& app);
Command add_table2_command(CLI::App& app);
Command add_sweep_command(CLI::App& app);
Command add_keygen_command(CLI::App& app);
Command add_mc_command(CLI::App& app);
Command add_rc_command(CLI::App& app);
Command add_loopback_command(CLI::App& app);
Command add_excite_command(CLI::App& app);
Command add_identify_command(CLI::App& app);
Command add_tune_command(CLI::App& app);

}  // namespace splitloop::app
