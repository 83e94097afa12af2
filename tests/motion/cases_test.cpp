// Cases files and profile CSVs (splitloop/motion/cases.hpp): what is read,
// what is refused and how the refusal reads.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "splitloop/core/error.hpp"
#include "splitloop/motion/cases.hpp"

namespace splitloop::motion {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& text) {
  try {
    parse_cases(text, "cases.csv");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Cases, ColumnsInAnyOrderWithSpacesCommentsAndBlankLines) {
  const auto cases = parse_cases(
      "# two joints\n"
      "jmax_1, q1_2, q0_1, v0_1, a0_1, q1_1, v1_1, vmax_1, amax_1, q0_2, v0_2, a0_2, v1_2, vmax_2, "
      "amax_2, jmax_2\n"
      "\n"
      "10, -1, 0.5, 0.1, 0.2, 1, 0, 1, 2, 0, 0, 0, 0.5, 3, 4, 50\r\n"
      "+10, 1e-3, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 1\n",
      "cases.csv");
  ASSERT_EQ(cases.size(), 2u);
  const Case& c = cases[0];
  EXPECT_EQ(c.from.q.size(), 2);
  EXPECT_EQ(c.limits.jerk[0], 10);
  EXPECT_EQ(c.limits.jerk[1], 50);
  EXPECT_EQ(c.to.q[1], -1);
  EXPECT_EQ(c.from.q[0], 0.5);
  EXPECT_EQ(c.from.a[0], 0.2);
  EXPECT_EQ(c.to.v[1], 0.5);
  EXPECT_EQ(c.limits.acceleration[1], 4);
  EXPECT_EQ(cases[1].to.q[1], 1e-3);
}

TEST(Cases, NonFiniteValuesAreReadForPlanToRefuse) {
  const auto cases =
      parse_cases("q0_1,v0_1,a0_1,q1_1,v1_1,vmax_1,amax_1,jmax_1\nnan,0,0,1,0,1,1,inf\n", "c");
  ASSERT_EQ(cases.size(), 1u);
  Trajectory t;
  EXPECT_EQ(plan(cases[0].from, cases[0].to, cases[0].limits, t), Status::kNotFinite);
}

TEST(Cases, EveryMalformedFileIsRefusedNamingLineAndColumn) {
  const std::string header = "q0_1,v0_1,a0_1,q1_1,v1_1,vmax_1,amax_1,jmax_1\n";
  EXPECT_THAT(error_of(""), HasSubstr("cases.csv: expected a header row"));
  EXPECT_THAT(error_of("# only a comment\n"), HasSubstr("an empty file"));
  EXPECT_THAT(error_of("q0_1,v0_1,a0_1,q1_1,v1_1,vmax_1,amax_1,jerk_1\n"),
              HasSubstr("cases.csv:1: column 'jerk_1': expected one of q0_i"));
  EXPECT_THAT(error_of("q0_1,v0_1,a0_1,q1_1,v1_1,vmax_1,amax_1,jmax_1,q0_1\n"),
              HasSubstr("cases.csv:1: column 'q0_1' appears twice"));
  EXPECT_THAT(error_of("q0_1,v0_1,a0_1,q1_1,v1_1,vmax_1,amax_1,jmax_1,q0_2\n"),
              HasSubstr("found no v0_2, a0_2, q1_2, v1_2, vmax_2, amax_2, jmax_2"));
  EXPECT_THAT(error_of("q0_0,v0_1\n"), HasSubstr("column 'q0_0'"));
  EXPECT_THAT(error_of("q0_13\n"), HasSubstr("expected joints 1..12, found joint 13"));
  EXPECT_THAT(error_of(header + "0,0,0,1,0,1,1\n"),
              HasSubstr("cases.csv:2: expected 8 values (one per column of the header), found 7"));
  EXPECT_THAT(error_of(header + "0,0,0,1,0,1,1,1\n0,0,0,x,0,1,1,1\n"),
              HasSubstr("cases.csv:3: column q1_1: expected a number, found 'x'"));
  EXPECT_THAT(error_of(header + "0,0,0,1,,1,1,1\n"),
              HasSubstr("column v1_1: expected a number, found nothing"));
  EXPECT_THAT(error_of(header + "0,0,0,1 2,0,1,1,1\n"), HasSubstr("found '1 2'"));
}

TEST(Cases, AMissingFileIsAnError) { EXPECT_THROW(read_cases("/nonexistent/cases.csv"), Error); }

TEST(ProfileCsv, SamplesEveryDtAndEndsExactlyAtTheDuration) {
  State from{Vec::Zero(2), Vec::Zero(2), Vec::Zero(2)};
  Target to{Vec::Constant(2, 1.0), Vec::Zero(2)};
  Limits lim{Vec::Constant(2, 1.0), Vec::Constant(2, 2.0), Vec::Constant(2, 10.0)};
  to.q[1] = -0.3;
  Trajectory t;
  ASSERT_EQ(plan(from, to, lim, t), Status::kOk);
  std::ostringstream out;
  write_profile_csv(t, 0.01, out);
  std::istringstream in(out.str());
  std::string line, last;
  std::getline(in, line);
  EXPECT_EQ(line, "t,q_1,q_2,v_1,v_2,a_1,a_2,j_1,j_2");
  int rows = 0;
  double prev = -1.0;
  while (std::getline(in, line)) {
    const double time = std::stod(line.substr(0, line.find(',')));
    EXPECT_GT(time, prev);
    prev = time;
    last = line;
    ++rows;
  }
  EXPECT_EQ(prev, t.duration());
  EXPECT_EQ(rows, static_cast<int>(std::ceil(t.duration() / 0.01 - 1e-9)) + 1);
  EXPECT_THAT(last, HasSubstr(",1,-0.3,"));  // the target, exactly
  EXPECT_THROW(write_profile_csv(t, 0.0, out), Error);
  EXPECT_THROW(write_profile_csv(t, -1.0, out), Error);
  try {
    write_profile_csv(t, 1e-9, out, 1000);
    ADD_FAILURE() << "no error for too many rows";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("at most 1000 rows"));
  }
}

}  // namespace
}  // namespace splitloop::motion
