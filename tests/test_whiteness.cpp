// Tests of the residual whiteness test and the χ² tail (whiteness.hpp).
#include "motortune/whiteness.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace motortune {
namespace {

// P(χ²_{2m} > x) = e^{−x/2} Σ_{j<m} (x/2)^j / j!: the closed form for even degrees of freedom.
double even_dof_tail(double x, int m) {
  double term = 1.0, sum = 0.0;
  for (int j = 0; j < m; ++j) {
    if (j > 0) term *= 0.5 * x / j;
    sum += term;
  }
  return std::exp(-0.5 * x) * sum;
}

std::vector<double> white_noise(std::uint64_t seed, std::size_t n) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> e(n);
  for (double& x : e) x = normal(rng);
  return e;
}

// The series and the continued fraction meet at x = a + 1: both branches are checked.
constexpr double kTailTolerance = 1e-12;  // relative; the algorithm's accuracy is ~1e-14

TEST(ChiSquare, MatchesTheClosedFormForEvenDegreesOfFreedom) {
  for (int m : {1, 2, 5, 10, 20})
    for (double x : {0.01, 0.5, 1.0, 3.0, 2.0 * m - 0.5, 2.0 * m + 2.5, 10.0, 31.4, 60.0, 120.0}) {
      const double expected = even_dof_tail(x, m);
      EXPECT_NEAR(chi_square_sf(x, 2.0 * m), expected, kTailTolerance * expected + 1e-300) << "k " << 2 * m << " x " << x;
      EXPECT_NEAR(chi_square_cdf(x, 2.0 * m), 1.0 - expected, 1e-12) << "k " << 2 * m << " x " << x;
    }
}

TEST(ChiSquare, KnownQuantilesOfOddDegreesOfFreedom) {
  // The 95 % point of χ²_1 (1.959963984540054², exact) and of χ²_21 (table value 32.6706, Abramowitz &
  // Stegun table 26.8, to its 6 digits: the density there is 0.0069, so ±5e-5 in x is ±4e-7 in p).
  EXPECT_NEAR(chi_square_sf(3.841458820694124, 1.0), 0.05, 1e-12);
  EXPECT_NEAR(chi_square_sf(32.6706, 21.0), 0.05, 4e-7);
  // Q(1/2, x) = erfc(√x).
  for (double x : {0.1, 1.0, 4.0, 9.0}) EXPECT_NEAR(regularized_gamma_q(0.5, x), std::erfc(std::sqrt(x)), 1e-13) << x;
}

TEST(ChiSquare, OutOfDomainIsNaNAndEndsAreExact) {
  EXPECT_TRUE(std::isnan(regularized_gamma_p(0.0, 1.0)));
  EXPECT_TRUE(std::isnan(regularized_gamma_q(1.0, -1.0)));
  EXPECT_EQ(chi_square_sf(0.0, 4.0), 1.0);
  EXPECT_EQ(chi_square_sf(INFINITY, 4.0), 0.0);
}

TEST(Whiteness, WhiteNoisePassesInAtLeast90PercentOf50Seeds) {
  int passed = 0;
  double outside = 0.0;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const WhitenessTest t = whiteness_test(white_noise(seed, 2000), 20);
    EXPECT_EQ(t.lags, 20);
    passed += t.white ? 1 : 0;
    outside += t.outside_fraction / 50.0;
  }
  EXPECT_GE(passed, 45);
  EXPECT_LT(outside, 0.10);  // ≈ 5 % of the lags fall outside the 95 % band
}

TEST(Whiteness, AutoregressiveResidualsAreColoured) {
  std::vector<double> e = white_noise(7, 2000);
  for (std::size_t i = 1; i < e.size(); ++i) e[i] += 0.5 * e[i - 1];  // AR(1), φ = 0.5: r_1 ≈ 0.5
  const WhitenessTest t = whiteness_test(e, 20);
  EXPECT_FALSE(t.white);
  EXPECT_LT(t.p_value, 1e-10);
  EXPECT_NEAR(t.autocorrelation[0], 0.5, 0.06);
  EXPECT_GT(t.outside_fraction, 0.0);
}

TEST(Whiteness, LaggedPairsDoNotCrossRuns) {
  // Two runs, each a constant step away from the other: within a run the deviations are constant, so
  // r_1 is positive and equal whether or not the runs are joined — but a pair across the joint would
  // add a negative product. Checked against the hand computation.
  const std::vector<std::vector<double>> runs = {{1, 1, 1, 1, 1}, {-1, -1, -1, -1, -1}};
  const WhitenessTest t = whiteness_test(runs, 1);
  ASSERT_EQ(t.lags, 1);
  EXPECT_NEAR(t.autocorrelation[0], 8.0 / 10.0, 1e-12);  // 8 within-run pairs of product 1, c0 = 10
}

TEST(Whiteness, TooFewSamplesIsNotInformative) {
  const WhitenessTest t = whiteness_test(std::vector<double>{1, 2, 3}, 5);
  EXPECT_EQ(t.lags, 0);
  EXPECT_TRUE(t.white);
}

}  // namespace
}  // namespace motortune
