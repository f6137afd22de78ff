// format_number / format_fixed: printf's %.*g / %.*f byte for byte, and the caller's non-finite text.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "motortune/format.hpp"

namespace motortune {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(Format, NumberIsPercentGWithTheGivenSignificantDigits) {
  EXPECT_EQ(format_number(4.9), "4.9");
  EXPECT_EQ(format_number(0.0849912345), "0.0849912");  // default 6 digits
  EXPECT_EQ(format_number(0.0849912345, 3), "0.085");
  EXPECT_EQ(format_number(1234567.0, 4), "1.235e+06");
  EXPECT_EQ(format_number(2.5e-5, 2), "2.5e-05");
  EXPECT_EQ(format_number(100.0, 9), "100");  // %g drops the point: gain_export appends ".0" itself
  EXPECT_EQ(format_number(0.1, 17), "0.10000000000000001");  // 17 digits round-trip
}

TEST(Format, NegativeZeroKeepsItsSign) {
  EXPECT_EQ(format_number(-0.0), "-0");
  EXPECT_EQ(format_fixed(-0.0, 2), "-0.00");
  EXPECT_EQ(format_fixed(-0.004, 2), "-0.00");  // rounds to zero, keeps the sign, as printf does
}

TEST(Format, NonFiniteIsPrintfTextUnlessGiven) {
  EXPECT_EQ(format_number(kInf), "inf");
  EXPECT_EQ(format_number(-kInf, 3), "-inf");
  EXPECT_EQ(format_number(kNaN), "nan");
  EXPECT_EQ(format_number(-kNaN), "-nan");  // glibc prints the sign bit (0/0 on x86 sets it)
  const NonFiniteText report{"—", "∞", "−∞"};
  EXPECT_EQ(format_number(kNaN, 4, report), "—");
  EXPECT_EQ(format_number(-kNaN, 4, report), "—");
  EXPECT_EQ(format_number(kInf, 4, report), "∞");
  EXPECT_EQ(format_number(-kInf, 4, report), "−∞");
  EXPECT_EQ(format_number(2.0, 4, report), "2");
  // Only the NaN text given: infinities stay printf's.
  EXPECT_EQ(format_number(kInf, 4, {"n/a"}), "inf");
  EXPECT_EQ(format_fixed(kNaN, 1, {"n/a"}), "n/a");
}

TEST(Format, FixedIsPercentFWithTheGivenDecimals) {
  EXPECT_EQ(format_fixed(99.8647, 2), "99.86");
  EXPECT_EQ(format_fixed(46.65, 1), "46.6");  // 46.65 is 46.649999…: printf's rounding of the binary value
  EXPECT_EQ(format_fixed(12.5, 0), "12");     // round half to even, as printf
  EXPECT_EQ(format_fixed(3.0, 1), "3.0");
}

TEST(Format, LongResultsAreNotTruncated) {
  // 1e300 in fixed notation is 301 digits: longer than any fixed buffer the old copies used.
  const std::string text = format_fixed(1e300, 2);
  EXPECT_EQ(text.size(), 301u + 3u);
  EXPECT_EQ(text.substr(0, 4), "1000");
  EXPECT_EQ(text.substr(text.size() - 3), ".00");
}

}  // namespace
}  // namespace motortune
