// `splitloop plan` as a user runs it: one case from the flags, a file of
// cases, and every kind of bad input refused with a message that names it.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/process.hpp"
#include "support/test_support.hpp"

namespace splitloop {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kBin = SPLITLOOP_BIN;

fs::path scratch() {
  static const fs::path d = [] {
    const fs::path p = fs::temp_directory_path() / ("splitloop_plan_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}

/// The numbers of a CSV line.
std::vector<double> numbers(const std::string& line) {
  std::vector<double> out;
  std::stringstream s(line);
  for (std::string cell; std::getline(s, cell, ',');) out.push_back(std::stod(cell));
  return out;
}

std::string last_line(const std::string& text) {
  const auto end = text.find_last_not_of('\n');
  return text.substr(text.rfind('\n', end) + 1, end - text.rfind('\n', end));
}

/// A profile's last row is (T, the target q, v = 0, a = 0, j = 0).
void expect_ends_at(const std::string& csv, double T, double q) {
  const auto row = numbers(last_line(csv));
  ASSERT_EQ(row.size(), 5u) << last_line(csv);
  EXPECT_NEAR(row[0], T, 1e-12);
  EXPECT_EQ(row[1], q);
  EXPECT_EQ(row[2], 0.0);
  EXPECT_EQ(row[3], 0.0);
  EXPECT_EQ(row[4], 0.0);
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(PlanCommand, OneCasePrintsTheClosedFormDurationAndWritesTheProfile) {
  // rest to rest reaching every limit: T = dq / V + V / A + A / J = 10 + 0.5 + 0.2
  const fs::path out = scratch() / "one.csv";
  const auto r =
      test::run(kBin + " plan --from-q 0 --to-q 10 --vmax 1 --amax 2 --jmax 10 --no-plot --out " +
                out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("duration: 10.7 s (1 joint)"));
  const std::string csv = read(out);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,q_1,v_1,a_1,j_1");
  expect_ends_at(csv, 10.7, 10.0);
}

TEST(PlanCommand, ListsTakeSpacesOrCommasAndOneLimitServesEveryJoint) {
  const auto spaces =
      test::run(kBin + " plan --from-q 0 0.5 1 --from-v 0.3 0 -0.2 --to-q 1 -0.5 1.2 " +
                "--vmax 1 --amax 2 --jmax 10 --no-plot --out " + (scratch() / "s.csv").string());
  const auto commas =
      test::run(kBin + " plan --from-q 0,0.5,1 --from-v 0.3,0,-0.2 --to-q 1,-0.5,1.2 " +
                "--vmax 1,1,1 --amax 2,2,2 --jmax 10,10,10 --no-plot --out " +
                (scratch() / "c.csv").string());
  ASSERT_EQ(spaces.exit_code, 0) << spaces.out;
  ASSERT_EQ(commas.exit_code, 0) << commas.out;
  EXPECT_EQ(read(scratch() / "s.csv"), read(scratch() / "c.csv"));
  EXPECT_THAT(spaces.out, HasSubstr("(3 joints)"));
}

TEST(PlanCommand, BadFlagsAreRefusedNamingTheFlag) {
  const std::string base = kBin + " plan --no-plot --out " + (scratch() / "x.csv").string();
  const std::pair<std::string, std::string> cases[] = {
      {" --from-q 0 1 --to-q 1 --vmax 1 --amax 1 --jmax 1", "--to-q: expected 2 values"},
      {" --from-q 0 --to-q 1 --amax 1 --jmax 1", "--vmax: expected"},
      {" --to-q 1 --vmax 1 --amax 1 --jmax 1", "--from-q: expected one start position per joint"},
      {" --from-q 0 1 --to-q 1 2 --vmax 1 2 3 --amax 1 --jmax 1", "--vmax: expected 2 values"},
      {" --from-q 0 --to-q 1 --vmax 1 --amax 1 --jmax 0", "bad-limits"},
      {" --from-q 0 --to-q 1 --to-v 2 --vmax 1 --amax 1 --jmax 1", "target-too-fast"},
      {" --from-q 0 --to-q nan --vmax 1 --amax 1 --jmax 1", "not-finite"},
      {" --from-q 0 --to-q x --vmax 1 --amax 1 --jmax 1", "--to-q"},
      {" --from-q 0 --to-q 1 --vmax 1 --amax 1 --jmax 1 --dt 0", "--dt"},
      {" --from-q 0 --to-q 1 --vmax 1 --amax 1 --jmax 1 --profiles d",
       "--profiles DIR goes with --cases"},
  };
  for (const auto& [flags, message] : cases) {
    const auto r = test::run(base + flags);
    EXPECT_EQ(r.exit_code, 2) << flags << "\n" << r.out;
    EXPECT_THAT(r.out, HasSubstr(message)) << flags;
    EXPECT_THAT(r.out, ::testing::Not(HasSubstr("internal error"))) << flags;
  }
}

TEST(PlanCommand, CasesFileRowByRowWithProfiles) {
  const fs::path in = scratch() / "cases.csv", out = scratch() / "results.csv";
  std::ofstream(in) << "jmax_1,amax_1,vmax_1,v1_1,q1_1,a0_1,v0_1,q0_1\n"
                       "10,2,1,0,10,0,0,0\n"
                       "1,1,1,3,1,0,0,0\n"
                       "1,1,1,0,0.5,0,0,0.5\n";
  const auto r = test::run(kBin + " plan --cases " + in.string() + " --out " + out.string() +
                           " --profiles " + (scratch() / "prof").string() + " --dt 0.5");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("3 cases: 2 solved, 1 refused"));
  std::istringstream rows(read(out));
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line, "duration_s,status,compute_us");
  std::getline(rows, line);
  EXPECT_NEAR(std::stod(line), 10.7, 1e-12);
  EXPECT_THAT(line, HasSubstr(",ok,"));
  std::getline(rows, line);
  EXPECT_EQ(line.substr(0, line.find(',', line.find(',') + 1)), "nan,target-too-fast");
  std::getline(rows, line);
  EXPECT_EQ(line.substr(0, line.find(',', line.find(',') + 1)), "0,ok");
  EXPECT_TRUE(fs::exists(scratch() / "prof" / "case_1.csv"));
  EXPECT_FALSE(fs::exists(scratch() / "prof" / "case_2.csv"));  // refused: no profile
  const std::string p1 = read(scratch() / "prof" / "case_1.csv");
  EXPECT_THAT(p1, HasSubstr("\n10.5,"));  // every 0.5 s, then the duration
  expect_ends_at(p1, 10.7, 10.0);
  EXPECT_EQ(read(scratch() / "prof" / "case_3.csv"), "t,q_1,v_1,a_1,j_1\n0,0.5,0,0,0\n");
}

TEST(PlanCommand, AMalformedCasesFileIsRefusedNamingLineAndColumn) {
  const fs::path in = scratch() / "bad.csv";
  std::ofstream(in)
      << "q0_1,v0_1,a0_1,q1_1,v1_1,vmax_1,amax_1,jmax_1\n0,0,0,1,0,1,1,1\n0,0,0,one,0,1,1,1\n";
  const auto r =
      test::run(kBin + " plan --cases " + in.string() + " --out " + (scratch() / "o.csv").string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr(in.string() + ":3: column q1_1: expected a number, found 'one'"));
  const auto both = test::run(kBin + " plan --cases " + in.string() + " --from-q 0 --out x.csv");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_THAT(both.out, HasSubstr("--cases FILE takes every case from the file"));
}

}  // namespace
}  // namespace splitloop
