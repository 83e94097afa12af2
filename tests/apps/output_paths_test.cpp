// Every command that writes files, given every kind of path a user types:
// a bare name, a relative path, an absolute one, a nested folder that does
// not exist yet, and one that cannot be written (a file in the way, a file
// system that refuses). Each either writes where it was told, whatever the
// folder it runs from, or refuses with a message naming the path and the
// reason, before any work; never "internal error".

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "support/process.hpp"
#include "support/test_support.hpp"

namespace splitloop {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kBin = SPLITLOOP_BIN;
const std::string kRobot = test::robot_path("smart3s2_planar.urdf");
const std::string kTable2 = test::source_path("config/experiments/table2.yaml");
const std::string kShort = " --set duration_s=1 --set settling_s=0.5";

/// This process's scratch folder: cwd/ is where the commands run from, and
/// afile is a file where a folder would have to be.
fs::path root() {
  static const fs::path d = [] {
    const fs::path p =
        fs::temp_directory_path() / ("splitloop_paths_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p / "cwd");
    std::ofstream(p / "afile") << "in the way\n";
    return p;
  }();
  return d;
}

/// Runs `line` from root()/cwd, so that relative paths are taken from there.
test::ProcessResult run_in_cwd(const std::string& line) {
  return test::run("cd " + (root() / "cwd").string() + " && " + line);
}

/// `line(out)` writes `what` (a file name in the folder `out`, or "" when
/// `out` is the file itself): for a bare name, a relative, an absolute and a
/// new nested path it must land there; for two unwritable ones it must be
/// refused, naming why, with exit code 2.
void check_outputs(const std::string& name,
                   const std::function<std::string(const std::string&)>& line,
                   const std::string& what) {
  static int n = 0;
  const std::string k = std::to_string(n++);
  for (const std::string& out :
       {name + k, "rel" + k + "/" + name, (root() / ("abs" + k) / name).string(),
        "new" + k + "/nested/" + name}) {
    SCOPED_TRACE(line(out));
    const auto r = run_in_cwd(line(out));
    EXPECT_EQ(r.exit_code, 0) << r.out;
    const fs::path at = fs::path(out).is_absolute() ? fs::path(out) : root() / "cwd" / out;
    EXPECT_TRUE(fs::exists(what.empty() ? at : at / what)) << r.out;
    EXPECT_THAT(r.out, Not(HasSubstr("internal error")));
  }
  for (const std::string& out :
       {(root() / "afile" / name).string(), "/proc/splitloop_nope/" + name}) {
    SCOPED_TRACE(line(out));
    const auto r = run_in_cwd(line(out));
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_THAT(r.out, AllOf(HasSubstr("splitloop: error: cannot write"),
                             Not(HasSubstr("internal error"))));
  }
}

TEST(OutputPaths, Run) {
  check_outputs(
      "out", [](const std::string& o) { return kBin + " run " + kTable2 + kShort + " --out " + o; },
      "summary.json");
}

TEST(OutputPaths, Sweep) {
  check_outputs(
      "out",
      [](const std::string& o) {
        return kBin + " sweep " + kTable2 + kShort +
               " --set network.t_max_ms=0,1 --seeds 1 --no-plot --out " + o;
      },
      "sweep.json");
}

TEST(OutputPaths, InitExciteTuneKeygen) {
  const std::string arm = test::source_path("tests/data/arms/newcomer4.urdf");
  check_outputs(
      "cell.yaml",
      [&](const std::string& o) { return kBin + " init " + arm + " --samples 4 --out " + o; }, "");
  check_outputs(
      "ident",
      [](const std::string& o) {
        return kBin + " excite " + kRobot + " --evaluations 20 --duration-s 10 --out " + o;
      },
      "excitation.yaml");
  check_outputs(
      "tuned.yaml",
      [](const std::string& o) { return kBin + " tune " + kTable2 + " --samples 2 --out " + o; },
      "");
  check_outputs(
      "robot.key", [](const std::string& o) { return kBin + " keygen " + o; }, "");
}

TEST(OutputPaths, Identify) {
  const std::string out = (root() / "log_run").string();
  auto r = test::run(kBin + " run " + kTable2 + kShort + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string log = out + "/log.csv";
  check_outputs(
      "identified.urdf",
      [&](const std::string& o) {
        return kBin + " identify " + log + " --robot " + kRobot + " --out " + o;
      },
      "");
  check_outputs(
      "identify.json",
      [&](const std::string& o) {
        return kBin + " identify " + log + " --robot " + kRobot + " --out " +
               (root() / "id.urdf").string() + " --json " + o;
      },
      "");
}

TEST(OutputPaths, Plan) {
  const std::string one =
      kBin + " plan --from-q 0 0.5 --to-q 1 -1 --vmax 1 --amax 2 --jmax 10 --no-plot";
  check_outputs(
      "profile.csv", [&](const std::string& o) { return one + " --out " + o; }, "");
  const fs::path cases = root() / "cases.csv";
  std::ofstream(cases) << "q0_1,v0_1,a0_1,q1_1,v1_1,vmax_1,amax_1,jmax_1\n0,0,0,1,0,1,1,1\n";
  check_outputs(
      "out.csv",
      [&](const std::string& o) {
        return kBin + " plan --cases " + cases.string() + " --out " + o;
      },
      "");
  check_outputs(
      "profiles",
      [&](const std::string& o) {
        return kBin + " plan --cases " + cases.string() + " --out " + (root() / "r.csv").string() +
               " --profiles " + o;
      },
      "case_1.csv");
}

// The slow writers: the refusal comes before any work (a run of the whole
// Table 2, or of real processes, is not where a user learns of a bad path).
TEST(OutputPaths, Table2AndLoopbackRefuseBeforeWorking) {
  for (const std::string& cmd :
       {kBin + " table2 --no-studies --out ",
        kBin + " loopback " + test::source_path("config/experiments/split_sin_30ms.yaml") +
            " --out "}) {
    const auto r = run_in_cwd(cmd + (root() / "afile" / "out").string());
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_THAT(r.out, AllOf(HasSubstr("cannot write"), HasSubstr("is a file, not a folder")));
    EXPECT_THAT(r.out, Not(HasSubstr("table2:")));  // no progress: it never started
  }
}

}  // namespace
}  // namespace splitloop
