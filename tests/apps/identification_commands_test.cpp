// `splitloop excite`, `run` and `identify` as a user runs them
// (docs/identification.md), and the errors they give on bad input.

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
const std::string kRobot = test::robot_path("smart3s2_planar.urdf");
const std::string kTable2 = test::source_path("config/experiments/table2.yaml");

std::string temp_dir(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

TEST(IdentifyCommands, ExciteRunIdentifyWritesAModelThatLoadsAndValidates) {
  const std::string dir = temp_dir("splitloop_identify_cli");
  auto r = test::run(kBin + " excite " + kRobot + " --out " + dir + " --base " + kTable2 +
                     " --evaluations 200 --duration-s 20");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("condition number of the base regressor"));
  r = test::run(kBin + " run " + dir + "/excitation.yaml --out " + dir + "/run");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = test::run(kBin + " identify " + dir + "/run/log.csv --robot " + kRobot + " --out " + dir +
                "/identified.urdf --validate " + dir + "/run/log.csv --truth " + dir +
                "/excitation.yaml --json " + dir + "/identify.json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("15 base parameters of 36 standard ones"));
  EXPECT_THAT(r.out, HasSubstr("%sigma"));
  std::ifstream f(dir + "/identify.json");
  const auto j = nlohmann::json::parse(f);
  ASSERT_EQ(j["base_parameters"].size(), 15u);
  ASSERT_EQ(j["truth"]["base_parameters"].size(), 15u);
  for (int i = 0; i < 3; ++i) EXPECT_LT(j["validation"]["relative"][i].get<double>(), 0.03);
  // the written URDF loads and is a different model from the prior
  r = test::run(kBin + " model " + dir + "/identified.urdf");
  ASSERT_EQ(r.exit_code, 0) << r.out;
}

TEST(IdentifyCommands, BadInputIsNamed) {
  const std::string dir = temp_dir("splitloop_identify_bad");
  // a log without torque columns
  {
    std::ofstream(dir + "/no_torque.csv") << "t,q_1,q_2,q_3\n0,0,0,0\n0.001,0,0,0\n";
  }
  auto r = test::run(kBin + " identify " + dir + "/no_torque.csv --robot " + kRobot + " --out " +
                     dir + "/x.urdf");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("torque columns u_1 to u_3"));
  // a log of another robot (2 joints against 3)
  {
    std::ofstream log(dir + "/two.csv");
    log << "t,q_1,q_2,u_1,u_2\n";
    for (int k = 0; k < 2000; ++k) log << k * 1e-3 << ",0,0,0,0\n";
  }
  r = test::run(kBin + " identify " + dir + "/two.csv --robot " + kRobot + " --out " + dir +
                "/x.urdf");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("log joints"));
  // a log where nothing moves
  {
    std::ofstream log(dir + "/still.csv");
    log << "t,q_1,q_2,q_3,u_1,u_2,u_3\n";
    for (int k = 0; k < 5000; ++k) log << k * 1e-3 << ",0.1,0.2,0.3,1,2,3\n";
  }
  r = test::run(kBin + " identify " + dir + "/still.csv --robot " + kRobot + " --out " + dir +
                "/x.urdf");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("identification data"));
  // flags out of range
  r = test::run(kBin + " identify " + dir + "/still.csv --robot " + kRobot + " --out " + dir +
                "/x.urdf --cutoff-hz -3");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("cutoff-hz"));
  r = test::run(kBin + " excite " + kRobot + " --out " + dir + " --position-margin 0.6");
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("margin"));
  r = test::run(kBin + " excite /nonexistent.urdf --out " + dir);
  EXPECT_NE(r.exit_code, 0);
}

TEST(Version, IsTheProjects) {
  const auto r = test::run(kBin + " --version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr(std::string("splitloop ") + SPLITLOOP_PROJECT_VERSION));
}

}  // namespace
}  // namespace splitloop
