// Residual whiteness: autocorrelation, Ljung–Box, the χ² tail (whiteness.hpp).
#include "motortune/whiteness.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace motortune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kEps = 1e-15;      // relative term size that ends the series / the fraction
constexpr int kMaxTerms = 10000;    // (a ≤ 5000 needs ~√a·10 terms; this is never reached in use)
constexpr double kTiny = 1e-300;    // Lentz's guard against a zero denominator

// ln of the prefactor x^a e^-x / Γ(a).
double log_prefactor(double a, double x) { return a * std::log(x) - x - std::lgamma(a); }

// P(a, x) by the series Σ x^n / (a (a+1) … (a+n)) (converges fast for x < a + 1).
double gamma_p_series(double a, double x) {
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < kMaxTerms; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::fabs(term) < std::fabs(sum) * kEps) break;
  }
  return sum * std::exp(log_prefactor(a, x));
}

// Q(a, x) by the continued fraction 1/(x+1−a− 1·(1−a)/(x+3−a− 2·(2−a)/(x+5−a− …))) (x ≥ a + 1).
double gamma_q_fraction(double a, double x) {
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < kMaxTerms; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < kEps) break;
  }
  return std::exp(log_prefactor(a, x)) * h;
}

bool in_domain(double a, double x) { return std::isfinite(a) && a > 0.0 && !std::isnan(x) && x >= 0.0; }

}  // namespace

double regularized_gamma_p(double a, double x) {
  if (!in_domain(a, x)) return kNaN;
  if (x == 0.0) return 0.0;
  if (std::isinf(x)) return 1.0;
  return x < a + 1.0 ? gamma_p_series(a, x) : 1.0 - gamma_q_fraction(a, x);
}

double regularized_gamma_q(double a, double x) {
  if (!in_domain(a, x)) return kNaN;
  if (x == 0.0) return 1.0;
  if (std::isinf(x)) return 0.0;
  return x < a + 1.0 ? 1.0 - gamma_p_series(a, x) : gamma_q_fraction(a, x);
}

double chi_square_cdf(double x, double k) { return regularized_gamma_p(0.5 * k, 0.5 * std::max(x, 0.0)); }
double chi_square_sf(double x, double k) { return regularized_gamma_q(0.5 * k, 0.5 * std::max(x, 0.0)); }

WhitenessTest whiteness_test(const std::vector<std::vector<double>>& runs, int lags) {
  WhitenessTest t;
  double sum = 0.0;
  for (const auto& run : runs) {
    t.samples += run.size();
    for (double e : run) sum += e;
  }
  if (t.samples < 8 || lags < 1) return t;
  const double n = static_cast<double>(t.samples);
  const double mean = sum / n;
  double c0 = 0.0;
  for (const auto& run : runs)
    for (double e : run) c0 += (e - mean) * (e - mean);
  if (!(c0 > 0.0)) return t;
  t.lags = std::min<int>(lags, static_cast<int>(t.samples / 4));
  t.band = kNoiseBandZ / std::sqrt(n);
  int outside = 0;
  for (int k = 1; k <= t.lags; ++k) {
    double ck = 0.0;
    for (const auto& run : runs)
      for (std::size_t i = 0; i + static_cast<std::size_t>(k) < run.size(); ++i)
        ck += (run[i] - mean) * (run[i + static_cast<std::size_t>(k)] - mean);
    const double r = ck / c0;
    t.autocorrelation.push_back(r);
    if (std::fabs(r) > t.band) ++outside;
    t.ljung_box_q += r * r / (n - k);
  }
  t.ljung_box_q *= n * (n + 2.0);
  t.outside_fraction = static_cast<double>(outside) / t.lags;
  t.p_value = chi_square_sf(t.ljung_box_q, t.lags);
  t.white = t.p_value >= kWhitenessLevel;
  return t;
}

WhitenessTest whiteness_test(std::span<const double> residuals, int lags) {
  return whiteness_test(std::vector<std::vector<double>>{std::vector<double>(residuals.begin(), residuals.end())}, lags);
}

}  // namespace motortune
