// `splitloop excite`, `run`, `identify` and `tune` as a user runs them
// (docs/identification.md, docs/controller.md), and the errors they give on
// bad input.

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/process.hpp"
#include "support/test_support.hpp"

namespace splitloop {
namespace {

using ::testing::AllOf;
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
  // validated on a run it never saw: Table 2's sinusoid on the same true arm
  r = test::run(kBin + " run " + kTable2 + " --set duration_s=4 --out " + dir + "/sin");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = test::run(kBin + " identify " + dir + "/run/log.csv --robot " + kRobot + " --out " + dir +
                "/identified.urdf --validate " + dir + "/sin/log.csv --truth " + dir +
                "/excitation.yaml --json " + dir + "/identify.json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("15 base parameters of 36 standard ones"));
  EXPECT_THAT(r.out, HasSubstr("%sigma"));
  std::ifstream f(dir + "/identify.json");
  const auto j = nlohmann::json::parse(f);
  ASSERT_EQ(j["base_parameters"].size(), 15u);
  ASSERT_EQ(j["truth"]["base_parameters"].size(), 15u);
  EXPECT_EQ(j["validation"]["log"], dir + "/sin/log.csv");
  for (int i = 0; i < 3; ++i) EXPECT_LT(j["validation"]["relative"][i].get<double>(), 0.01);
  // each base parameter is the true arm's: within 0.5 % of it and 5 of its
  // standard deviations (the true arm's friction is not the model's form:
  // a small bias; noise alone would stay within the sigmas)
  for (std::size_t k = 0; k < 15; ++k) {
    const auto& e = j["base_parameters"][k];
    const double truth = j["truth"]["base_parameters"][k], est = e["estimate"];
    EXPECT_LE(std::abs(est - truth), 0.005 * std::abs(truth) + 5.0 * e["std_dev"].get<double>())
        << e["combination"] << ": " << est << " against the true " << truth;
  }
  // the written URDF loads, and is another model than the prior
  r = test::run(kBin + " model " + dir + "/identified.urdf --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto prior = test::run(kBin + " model " + kRobot + " --json");
  ASSERT_EQ(prior.exit_code, 0) << prior.out;
  EXPECT_NE(r.out, prior.out);
}

TEST(IdentifyCommands, BadInputIsNamed) {
  const std::string dir = temp_dir("splitloop_identify_bad");
  // identify on a log with this text refuses it, exit code 2, naming `what`
  const auto refused = [&](const std::string& name, const std::string& text, const char* what) {
    std::ofstream(dir + "/" + name) << text;
    const auto r = test::run(kBin + " identify " + dir + "/" + name + " --robot " + kRobot +
                             " --out " + dir + "/x.urdf");
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(what)) << name;
  };
  const auto rows = [](const char* header, int count, const char* row) {
    std::ostringstream s;
    s << header << "\n";
    for (int k = 0; k < count; ++k) s << k * 1e-3 << row << "\n";
    return s.str();
  };
  refused("no_torque.csv", rows("t,q_1,q_2,q_3", 2, ",0,0,0"), "torque columns u_1 to u_3");
  // a log of another robot (2 joints against 3)
  refused("two.csv", rows("t,q_1,q_2,u_1,u_2", 2000, ",0,0,0,0"), "log joints");
  // a log where nothing moves
  refused("still.csv", rows("t,q_1,q_2,q_3,u_1,u_2,u_3", 5000, ",0.1,0.2,0.3,1,2,3"),
          "identification data");
  // flags out of range
  auto r = test::run(kBin + " identify " + dir + "/still.csv --robot " + kRobot + " --out " + dir +
                     "/x.urdf --cutoff-hz -3");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("cutoff-hz"));
  r = test::run(kBin + " excite " + kRobot + " --out " + dir + " --position-margin 0.6");
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("margin"));
  r = test::run(kBin + " excite /nonexistent.urdf --out " + dir);
  EXPECT_NE(r.exit_code, 0);
}

TEST(TuneCommand, PrintsTheMarginsAndWritesAScenarioThatRuns) {
  const std::string dir = temp_dir("splitloop_tune_cli");
  auto r = test::run(kBin + " tune " + kTable2 + " --samples 16 --out " + dir + "/tuned.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("model term up to 62.4 ms old"));  // 2 x (0.1 + 30) + 1 + 0.2 + 1
  EXPECT_THAT(r.out, HasSubstr("given W_max"));                   // Table 1's, with their margins
  EXPECT_THAT(r.out, HasSubstr("10220"));
  std::ifstream f(dir + "/tuned.yaml");
  std::stringstream text;
  text << f.rdbuf();
  EXPECT_THAT(text.str(), HasSubstr("# W_max written by `splitloop tune"));
  EXPECT_THAT(text.str(),
              HasSubstr("Margin per joint over the sufficient bound: 2.00, 2.00, 2.00"));
  // its URDF path was rewritten for its new folder, and it runs
  r = test::run(kBin + " run " + dir +
                "/tuned.yaml --no-csv --set duration_s=1 --set settling_s=0.5 --out " + dir +
                "/run");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  // the Panda's CAD model, 30 % off: no W_max can be certified, and it says
  // why (the box, not the model) and for which link
  r = test::run(kBin + " tune " + test::source_path("config/experiments/panda_true_plant.yaml") +
                " --samples 4");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("uncertainty profile is too large an error box for this arm"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("joint [0-9] \\('panda_joint[0-9]'\\) feels joint"));
  // a stated box that is too large: what would pass, computed
  r = test::run(kBin + " tune " + test::source_path("config/experiments/panda_true_plant.yaml") +
                " --samples 4 --set plant.urdf=" + test::robot_path("panda.urdf") +
                " --model-error-pct 40");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_THAT(r.out, AllOf(HasSubstr("every parameter off by up to 40 % is too large"),
                           HasSubstr("% of this box passes (--model-error-pct ")));
  // the advice, followed: it passes (one criterion for the verdict and the
  // advice, rounded toward the safe side)
  const std::string mark = "(--model-error-pct ";
  const std::string advised = r.out.substr(r.out.find(mark) + mark.size());
  const std::string pct = advised.substr(0, advised.find(')'));
  r = test::run(kBin + " tune " + test::source_path("config/experiments/panda_true_plant.yaml") +
                " --samples 4 --set plant.urdf=" + test::robot_path("panda.urdf") +
                " --model-error-pct " + pct);
  EXPECT_EQ(r.exit_code, 0) << "the advice --model-error-pct " << pct << " refused:\n" << r.out;
}

TEST(TuneCommand, BadInputIsNamed) {
  const auto refused = [&](const std::string& args, const char* what) {
    const auto r = test::run(kBin + " tune " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out;
    EXPECT_THAT(r.out, HasSubstr(what)) << args;
  };
  refused(kTable2 + " --margin 0.5", "--margin");
  refused(kTable2 + " --samples 0", "--samples");
  refused(kTable2 + " --model-error-pct 120", "--model-error-pct");
  refused(kTable2 + " --set controller.alpha_star=1.5", "alpha_star");
  refused(kTable2 + " --set reference.type=none", "reference");
  refused("/nonexistent.yaml", "nonexistent");
}

TEST(Version, IsTheProjects) {
  const auto r = test::run(kBin + " --version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr(std::string("splitloop ") + SPLITLOOP_PROJECT_VERSION));
}

}  // namespace
}  // namespace splitloop
