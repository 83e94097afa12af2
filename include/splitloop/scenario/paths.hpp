#pragma once
// Paths inside the files splitloop reads and writes. A path in a scenario or
// a configuration file is relative to that file's folder, whatever folder
// the user runs from; a file written elsewhere gets its paths rewritten so
// that they still point at the same files from where it is written.

#include <filesystem>
#include <string>

namespace splitloop::scenario {

/// The absolute folder a file lives in (the current folder for a bare name
/// such as "cell.yaml" or for ""), lexically normalised.
std::filesystem::path folder_of(const std::string& file);
/// `path` read relative to `dir` (an absolute path stays as it is),
/// absolute and lexically normalised.
std::string resolve_path(const std::string& path, const std::filesystem::path& dir);
/// `path` as seen from the folder `dir`, relative so that the two can move
/// together; absolute when they share nothing but the root.
std::string relative_path(const std::string& path, const std::filesystem::path& dir);

/// Creates the folder that will hold `file` (and its parents) and checks
/// that a file can be written there; throws splitloop::Error naming the
/// file, the folder and the reason (a file in the way, no permission, ...).
void prepare_output_file(const std::string& file);
/// The same for an output folder.
void prepare_output_folder(const std::string& folder);

/// One of splitloop's own data files ("config/experiments/table2.yaml",
/// "plots/plot_table2.py"): `relative` itself when it can be read from the
/// current folder; else the installed tree's (<prefix>/share/splitloop/,
/// beside the running program's <prefix>/bin); else the source tree's the
/// library was built from; else `relative` as given (its reader then says
/// it cannot read it).
std::string data_path(const std::string& relative);

}  // namespace splitloop::scenario
