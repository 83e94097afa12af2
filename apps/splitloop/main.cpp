// splitloop: networked robot control with a split sliding-mode controller.
// One program, one subcommand per job; `splitloop --help` lists them.

#include <filesystem>
#include <iostream>
#include <map>

#include "commands.hpp"
#include "warnings.hpp"
#include "splitloop/core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "splitloop: inverse dynamics + second-order sliding-mode control of robot arms, split "
      "between a Main Controller and a Remote Controller over a delaying, lossy network."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "splitloop " SPLITLOOP_VERSION);
  app.add_flag("--strict", splitloop::app::strict_mode(),
               "treat warnings (a URDF value most likely in another unit) as errors")
      ->configurable(false);
  app.fallthrough();  // --strict after the command too

  std::map<CLI::App*, splitloop::app::Command> commands;
  const auto add = [&](splitloop::app::Command (*make)(CLI::App&)) {
    const std::size_t before = app.get_subcommands({}).size();
    splitloop::app::Command run = make(app);
    commands[app.get_subcommands({})[before]] = std::move(run);
  };
  add(&splitloop::app::add_init_command);
  add(&splitloop::app::add_model_command);
  add(&splitloop::app::add_run_command);
  add(&splitloop::app::add_table2_command);
  add(&splitloop::app::add_sweep_command);
  add(&splitloop::app::add_excite_command);
  add(&splitloop::app::add_identify_command);
  add(&splitloop::app::add_tune_command);
  add(&splitloop::app::add_loopback_command);
  add(&splitloop::app::add_mc_command);
  add(&splitloop::app::add_rc_command);
  add(&splitloop::app::add_keygen_command);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // One form and one exit code (2) for every bad input, flags as much as
    // files: "splitloop <command>: error: ...".
    std::string where = "splitloop";
    for (const CLI::App* sub : app.get_subcommands([](CLI::App* a) { return a->parsed(); }))
      where += " " + sub->get_name();
    std::string what = e.what();
    if (where == "splitloop") {
      std::string names;
      for (const CLI::App* sub : app.get_subcommands({}))
        names += (names.empty() ? "" : ", ") + sub->get_name();
      what = splitloop::expected_found(
          "command", "one of " + names,
          argc > 1 ? "'" + std::string(argv[1]) + "'" : std::string("none"));
    }
    std::cerr << where << ": error: " << what << "\nRun '" << where
              << " --help' for more information.\n";
    return 2;
  }
  try {
    for (auto& [sub, run] : commands)
      if (sub->parsed()) return run();
  } catch (const splitloop::Error& e) {
    std::cerr << "splitloop: error: " << e.what() << "\n";
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // a path the user gave that the file system refused: theirs to fix, not a bug
    std::cerr << "splitloop: error: " << e.code().message() << ": '" << e.path1().string() << "'"
              << (e.path2().empty() ? "" : " and '" + e.path2().string() + "'") << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "splitloop: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
