// `splitloop run` and `splitloop sweep` as a user runs them.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/process.hpp"
#include "support/test_support.hpp"

namespace splitloop {
namespace {

using ::testing::HasSubstr;

const std::string kBin = SPLITLOOP_BIN;
const std::string kTable2 = test::source_path("config/experiments/table2.yaml");

std::string temp_dir(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  return p.string();
}

TEST(RunCommand, WritesACsvWithTimeFirstAndASummary) {
  const std::string out = temp_dir("splitloop_run_test");
  const auto r =
      test::run(kBin + " run " + kTable2 + " --set duration_s=2 --set settling_s=1 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("RMS error (eq. 20) [deg]"));
  std::ifstream csv(out + "/log.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t,qd_1,qd_2,qd_3,q_1", 0), 0u) << header;
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 2001);
  std::ifstream f(out + "/summary.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["placement"], "split");
  EXPECT_EQ(j["metrics"]["rms_deg"].size(), 3u);
}

TEST(RunCommand, BadOverrideAndBadFile) {
  auto r =
      test::run(kBin + " run " + kTable2 + " --set network.t_max_ms=fast --no-csv --out /tmp/x");
  EXPECT_EQ(r.exit_code, 2);
  // the message points at the flag that gave the value, not at the file
  EXPECT_THAT(r.out,
              HasSubstr("--set network.t_max_ms=fast: expected a finite number, found 'fast'"));
  r = test::run(kBin + " run /nonexistent.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.out, HasSubstr("no such file"));
  r = test::run(kBin + " run " + kTable2 + " --set justakey");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.out, HasSubstr("key=value"));
}

TEST(SweepCommand, TableJsonAndBothCores) {
  const std::string out = temp_dir("splitloop_sweep_test");
  const auto r = test::run(kBin + " sweep " + kTable2 +
                           " --set network.t_max_ms=0:15:30 --set placement=central,split --seeds 2"
                           " --set duration_s=1 --set settling_s=0.5 --no-plot --out " +
                           out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("12 runs"));
  std::ifstream f(out + "/sweep.json");
  const auto j = nlohmann::json::parse(f);
  ASSERT_EQ(j["points"].size(), 6u);
  EXPECT_EQ(j["points"][0]["values"], (nlohmann::json{"0", "central"}));
  EXPECT_EQ(j["points"][0]["rms_deg_per_seed"].size(), 2u);
}

TEST(SweepCommand, BadAxis) {
  const auto r = test::run(kBin + " sweep " + kTable2 + " --set network.t_max_ms=0:0:30");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.out, HasSubstr("step > 0"));
  const auto none = test::run(kBin + " sweep " + kTable2);
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_THAT(none.out, HasSubstr("at least one --set"));
}

TEST(Help, EveryCommandHasIt) {
  for (const char* cmd : {"", " model", " run", " table2", " sweep"}) {
    const auto r = test::run(kBin + cmd + " --help");
    EXPECT_EQ(r.exit_code, 0) << cmd;
    EXPECT_THAT(r.out, HasSubstr("Usage")) << cmd;
  }
}

}  // namespace
}  // namespace splitloop
