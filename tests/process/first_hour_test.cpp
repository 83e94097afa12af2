// A new user's first hour, as README.md and docs/ tell it, on an arm the
// project never shipped (tests/data/arms/newcomer4.urdf: four joints, a
// wrist 40x lighter than the upper arm, friction everywhere; its "true" twin
// 10-20 % off): URDF -> init -> model -> run -> excite -> run -> identify
// -> tune -> run -> loopback (for real: MC and RC processes). Every step is
// the documented command, typed from the user's own folder with relative
// paths; each must work, and the path must pay off: the identified model
// predicts the torques, the tuned controller tracks better than the first
// one, and the real run tracks like its virtual-time twin.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "process/fault_support.hpp"
#include "splitloop/results/outputs.hpp"

namespace splitloop {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kBin = SPLITLOOP_BIN;

nlohmann::json read_json(const fs::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}

Vec rms_of(const nlohmann::json& summary) {
  const auto& v = summary["metrics"]["rms_deg"];
  Vec out(static_cast<int>(v.size()));
  for (int i = 0; i < out.size(); ++i) out[i] = v[static_cast<std::size_t>(i)];
  return out;
}

TEST(FirstHour, TheDocumentedFlowOnAnArmTheProjectNeverShipped) {
  const fs::path dir = fs::temp_directory_path() / ("splitloop_first_hour_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* f : {"newcomer4.urdf", "newcomer4_true.urdf"})
    fs::copy_file(test::source_path(std::string("tests/data/arms/") + f), dir / f);
  const auto step = [&](const std::string& args) {
    const test::ProcessResult r = test::run("cd " + dir.string() + " && " + kBin + " " + args);
    EXPECT_EQ(r.exit_code, 0) << "splitloop " << args << "\n" << r.out;
    EXPECT_THAT(r.out, Not(HasSubstr("warning"))) << args;
    return r.out;
  };

  step("init newcomer4.urdf --plant newcomer4_true.urdf --out cell.yaml --samples 16");
  step("model newcomer4.urdf");
  const std::string first = step("run cell.yaml --out first");
  EXPECT_THAT(first, Not(HasSubstr("SAFE STATE")));
  EXPECT_THAT(first, HasSubstr("integrated implicitly"));  // the light wrist, said so
  step("excite newcomer4.urdf --out ident --base cell.yaml");
  step("run ident/excitation.yaml --out ident/run");
  step("identify ident/run/log.csv --robot newcomer4.urdf --out identified.urdf --json ident.json "
       "--validate first/log.csv");
  step("tune cell.yaml --set robot.urdf=identified.urdf --model-error-from ident.json --out "
       "tuned.yaml");
  const std::string tuned = step("run tuned.yaml --out tuned");
  EXPECT_THAT(tuned, Not(HasSubstr("SAFE STATE")));
  step("loopback tuned.yaml --out real");
  if (::testing::Test::HasFailure()) return;

  // the identified model predicts the true arm's torques on a run it never saw
  const nlohmann::json id = read_json(dir / "ident.json");
  for (const auto& rel : id["validation"]["relative"]) EXPECT_LT(rel.get<double>(), 0.01);
  // the tuned controller on the identified model tracks better than init's on the CAD model
  const Vec before = rms_of(read_json(dir / "first/summary.json"));
  const Vec after = rms_of(read_json(dir / "tuned/summary.json"));
  // for real, judged outside what stalls of the machine spoiled
  const nlohmann::json real_run = read_json(dir / "real/summary.json");
  const node::RunLog real_log = results::read_csv((dir / "real/log.csv").string());
  const nlohmann::json mc_run = read_json(dir / "real/mc/mc.json");
  const std::vector<test::Trip> stalls = test::machine_trips(real_run, real_log, &mc_run, 50.0);
  const std::vector<double> outside = test::rms_deg_outside(real_log, 0.0, stalls);
  Vec real(static_cast<int>(outside.size()));
  for (int i = 0; i < real.size(); ++i) real[i] = outside[static_cast<std::size_t>(i)];
  std::cout << "[ measured ] RMS [deg] per joint: init's scenario " << before.transpose()
            << "; tuned on the identified model " << after.transpose() << "; the same for real "
            << real.transpose() << "\n";
  EXPECT_LT(after.maxCoeff(), before.maxCoeff());
  // for real as in virtual time (1.5x and a floor: the VM's smaller stalls)
  for (int i = 0; i < real.size(); ++i) EXPECT_LT(real[i], 1.5 * after[i] + 0.01) << "joint " << i + 1;
}

}  // namespace
}  // namespace splitloop
