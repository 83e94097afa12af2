// `splitloop model` as a user runs it: a real process, its output and exit code.

#include <nlohmann/json.hpp>

#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "support/process.hpp"
#include "support/test_support.hpp"

namespace splitloop {
namespace {

using ::testing::HasSubstr;

const std::string kBin = SPLITLOOP_BIN;
const std::string kSmart3 = test::robot_path("smart3s2_planar.urdf");

TEST(ModelCommand, JsonMatchesTheLibrary) {
  const auto r = test::run(kBin + " model " + kSmart3 + " --q 0.1 0.2 0.3 --v 0.5 -0.4 0.3 " +
                           "--a 1 2 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const dynamics::Model m = dynamics::load_urdf(kSmart3);
  dynamics::Data d(m);
  Vec q(3), v(3), a(3);
  q << 0.1, 0.2, 0.3;
  v << 0.5, -0.4, 0.3;
  a << 1, 2, 3;
  const Mat B = dynamics::crba(m, d, q);
  const Vec tau = dynamics::rnea(m, d, q, v, a);
  for (int r_ = 0; r_ < 3; ++r_) {
    EXPECT_DOUBLE_EQ(j["tau"][r_].get<double>(), tau[r_]);
    for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(j["B"][r_][c].get<double>(), B(r_, c));
  }
  EXPECT_EQ(j["model"]["joints"], 3);
  EXPECT_EQ(j["model"]["joint_list"][1]["name"], "joint2");
  EXPECT_DOUBLE_EQ(j["friction"][0].get<double>(), 190.479 * 0.5 + 66.343);
}

TEST(ModelCommand, TextOutputListsJointsAndTerms) {
  const auto r = test::run(kBin + " model " + test::robot_path("panda.urdf"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("7 joints"));
  EXPECT_THAT(r.out, HasSubstr("panda_joint7"));
  EXPECT_THAT(r.out, HasSubstr("B(q) [kg m^2]"));
  EXPECT_THAT(r.out, HasSubstr("n(q,v) = C v + g"));
}

TEST(ModelCommand, DegreesFlagConverts) {
  const auto deg = test::run(kBin + " model " + kSmart3 + " --q 90 0 0 --deg --json");
  const auto rad = test::run(kBin + " model " + kSmart3 + " --q 1.5707963267948966 0 0 --json");
  ASSERT_EQ(deg.exit_code, 0) << deg.out;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(deg.out)["g"][0].get<double>(),
                   nlohmann::json::parse(rad.out)["g"][0].get<double>());
}

TEST(ModelCommand, ListsTakeCommasAsWellAsSpaces) {
  // a new user tried the comma form first and got "Could not convert"
  const auto spaces = test::run(kBin + " model " + kSmart3 + " --q 0.3 -0.7 1.1 --v 1 2 3 --json");
  ASSERT_EQ(spaces.exit_code, 0) << spaces.out;
  for (const std::string& form :
       {std::string(" --q 0.3,-0.7,1.1 --v 1,2,3"), std::string(" --q=0.3,-0.7,1.1 --v 1,2 3")}) {
    const auto commas = test::run(kBin + " model " + kSmart3 + form + " --json");
    ASSERT_EQ(commas.exit_code, 0) << form << ": " << commas.out;
    EXPECT_EQ(nlohmann::json::parse(commas.out)["n"], nlohmann::json::parse(spaces.out)["n"])
        << form;
  }
  const auto empty = test::run(kBin + " model " + kSmart3 + " --q 0.3,,1.1");
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_THAT(empty.out, HasSubstr("error: --q: expected 3 values"));
}

TEST(ModelCommand, WrongNumberOfValues) {
  const auto r = test::run(kBin + " model " + kSmart3 + " --q 0.1 0.2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.out, HasSubstr("--q: expected 3 values (one per joint of 'smart3s2_planar'), "
                               "found 2"));
}

TEST(ModelCommand, NotANumber) {
  const auto r = test::run(kBin + " model " + kSmart3 + " --q 0.1 abc 0.3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.out, HasSubstr("error: --q[2] (joint 2, 'joint2'): expected a number, with or "
                               "without its unit, found 'abc'"));
}

TEST(ModelCommand, BadUrdfNamesTheProblem) {
  const std::string bad = test::source_path("tests/data/urdf/branching.urdf");
  const auto r = test::run(kBin + " model " + bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.out, HasSubstr("splitloop: error: " + bad));
  EXPECT_THAT(r.out, HasSubstr("expected a serial chain"));
}

TEST(ModelCommand, MissingFileAndUnknownFlag) {
  const auto missing = test::run(kBin + " model /nonexistent.urdf");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.out, HasSubstr("no such file"));
  const auto flag = test::run(kBin + " model " + kSmart3 + " --frobnicate");
  EXPECT_EQ(flag.exit_code, 2);
  EXPECT_THAT(flag.out, HasSubstr("splitloop model: error: "));
  EXPECT_THAT(flag.out, HasSubstr("--frobnicate"));
  const auto none = test::run(kBin + " frobnicate");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_THAT(none.out,
              HasSubstr("splitloop: error: command: expected one of init, model, plan, run,"));
  EXPECT_THAT(none.out, HasSubstr("found 'frobnicate'"));
}

TEST(ModelCommand, HelpDescribesTheCommand) {
  const auto r = test::run(kBin + " model --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("--json"));
  EXPECT_THAT(r.out, HasSubstr("--deg"));
}

}  // namespace
}  // namespace splitloop
