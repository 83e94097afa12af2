// Each joint's values in its own unit (dynamics/units.hpp): a bare number
// reads as the key or flag says (SI, or degrees), a value may carry its own
// unit, a length is never read from degrees, and what people read is deg
// or mm.

#include "splitloop/dynamics/units.hpp"

#include <cmath>

#include "support/test_support.hpp"

namespace splitloop::dynamics {
namespace {

using ::testing::HasSubstr;

constexpr JointType kRev = JointType::kRevolute, kPri = JointType::kPrismatic;

double parse(const std::string& text, JointType type, Dim dim, Plain plain) {
  std::string error;
  const auto v = parse_value(text, type, dim, plain, error);
  if (!v) throw Error(error);
  return *v;
}

TEST(Units, BareNumbersReadAsTheKeySaysAndUnitsAsWritten) {
  EXPECT_DOUBLE_EQ(parse("0.5", kRev, Dim::kPosition, Plain::kSi), 0.5);
  EXPECT_DOUBLE_EQ(parse("30", kRev, Dim::kPosition, Plain::kDegrees), 30 * M_PI / 180);
  EXPECT_DOUBLE_EQ(parse("30 deg", kRev, Dim::kPosition, Plain::kSi), 30 * M_PI / 180);
  EXPECT_DOUBLE_EQ(parse("30deg", kRev, Dim::kPosition, Plain::kSi), 30 * M_PI / 180);
  EXPECT_DOUBLE_EQ(parse("0.5 rad", kRev, Dim::kPosition, Plain::kDegrees), 0.5);
  EXPECT_DOUBLE_EQ(parse("-80 mm", kPri, Dim::kPosition, Plain::kDegrees), -0.08);
  EXPECT_DOUBLE_EQ(parse("-80mm", kPri, Dim::kPosition, Plain::kSi), -0.08);
  EXPECT_DOUBLE_EQ(parse("0.1 m", kPri, Dim::kPosition, Plain::kDegrees), 0.1);
  EXPECT_DOUBLE_EQ(parse("5 cm", kPri, Dim::kPosition, Plain::kSi), 0.05);
  EXPECT_DOUBLE_EQ(parse("-0.08", kPri, Dim::kPosition, Plain::kSi), -0.08);
  EXPECT_DOUBLE_EQ(parse("100 mm/s", kPri, Dim::kVelocity, Plain::kSi), 0.1);
  EXPECT_DOUBLE_EQ(parse("90 deg/s^2", kRev, Dim::kAcceleration, Plain::kSi), M_PI / 2);
  EXPECT_DOUBLE_EQ(parse("12 N", kPri, Dim::kEffort, Plain::kSi), 12.0);
  EXPECT_DOUBLE_EQ(parse("3 N m", kRev, Dim::kEffort, Plain::kSi), 3.0);
  EXPECT_DOUBLE_EQ(parse("0", kPri, Dim::kPosition, Plain::kDegrees), 0.0);  // zero in any unit
}

TEST(Units, ALengthIsNeverReadFromDegreesNorAnAngleFromMillimetres) {
  EXPECT_THAT(test::error_of([] { parse("-0.08", kPri, Dim::kPosition, Plain::kDegrees); }),
              HasSubstr("expected a value with its unit for a prismatic joint ('m', 'mm', 'cm', "
                        "'um'): a bare number here is degrees, found -0.08"));
  EXPECT_THAT(test::error_of([] { parse("30 mm", kRev, Dim::kPosition, Plain::kSi); }),
              HasSubstr("expected a unit of a revolute joint's motion ('rad', 'deg'), found 'mm'"));
  EXPECT_THAT(test::error_of([] { parse("1 N m", kPri, Dim::kEffort, Plain::kSi); }),
              HasSubstr("found 'N m'"));
  EXPECT_THAT(test::error_of([] { parse("1 m/s", kPri, Dim::kPosition, Plain::kSi); }),
              HasSubstr("found 'm/s'"));
  for (const char* bad : {"", "abc", "nan", "inf", "1e400", "deg"})
    EXPECT_THAT(test::error_of([&] { parse(bad, kRev, Dim::kPosition, Plain::kSi); }),
                HasSubstr("expected a number, with or without its unit"))
        << bad;
}

TEST(Units, PeopleReadDegreesAndMillimetres) {
  EXPECT_EQ(format_value(M_PI / 6, kRev, Dim::kPosition), "30 deg");
  EXPECT_EQ(format_value(-0.08, kPri, Dim::kPosition), "-80 mm");
  EXPECT_EQ(format_value(0.25, kPri, Dim::kVelocity), "250 mm/s");
  EXPECT_EQ(format_value(12, kPri, Dim::kEffort), "12 N");
  EXPECT_STREQ(display_name(kPri), "mm");
  EXPECT_STREQ(display_name(kRev), "deg");
  EXPECT_STREQ(si_unit(kPri, Dim::kJerk).name, "m/s^3");
  EXPECT_FALSE(mixed_kinds({kRev, kRev}));
  EXPECT_TRUE(mixed_kinds({kRev, kPri, kRev}));
}

}  // namespace
}  // namespace splitloop::dynamics
