// motortune — is a residual sequence white? Autocorrelation against the noise band and the Ljung–Box
// portmanteau test (pure numerics: std only).
//
// Given residuals e split into runs (each run a contiguous stretch, e.g. one shooting segment; lagged
// pairs never cross a run boundary), with ē the mean over all samples and N their number:
//   r_k = Σ_runs Σ_i (e_i − ē)(e_{i+k} − ē) / Σ (e_i − ē)²       k = 1 … L (the sample autocorrelation)
//   outside_fraction  fraction of r_1 … r_L with |r_k| > 1.96/√N (white noise: about 5 %)
//   Q = N (N + 2) Σ_k r_k² / (N − k)                                (Ljung & Box 1978)
//   p = P(χ²_L > Q): the chance of a Q this large from white residuals.
// The verdict: white when p ≥ kWhitenessLevel (0.05), coloured otherwise. Under white noise of any
// distribution with finite variance Q is asymptotically χ²_L, so p is uniform and the test calls
// white residuals coloured in 5 % of cases.
//
// The χ² tail is the regularized upper incomplete gamma function Q(a, x) = Γ(a, x)/Γ(a) at a = L/2,
// x = Q/2, by its power series for x < a + 1 and its continued fraction (modified Lentz) otherwise
// (Numerical Recipes 3rd ed., §6.2), relative accuracy about 1e-14.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace motortune {

constexpr double kWhitenessLevel = 0.05;   ///< p below this: coloured
constexpr double kNoiseBandZ = 1.96;       ///< the ±z/√N band of r_k for white noise (95 %)

/// Regularized lower incomplete gamma P(a, x) = γ(a, x)/Γ(a), a > 0, x ≥ 0 (NaN outside).
double regularized_gamma_p(double a, double x);
/// Regularized upper incomplete gamma Q(a, x) = 1 − P(a, x), computed directly (no cancellation).
double regularized_gamma_q(double a, double x);
/// P(χ²_k ≤ x), k > 0 degrees of freedom.
double chi_square_cdf(double x, double k);
/// P(χ²_k > x).
double chi_square_sf(double x, double k);

struct WhitenessTest {
  std::size_t samples = 0;                ///< N
  int lags = 0;                           ///< L (fewer than asked when the runs are short)
  std::vector<double> autocorrelation;    ///< r_1 … r_L
  double band = 0.0;                      ///< 1.96/√N
  double outside_fraction = 0.0;          ///< fraction of |r_k| > band [-]
  double ljung_box_q = 0.0;               ///< Q
  double p_value = 1.0;                   ///< P(χ²_L > Q)
  bool white = true;                      ///< p ≥ kWhitenessLevel
};

/// The test on residual runs (each run's samples in time order). `lags` ≥ 1; it is reduced to
/// N/4 when N is small. Runs may be empty. With fewer than 8 samples or zero variance the test is
/// not informative: lags 0, p 1, white.
WhitenessTest whiteness_test(const std::vector<std::vector<double>>& runs, int lags);
/// The same for a single run.
WhitenessTest whiteness_test(std::span<const double> residuals, int lags);

}  // namespace motortune
