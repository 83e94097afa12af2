#include "splitloop/scenario/paths.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "splitloop/core/error.hpp"

namespace splitloop::scenario {
namespace fs = std::filesystem;

namespace {

/// The current folder; an error naming what was being done if it is gone.
fs::path current_folder() {
  std::error_code ec;
  fs::path cwd = fs::current_path(ec);
  if (ec) throw Error(cat("cannot tell the current folder: ", ec.message()));
  return cwd;
}

/// A folder exists (creating it and its parents) and is writable.
void writable_folder(const fs::path& dir, const std::string& what) {
  std::error_code ec;
  // the deepest part of the path that exists must be a folder
  for (fs::path p = dir; !p.empty(); p = p.parent_path()) {
    if (fs::exists(p, ec)) {
      if (!fs::is_directory(p, ec))
        throw Error(cat("cannot write ", what, ": '", p.string(), "' is a file, not a folder"));
      break;
    }
    if (p == p.parent_path()) break;
  }
  fs::create_directories(dir, ec);
  if (ec)
    throw Error(cat("cannot write ", what, ": cannot create the folder '", dir.string(),
                    "': ", ec.message()));
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw Error(cat("cannot write ", what, ": the folder '", dir.string(), "' is not writable (",
                    std::strerror(errno), ")"));
}

}  // namespace

fs::path folder_of(const std::string& file) {
  const fs::path p(file);
  const fs::path parent = p.parent_path();
  if (parent.empty()) return current_folder();
  return (parent.is_absolute() ? parent : current_folder() / parent).lexically_normal();
}

std::string resolve_path(const std::string& path, const fs::path& dir) {
  const fs::path p(path);
  if (p.is_absolute()) return p.lexically_normal().string();
  const fs::path base = dir.empty()         ? current_folder()
                        : dir.is_absolute() ? dir
                                            : current_folder() / dir;
  return (base / p).lexically_normal().string();
}

std::string relative_path(const std::string& path, const fs::path& dir) {
  const fs::path target(resolve_path(path, {}));
  const fs::path from(resolve_path(dir.empty() ? "." : dir.string(), {}));
  auto t = target.begin(), f = from.begin();
  int shared = 0;
  for (; t != target.end() && f != from.end() && *t == *f; ++t, ++f) ++shared;
  if (shared <= 1) return target.string();
  const fs::path rel = target.lexically_relative(from);
  return rel.empty() ? target.string() : rel.string();
}

void prepare_output_file(const std::string& file) {
  if (file.empty()) throw Error("cannot write a file without a name (an empty path)");
  std::error_code ec;
  if (fs::is_directory(file, ec))
    throw Error(cat("cannot write '", file, "': it is a folder (give a file name)"));
  writable_folder(folder_of(file), cat("'", file, "'"));
}

void prepare_output_folder(const std::string& folder) {
  if (folder.empty()) throw Error("cannot write into a folder without a name (an empty path)");
  writable_folder(fs::path(resolve_path(folder, {})), cat("into '", folder, "'"));
}

std::string data_path(const std::string& relative) {
  if (::access(relative.c_str(), R_OK) == 0) return relative;
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    std::string dir(exe, static_cast<std::size_t>(n));
    dir = dir.substr(0, dir.rfind('/'));
    const std::string installed = dir + "/../share/splitloop/" + relative;
    if (::access(installed.c_str(), R_OK) == 0) return installed;
  }
  const std::string built = std::string(SPLITLOOP_SOURCE_DIR) + "/" + relative;
  if (::access(built.c_str(), R_OK) == 0) return built;
  return relative;
}

}  // namespace splitloop::scenario
