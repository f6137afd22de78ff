// Tests of the scale arithmetic (io/scale_expr): values, precedence, and the messages of bad texts.
#include "motortune/io/scale_expr.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "motortune/error.hpp"

namespace motortune::io {
namespace {

std::string error_of(const std::string& text) {
  try {
    (void)parse_scale_expression(text, "--output-scale");
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

TEST(ScaleExpression, EvaluatesTheIssuesExamplesExactly) {
  // Each is the same double as the C++ expression (one rounding per operation, left to right).
  EXPECT_EQ(parse_scale_expression("2*pi/400", "--output-scale"), 2.0 * std::numbers::pi / 400.0);
  EXPECT_EQ(parse_scale_expression("1e-6", "--time-scale"), 1e-6);
  EXPECT_EQ(parse_scale_expression("12/255", "--input-scale"), 12.0 / 255.0);
  EXPECT_EQ(parse_scale_expression("0.017453292519943295", "--output-scale"), 0.017453292519943295);
  EXPECT_EQ(parse_scale_expression("PI", "x"), std::numbers::pi);
}

TEST(ScaleExpression, FollowsPrecedenceParenthesesAndUnaryMinus) {
  EXPECT_EQ(evaluate_expression("1+2*3", "x"), 7.0);
  EXPECT_EQ(evaluate_expression("(1+2)*3", "x"), 9.0);
  EXPECT_EQ(evaluate_expression("8/4/2", "x"), 1.0);  // left-associative
  EXPECT_EQ(evaluate_expression("10-4-3", "x"), 3.0);
  EXPECT_EQ(evaluate_expression("-2*-3", "x"), 6.0);
  EXPECT_EQ(evaluate_expression("- (1 + 1)", "x"), -2.0);
  EXPECT_EQ(evaluate_expression(" 360 / ( 2 * pi ) ", "x"), 360.0 / (2.0 * std::numbers::pi));
  EXPECT_EQ(evaluate_expression(".5", "x"), 0.5);
  EXPECT_EQ(evaluate_expression("2.5E3", "x"), 2500.0);
  EXPECT_EQ(evaluate_expression("-1", "x"), -1.0);  // a negative scale flips a sign: allowed
}

TEST(ScaleExpression, NamesTheOptionAndThePositionOfASyntaxError) {
  EXPECT_EQ(error_of("2*pi/"),
            "--output-scale: '2*pi/': expected a number, pi or '(' but the text ends at position 6 (use numbers, "
            "pi, + - * / and parentheses)");
  EXPECT_NE(error_of("2pi").find("write 2*pi, not 2pi) at position 2"), std::string::npos) << error_of("2pi");
  EXPECT_NE(error_of("degrees").find("unknown name 'degrees' at position 1"), std::string::npos);
  EXPECT_NE(error_of("(1+2").find("missing ')' at position 5"), std::string::npos) << error_of("(1+2");
  EXPECT_NE(error_of("2^3").find("unexpected '^' at position 2"), std::string::npos) << error_of("2^3");
  EXPECT_NE(error_of("").find("empty expression"), std::string::npos);
  EXPECT_NE(error_of("nan").find("unknown name 'nan'"), std::string::npos);
  EXPECT_NE(error_of("1e999").find("number out of range at position 1"), std::string::npos) << error_of("1e999");
}

TEST(ScaleExpression, RefusesZeroAndNonFiniteScales) {
  EXPECT_NE(error_of("0").find("is zero"), std::string::npos);
  EXPECT_NE(error_of("1-1").find("is zero"), std::string::npos);
  EXPECT_NE(error_of("12/0").find("is not finite"), std::string::npos);
  EXPECT_NE(error_of("1e300*1e300").find("is not finite"), std::string::npos);
}

TEST(ScaleExpression, RefusesPathologicalNestingWithoutExhaustingTheStack) {
  const std::string deep = std::string(100000, '(') + "1" + std::string(100000, ')');
  EXPECT_NE(error_of(deep).find("nested too deeply"), std::string::npos);
  EXPECT_NE(error_of(std::string(100000, '-') + "1").find("nested too deeply"), std::string::npos);
}

}  // namespace
}  // namespace motortune::io
