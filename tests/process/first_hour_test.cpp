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
#include <iterator>
#include <nlohmann/json.hpp>
#include <thread>

#include "process/fault_support.hpp"
#include "splitloop/dynamics/urdf.hpp"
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

/// A user's own folder holding `arm`.urdf and its true twin, where each
/// documented command is typed with relative paths and must work without a
/// warning.
struct UserFolder {
  fs::path dir;
  explicit UserFolder(const std::string& arm) {
    dir = fs::temp_directory_path() /
          ("splitloop_first_hour_" + arm + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (const std::string& f : {arm + ".urdf", arm + "_true.urdf"})
      fs::copy_file(test::source_path("tests/data/arms/" + f), dir / f);
  }
  std::string step(const std::string& args) const {
    const test::ProcessResult r = test::run("cd " + dir.string() + " && " + kBin + " " + args);
    EXPECT_EQ(r.exit_code, 0) << "splitloop " << args << "\n" << r.out;
    EXPECT_THAT(r.out, Not(HasSubstr("warning"))) << args;
    return r.out;
  }
};

TEST(FirstHour, TheDocumentedFlowOnAnArmTheProjectNeverShipped) {
  const UserFolder user("newcomer4");
  const fs::path& dir = user.dir;
  const auto step = [&](const std::string& args) { return user.step(args); };

  step("init newcomer4.urdf --plant newcomer4_true.urdf --out cell.yaml --samples 16");
  step("model newcomer4.urdf");
  const std::string first = step("run cell.yaml --out first");
  EXPECT_THAT(first, Not(HasSubstr("SAFE STATE")));
  EXPECT_THAT(first, HasSubstr("integrated implicitly"));  // the light wrist, said so
  step("excite newcomer4.urdf --out ident --base cell.yaml");
  step("run ident/excitation.yaml --out ident/run");
  step(
      "identify ident/run/log.csv --robot newcomer4.urdf --out identified.urdf --json ident.json "
      "--validate first/log.csv");
  step(
      "tune cell.yaml --set robot.urdf=identified.urdf --model-error-from ident.json --out "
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
  for (int i = 0; i < real.size(); ++i)
    EXPECT_LT(real[i], 1.5 * after[i] + 0.01) << "joint " << i + 1;
}

// The same first hour on a SCARA whose quill is prismatic (tests/data/arms/
// scara4.urdf, 0.2 m of stroke): every value in its joint's own unit, the
// tune command init wrote reruns as written, and over real processes
// (`loopback --command-port`) a goal in degrees and millimetres, a stop
// mid-motion and then 10 s at rest: the arm holds still (0.1 deg, 1 mm),
// never beyond a limit.
TEST(FirstHour, APrismaticArmTakesAGoalAStopAndThenHoldsStill) {
  const UserFolder user("scara4");
  const fs::path& dir = user.dir;
  const auto step = [&](const std::string& args) { return user.step(args); };
  step("init scara4.urdf --plant scara4_true.urdf --out cell.yaml --samples 16");
  const std::string first = step("run cell.yaml --out first");
  EXPECT_THAT(
      first,
      HasSubstr("unit of the errors                    deg        deg         mm        deg"));
  const nlohmann::json run = read_json(dir / "first/summary.json");
  EXPECT_TRUE(run["metrics"]["rms_mm"][2].is_number()) << run["metrics"].dump();
  EXPECT_TRUE(run["metrics"]["rms_deg"][2].is_null());
  // what init advises a user to rerun, rerun: it passes
  std::ifstream cell(dir / "cell.yaml");
  const std::string text((std::istreambuf_iterator<char>(cell)), std::istreambuf_iterator<char>());
  const auto at = text.find("`splitloop tune ");
  ASSERT_NE(at, std::string::npos) << text;
  const std::string command = text.substr(at + 11, text.find('`', at + 1) - at - 11);
  step(command);
  if (::testing::Test::HasFailure()) return;

  // for real, with a command port
  const int port = test::free_port();
  const std::string address = "127.0.0.1:" + std::to_string(port);
  test::Child loop({kBin, "loopback", (dir / "cell.yaml").string(), "--set", "duration_s=16",
                    "--out", (dir / "real").string(), "--command-port", address},
                   (dir / "loopback.log").string());
  const std::string key = (dir / "real/commander.key").string();
  ASSERT_TRUE(test::wait_for_file(key, 10)) << test::read_text((dir / "loopback.log").string());
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the run under way
  const auto move = [&](const std::string& args) {
    return test::run(kBin + " move --at " + address + " --key " + key + " " + args);
  };
  // a bare number of --deg is never a length: refused, nothing sent
  test::ProcessResult r = move("--to 30 -20 -0.08 45 --deg");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_THAT(r.out,
              HasSubstr("--to[3] (joint 3): expected a value with its unit for a prismatic joint"));
  r = move("--to 30 -20 -80mm 45 --deg --no-wait");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("goal 30 deg, -20 deg, -80 mm, 45 deg"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  r = move("--stop");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  // outside its limits: refused, naming the joint, its value and its limits
  r = move("--to 0 0 100mm 0 --deg --urdf " + (dir / "scara4.urdf").string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_THAT(r.out,
              HasSubstr("the goal of joint 3 ('quill') at 100 mm, its limits -200 mm to 0 mm"));
  ASSERT_EQ(loop.wait(), 0) << test::read_text((dir / "loopback.log").string());

  const node::RunLog log = results::read_csv((dir / "real/log.csv").string());
  const nlohmann::json real = read_json(dir / "real/summary.json");
  const nlohmann::json mc = read_json(dir / "real/mc/mc.json");
  const std::vector<test::Trip> stalls = test::machine_trips(real, log, &mc, 50.0);
  // the reference's last change: where the stop came to rest
  std::size_t rest = 0;
  for (std::size_t k = 1; k < log.rows(); ++k)
    for (std::size_t i = 0; i < 4; ++i)
      if (log.qd[k * 4 + i] != log.qd[(k - 1) * 4 + i]) rest = k;
  const double from = log.t[rest] + 1.0;
  ASSERT_GT(log.t.back() - from, 10.0) << "less than 10 s at rest";
  const dynamics::Model m = dynamics::load_urdf((dir / "scara4.urdf").string());
  double worst[4] = {0, 0, 0, 0};
  for (std::size_t k = 0; k < log.rows(); ++k)
    for (std::size_t i = 0; i < 4; ++i) {
      const double q = log.q[k * 4 + i];
      const auto& l = m.joint(static_cast<int>(i)).limits;
      EXPECT_TRUE(q >= l.lower && q <= l.upper)
          << "joint " << i + 1 << " at " << q << ", t = " << log.t[k];
      if (log.t[k] >= from && !test::in_trip(stalls, log.t[k], 1.2))
        worst[i] = std::max(worst[i], std::abs(log.qd[k * 4 + i] - log.q[k * 4 + i]));
    }
  std::cout << "[ measured ] at rest for " << log.t.back() - from
            << " s after the stop: |e| at most " << worst[0] * 180 / M_PI << " deg, "
            << worst[1] * 180 / M_PI << " deg, " << worst[2] * 1e3 << " mm, "
            << worst[3] * 180 / M_PI << " deg\n";
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_LE(worst[i], i == 2 ? 1e-3 : 0.1 * M_PI / 180) << "joint " << i + 1;
}

}  // namespace
}  // namespace splitloop
