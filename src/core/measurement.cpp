#include "motortune/measurement.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "motortune/format.hpp"

namespace motortune {
namespace {

// Below this many finite samples a lattice cannot be told from coincidence with any confidence.
constexpr std::size_t kMinSamples = 20;
// A value is written with d decimals when y·10^d is an integer up to the binary rounding of reading
// it back and scaling it (≤ 1.5 ulp; 8 for margin). Relative, so that 1.23e-4 is not "0 with 0
// decimals" — and far below the ½ of a real digit: a continuous value passes by chance with
// probability 16 ulp·|y·10^d|, ≤ 4e-3 at the cap below.
constexpr double kDigitUlps = 8.0;
// Beyond this |y·10^d| the relative test above stops telling integers from non-integers.
constexpr double kMaxScaled = 1e12;
constexpr int kMaxDecimals = 17;
// Integer values are a significant-digit print, not counts, when at least this many of them are wider
// than the digits the log holds (and so all end in zeros: a count does with odds 1 : 10 each).
constexpr std::size_t kMinWideValues = 3;
// Binary rounding of a value and of origin + n·q evaluated in double: a few ulp; 64 is generous.
constexpr double kFloorUlps = 64.0;
// The print rule: a lattice must be at least this many print steps apart to count as a sensor's.
constexpr double kQuantumOverPrint = 3.0;
// Divisors of the smallest gap tried: the quantum may show only as multiples (2q, 3q …).
constexpr int kMaxDivisor = 64;
// Cheap first filter: the least-squares lattice must hold every value within this many tolerances
// (least squares is not minimax: with uniform print errors it may leave a level at 1.5 tol). Only
// then the exact test — does any lattice hold every value within its tolerance — is run.
constexpr double kFilterSlack = 3.0;
// Golden-section steps of that exact test: shrink the slope bracket by 0.618^80 ≈ 2e-17.
constexpr int kMinimaxIterations = 80;
// log10 of the odds against a chance lattice required (≥ 1e8 : 1, 64 divisors tried included).
constexpr double kMinEvidenceDecades = 8.0;
// Ramp check: the index step between consecutive samples must change this often …
constexpr std::size_t kMinIndexJitter = 10;
// … and at least at this fraction of the samples that move.
constexpr double kMinJitterFraction = 0.25;
// A gap this far (in q) from a multiple of the current q ends a candidate at once: cheap rejection of
// continuous data (acceptance is the strict check of step 4).
constexpr double kMaxWalkFraction = 0.45;
// Index span at most 2^31: no sensor has that many codes.
constexpr double kMaxIndexSpan = 2147483648.0;

// 10^0 … 10^22 are exact doubles.
constexpr std::array<double, 23> kPow10 = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                           1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                           1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
constexpr int kMaxPow10 = 22;

// 10^k for |k| ≤ 22, correctly rounded (a negative power is an exact division).
double pow10(int k) {
  const auto i = static_cast<std::size_t>(std::min(std::abs(k), kMaxPow10));
  return k >= 0 ? kPow10[i] : 1.0 / kPow10[i];
}

std::string power_of_ten(int decimals) { return decimals == 0 ? "1" : "1e-" + std::to_string(decimals); }

// The coarsest decimal place d (−17 … 17, negative: tens, hundreds …) that writes y ≠ 0 exactly:
// y·10^d is an integer up to binary rounding. std::nullopt when none does (full binary precision).
// Negative places count the trailing zeros a %.2g print leaves in 350, which are no digits.
std::optional<int> decimals_of(double y) {
  for (int d = -kMaxDecimals; d <= kMaxDecimals; ++d) {
    const double scaled = d >= 0 ? y * kPow10[static_cast<std::size_t>(d)]
                                 : y / kPow10[static_cast<std::size_t>(-d)];
    if (std::fabs(scaled) > kMaxScaled) return std::nullopt;
    const double rounding = kDigitUlps * std::numeric_limits<double>::epsilon() * std::fabs(scaled);
    if (scaled != 0.0 && std::fabs(scaled - std::nearbyint(scaled)) <= rounding) return d;
  }
  return std::nullopt;
}

// Decimal exponent e with 10^e ≤ |y| < 10^(e+1) (|y| within 1e-22 … 1e23). Comparisons with exact
// powers, not floor(log10), which can be off by one next to a power of ten.
int exponent_of(double y) {
  const double a = std::fabs(y);
  if (a >= 1.0) {
    int e = 0;
    while (e < kMaxPow10 && a >= kPow10[static_cast<std::size_t>(e + 1)]) ++e;
    return e;
  }
  int k = 1;
  while (k < kMaxPow10 && a * kPow10[static_cast<std::size_t>(k)] < 1.0) ++k;
  return -k;
}

enum class Format { kFullPrecision, kCounts, kPrinted };

struct PrintGrid {
  Format format = Format::kFullPrecision;
  int decimals = 0;              // max(0, d_i): the decimals of text_resolution
  int digits = 0;                // max s_i, the significant digits of the widest-written value
  bool significant = false;      // the significant-digit bound is the larger one at the largest value
  double text_resolution = 0.0;  // 10^−decimals, 0 for full precision
  double step = 0.0;             // ρ: print step at the largest value; 0 when values are exact
  double floor = 0.0;            // binary-rounding tolerance [out]

  // Half the print step at y under either format — fixed decimals or significant digits — whichever
  // is larger: the values satisfy both descriptions, the true one bounds the rounding, and the larger
  // bound is safe for both the fit (it never rejects the true lattice) and the evidence (it
  // understates the odds against chance).
  double tolerance(double y) const {
    if (format != Format::kPrinted) return floor;
    // A written 0 may be a small value rounded by fixed decimals (%.4f of −3e-5 is -0.0000); %g
    // would have written it with its own exponent.
    if (y == 0.0) return 0.5 * text_resolution + floor;
    return 0.5 * std::max(text_resolution, pow10(exponent_of(y) - digits + 1)) + floor;
  }

  std::string description() const {
    switch (format) {
      case Format::kPrinted:
        return significant ? "printed digits (" + std::to_string(digits) + " significant)"
                           : "printed decimals (" + power_of_ten(decimals) + ")";
      case Format::kCounts:
        return "integer values (read as exact counts)";
      case Format::kFullPrecision:
        break;
    }
    return "full binary precision";
  }
};

// Step 1 of the header: which text format the (sorted, distinct, finite) values went through.
PrintGrid estimate_print_grid(const std::vector<double>& distinct) {
  PrintGrid grid;
  const double scale = std::max(std::fabs(distinct.front()), std::fabs(distinct.back()));
  grid.floor = kFloorUlps * std::numeric_limits<double>::epsilon() * scale;

  // Per nonzero value: its decimal place d_i, exponent e_i and significant digits s_i = d_i + e_i + 1.
  std::vector<int> digits(distinct.size(), 0), exponent(distinct.size(), 0);
  int max_decimals = 0, max_digits = 0, max_exponent = std::numeric_limits<int>::min();
  for (std::size_t i = 0; i < distinct.size(); ++i) {
    if (distinct[i] == 0.0) continue;  // zero is written exactly by every format
    const std::optional<int> d = decimals_of(distinct[i]);
    if (!d) return grid;  // one value at full precision: the log is not rounded text
    exponent[i] = exponent_of(distinct[i]);
    digits[i] = *d + exponent[i] + 1;
    max_decimals = std::max(max_decimals, *d);
    max_digits = std::max(max_digits, digits[i]);
    max_exponent = std::max(max_exponent, exponent[i]);
  }
  grid.decimals = max_decimals;
  grid.digits = max_digits;
  grid.text_resolution = pow10(-max_decimals);
  grid.format = Format::kCounts;
  if (max_exponent == std::numeric_limits<int>::min()) return grid;  // only zeros: not with ≥ 2 values

  // Integers are counts unless values wider than the digits the log holds all end in zeros (%.3g
  // writes 12345 as 12300): counts have no reason to, a significant-digit print has no choice.
  if (max_decimals == 0) {
    std::size_t wide = 0;
    for (std::size_t i = 0; i < distinct.size(); ++i)
      if (distinct[i] != 0.0 && exponent[i] >= max_digits) ++wide;
    if (wide < kMinWideValues) return grid;
  }
  grid.format = Format::kPrinted;
  const double significant_step = pow10(max_exponent - max_digits + 1);
  grid.significant = significant_step > grid.text_resolution;
  grid.step = std::max(significant_step, grid.text_resolution);
  return grid;
}

struct Lattice {
  double q = 0.0;  // spacing
  double c = 0.0;  // y of index 0, y relative to the smallest value
};

// A gap between neighbouring merged levels, with what the fit needs of it stored together: the gaps
// are visited smallest first, and gathering them from the level arrays in that order is a cache miss
// per gap at 10^6 levels.
struct Gap {
  double size = 0.0;    // level[j + 1] − level[j]
  double weight = 0.0;  // 1/(tol_j + tol_{j+1})², scaled to ≤ 1
  std::size_t j = 0;
};

// Two-pass weighted least squares of y against integer indices, weights 1/tol²: a %.9g log knows its
// small values to 1e-11 and its large ones to 1e-7, and an unweighted line would miss the former by
// the latter's error.
Lattice fit_line(const std::vector<double>& y, const std::vector<double>& weight,
                 const std::vector<std::int64_t>& index) {
  double sum_w = 0.0, sum_n = 0.0, sum_y = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    sum_w += weight[i];
    sum_n += weight[i] * static_cast<double>(index[i]);
    sum_y += weight[i] * y[i];
  }
  // Any centre works for the slope as long as the intercept uses the same one; the centred second
  // pass keeps the co-moments free of the cancellation that raw sums of n² would suffer.
  const double mean_n = sum_n / sum_w, mean_y = sum_y / sum_w;
  double snn = 0.0, sny = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    const double dn = static_cast<double>(index[i]) - mean_n;
    snn += weight[i] * dn * dn;
    sny += weight[i] * dn * (y[i] - mean_y);
  }
  Lattice lattice;
  lattice.q = snn > 0.0 ? sny / snn : 0.0;
  lattice.c = mean_y - lattice.q * mean_n;
  return lattice;
}

// Step 3: indices for the sorted merged levels y (relative to the smallest, y[0] = 0) under the
// candidate spacing q0 = g/k, then the least-squares lattice. False when the levels clearly leave it.
// Each neighbour gap is a multiple m·q (± the two levels' tolerances). The multiples are assigned
// smallest gap first, q re-estimated after each from the gaps so far (weighted regression of g on m):
// a big gap is only reached once q is good enough to count it — walking the levels in value order
// instead can meet a 40·q jump while q is still only known from one gap to a print step.
bool fit_candidate(const std::vector<double>& y, const std::vector<double>& weight,
                   const std::vector<Gap>& gaps_ascending, double q0, Lattice& out) {
  std::vector<std::int64_t> multiple(y.size() - 1, 0);
  double q = q0, sum_mg = 0.0, sum_mm = 0.0;
  for (const Gap& gap : gaps_ascending) {
    const double x = gap.size / q;
    if (!(x < kMaxIndexSpan)) return false;
    const double m = std::nearbyint(x);
    if (m < 1.0 || std::fabs(x - m) > kMaxWalkFraction) return false;
    multiple[gap.j] = static_cast<std::int64_t>(m);
    sum_mg += gap.weight * m * gap.size;
    sum_mm += gap.weight * m * m;
    q = sum_mg / sum_mm;
  }
  std::vector<std::int64_t> index(y.size(), 0);
  for (std::size_t i = 1; i < y.size(); ++i) index[i] = index[i - 1] + multiple[i - 1];
  if (!(static_cast<double>(index.back()) < kMaxIndexSpan)) return false;

  Lattice lattice;
  for (int iteration = 0; iteration < 4; ++iteration) {
    lattice = fit_line(y, weight, index);
    if (!(lattice.q > 0.0)) return false;
    bool changed = false;
    for (std::size_t i = 0; i < y.size(); ++i) {
      const double x = (y[i] - lattice.c) / lattice.q;
      if (!(std::fabs(x) < kMaxIndexSpan)) return false;
      const auto n = static_cast<std::int64_t>(std::nearbyint(x));
      if (n != index[i]) {
        index[i] = n;
        changed = true;
      }
    }
    if (!changed) break;
  }
  out = lattice;
  return true;
}

// Step 4, exactly: is there a lattice (c, q) with |y_i − c − n_i·q| ≤ tol_i for every value? For a
// slope q the admissible c form an interval, empty by gap(q) = max(y − tol − n q) − min(y + tol − n q);
// gap is convex in q (a max of linear functions minus a min of them), so a golden-section search over
// a bracket around the least-squares slope finds its minimum. Feasible iff that minimum is ≤ 0.
bool lattice_holds_all(const std::vector<double>& y, const std::vector<double>& tol, const Lattice& fit) {
  std::vector<double> n(y.size());
  double n_min = std::numeric_limits<double>::infinity(), n_max = -n_min, tol_max = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    n[i] = std::nearbyint((y[i] - fit.c) / fit.q);
    n_min = std::min(n_min, n[i]);
    n_max = std::max(n_max, n[i]);
    tol_max = std::max(tol_max, tol[i]);
  }
  const auto gap = [&](double q) {
    double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < y.size(); ++i) {
      const double c = y[i] - n[i] * q;
      lo = std::max(lo, c - tol[i]);
      hi = std::min(hi, c + tol[i]);
    }
    return lo - hi;
  };
  if (gap(fit.q) <= 0.0) return true;
  if (!(n_max > n_min)) return false;
  // Both the least-squares line (within kFilterSlack·tol of every value) and a feasible one (within
  // tol) pass near the values at both ends of the index span: their slopes differ by at most this.
  const double half_width = 2.0 * (kFilterSlack + 1.0) * tol_max / (n_max - n_min);
  constexpr double kInvPhi = 0.6180339887498949;
  double a = fit.q - half_width, b = fit.q + half_width;
  double x1 = b - kInvPhi * (b - a), x2 = a + kInvPhi * (b - a);
  double f1 = gap(x1), f2 = gap(x2);
  for (int i = 0; i < kMinimaxIterations && std::min(f1, f2) > 0.0; ++i) {
    if (f1 < f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - kInvPhi * (b - a);
      f1 = gap(x1);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + kInvPhi * (b - a);
      f2 = gap(x2);
    }
  }
  return std::min(f1, f2) <= 0.0;
}

// Step 5b: q, not a multiple p·q with a few values that a finer grid happens to absorb. Only the
// levels off the best sublattice of spacing p·q tell the two apart, so they alone must carry the
// evidence — for every prime p up to the largest divisor tried (a prime suffices: a sublattice of
// spacing p·r·q lies inside that of p·q). Returns why q is not proven, or "".
std::string coarser_lattice_problem(const std::vector<double>& level_y, const std::vector<double>& level_decades,
                                    double c, double q, const std::string& lattice_text) {
  std::vector<std::int64_t> level_index(level_y.size());
  for (std::size_t i = 0; i < level_y.size(); ++i)
    level_index[i] = static_cast<std::int64_t>(std::nearbyint((level_y[i] - c) / q));
  for (int p = 2; p <= kMaxDivisor; ++p) {
    bool prime = true;
    for (int f = 2; f * f <= p && prime; ++f) prime = p % f != 0;
    if (!prime) continue;
    std::vector<double> residue_decades(static_cast<std::size_t>(p), 0.0);
    for (std::size_t i = 0; i < level_y.size(); ++i) {
      const auto r = static_cast<std::size_t>(((level_index[i] % p) + p) % p);
      residue_decades[r] += level_decades[i];
    }
    double total = 0.0, largest = 0.0;
    for (const double d : residue_decades) {
      total += d;
      largest = std::max(largest, d);
    }
    const double off_sublattice = total - largest;
    if (!(off_sublattice >= kMinEvidenceDecades))
      return "the values fit a lattice " + lattice_text + ", but nearly all lie on one " + std::to_string(p) +
             "x coarser: the few off it cannot tell q from " + std::to_string(p) + "q with stray values (odds 10^" +
             format_number(off_sublattice) + " : 1, 10^" + format_number(kMinEvidenceDecades) + " needed)";
  }
  return "";
}

// Step 6: a sensor's index steps jitter; an exact ramp's are constant between kinks. Returns why the
// values look like an exact ramp, or "".
std::string exact_ramp_problem(const std::vector<double>& finite, double base, double c, double q,
                               const std::string& lattice_text) {
  std::size_t moving = 0, jitter = 0;
  std::int64_t previous_step = 0;
  const auto index = [&](double v) { return static_cast<std::int64_t>(std::nearbyint((v - base - c) / q)); };
  for (std::size_t t = 1; t < finite.size(); ++t) {
    const std::int64_t step = index(finite[t]) - index(finite[t - 1]);
    if (step != 0) ++moving;
    if (t > 1 && step != previous_step) ++jitter;
    previous_step = step;
  }
  if (jitter < kMinIndexJitter || static_cast<double>(jitter) < kMinJitterFraction * static_cast<double>(moving))
    return "the values step along a lattice " + lattice_text + " like an exact ramp (the index step changes at only " +
           std::to_string(jitter) + " of " + std::to_string(moving) + " moving samples): no sign of a sensor quantum";
  return "";
}

}  // namespace

QuantumEstimate detect_quantum(const std::vector<double>& values) {
  QuantumEstimate estimate;

  // NaN/±inf are missing samples (a logger's gap), not measurements: skipped, and said so.
  std::vector<double> finite;
  finite.reserve(values.size());
  for (const double v : values)
    if (std::isfinite(v)) finite.push_back(v);
  const std::size_t skipped = values.size() - finite.size();
  const std::string skipped_note =
      skipped == 0 ? "" : " (" + std::to_string(skipped) + " non-finite values skipped)";
  const auto finish = [&](std::string why) {
    estimate.method = std::move(why) + skipped_note;
    return estimate;
  };
  if (finite.size() < kMinSamples)
    return finish("too few finite values (" + std::to_string(finite.size()) + "; at least " +
                  std::to_string(kMinSamples) + " are needed to tell a lattice from chance)");

  std::vector<double> distinct = finite;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  estimate.levels = distinct.size();
  const PrintGrid grid = estimate_print_grid(distinct);
  estimate.text_resolution = grid.text_resolution;
  if (distinct.size() == 1)
    return finish("all " + std::to_string(finite.size()) + " values are " + format_number(distinct[0]) +
                  ": a constant log shows no quantum");
  const double base = distinct.front();
  const double range = distinct.back() - base;
  if (!std::isfinite(range)) return finish("the values span more than a double can hold");
  if (distinct.size() == 2)
    return finish("only 2 distinct values: any spacing that divides their difference would fit");

  std::vector<double> distinct_y(distinct.size()), distinct_tol(distinct.size());
  for (std::size_t i = 0; i < distinct.size(); ++i) {
    distinct_y[i] = distinct[i] - base;
    distinct_tol[i] = grid.tolerance(distinct[i]);
  }
  // Merged levels: values apart by binary rounding only are one lattice point.
  std::vector<double> level_y;    // relative to base
  std::vector<double> level_tol;  // tolerance of the level's first value
  for (std::size_t i = 0; i < distinct.size(); ++i) {
    if (!level_y.empty() && distinct_y[i] - level_y.back() <= 2.0 * grid.floor) continue;
    level_y.push_back(distinct_y[i]);
    level_tol.push_back(distinct_tol[i]);
  }
  if (level_y.size() < 3)
    return finish("only " + std::to_string(level_y.size()) +
                  " values distinct beyond binary rounding: any spacing dividing their difference would fit");

  // Least-squares weights 1/tol², scaled by the smallest tol so that none overflows.
  const double tol_min = *std::min_element(level_tol.begin(), level_tol.end());
  std::vector<double> level_weight(level_y.size());
  for (std::size_t i = 0; i < level_y.size(); ++i)
    level_weight[i] = (tol_min / level_tol[i]) * (tol_min / level_tol[i]);
  std::vector<Gap> gaps_ascending(level_y.size() - 1);
  for (std::size_t j = 0; j < gaps_ascending.size(); ++j) {
    const double scaled = 2.0 * tol_min / (level_tol[j] + level_tol[j + 1]);
    gaps_ascending[j] = Gap{level_y[j + 1] - level_y[j], scaled * scaled, j};
  }
  std::sort(gaps_ascending.begin(), gaps_ascending.end(),
            [](const Gap& a, const Gap& b) { return a.size < b.size; });
  const double smallest_gap = gaps_ascending.front().size;
  const double min_quantum = kQuantumOverPrint * grid.step;
  if (smallest_gap < min_quantum) {
    if (smallest_gap <= 1.5 * grid.step)
      return finish("the values are only rounded to their " + grid.description() +
                    ": their smallest gap is the print step, no evidence of a sensor quantum");
    return finish("the smallest gap between values (" + format_number(smallest_gap) + ") is under " +
                  format_number(kQuantumOverPrint) + "x the " + grid.description() +
                  ": rounding by the print cannot be told from a sensor quantum");
  }

  // Step 2–4: coarsest divisor of the smallest gap whose lattice holds every value.
  Lattice lattice;
  int divisor = 0, tried = 0;
  for (int k = 1; k <= kMaxDivisor; ++k) {
    const double q0 = smallest_gap / static_cast<double>(k);
    if (q0 < min_quantum || range / q0 > kMaxIndexSpan) break;
    tried = k;
    Lattice candidate;
    if (!fit_candidate(level_y, level_weight, gaps_ascending, q0, candidate)) continue;
    bool near_all = true;
    for (std::size_t i = 0; i < distinct_y.size() && near_all; ++i) {
      const double n = std::nearbyint((distinct_y[i] - candidate.c) / candidate.q);
      near_all =
          std::fabs(distinct_y[i] - (candidate.c + n * candidate.q)) <= kFilterSlack * distinct_tol[i];
    }
    if (!near_all || !lattice_holds_all(distinct_y, distinct_tol, candidate)) continue;
    lattice = candidate;
    divisor = k;
    break;
  }
  if (divisor == 0)
    return finish("no lattice fits all " + std::to_string(distinct.size()) +
                  " distinct values within their print tolerance (" + grid.description() +
                  "; spacings tried: the smallest gap " + format_number(smallest_gap) + " / 1 to " +
                  std::to_string(tried) + "): the values are continuous");
  const double q = lattice.q;
  const std::string lattice_text = "q = " + format_number(q, 9);

  // Step 5: odds against a chance lattice, from all levels but the two that define it.
  std::vector<double> level_decades(level_y.size());
  double evidence = 0.0, best = 0.0, second = 0.0;
  for (std::size_t i = 0; i < level_y.size(); ++i) {
    const double decades = std::max(0.0, std::log10(q / (2.0 * level_tol[i])));
    level_decades[i] = decades;
    evidence += decades;
    if (decades > best) {
      second = best;
      best = decades;
    } else if (decades > second) {
      second = decades;
    }
  }
  evidence -= best + second;
  if (!(evidence >= kMinEvidenceDecades))
    return finish("the values fit a lattice " + lattice_text + " but " + std::to_string(level_y.size()) +
                  " levels at this print tolerance do not rule out chance (odds 10^" + format_number(evidence) +
                  " : 1 against it, 10^" + format_number(kMinEvidenceDecades) + " needed)");

  const std::string coarser = coarser_lattice_problem(level_y, level_decades, lattice.c, q, lattice_text);
  if (!coarser.empty()) return finish(coarser);
  const std::string ramp = exact_ramp_problem(finite, base, lattice.c, q, lattice_text);
  if (!ramp.empty()) return finish(ramp);

  estimate.found = true;
  estimate.quantum = q;
  estimate.counts_per_unit = 1.0 / q;
  // The lattice point nearest 0 (IEEE remainder; + 0.0 turns a −0 into 0).
  estimate.origin = std::remainder(base + lattice.c, q) + 0.0;
  double max_tol = 0.0;
  for (const double tol : level_tol) max_tol = std::max(max_tol, tol);
  return finish("all " + std::to_string(finite.size()) + " finite values lie within +-" + format_number(max_tol) +
                " of origin + n*q, " + lattice_text + ", origin = " + format_number(estimate.origin) + " (" +
                std::to_string(level_y.size()) + " levels; the smallest gap / " + std::to_string(divisor) +
                ", refined by least squares; " + grid.description() + ")");
}

double noise_before_quantization(double residual_stddev, double quantum) {
  if (!std::isfinite(residual_stddev) || residual_stddev < 0.0 || !std::isfinite(quantum))
    return std::numeric_limits<double>::quiet_NaN();
  // Uniform quantization error on ±q/2 has variance q²/12 and adds to the noise variance.
  const double variance = residual_stddev * residual_stddev - quantum * quantum / 12.0;
  return std::sqrt(std::max(0.0, variance));
}

}  // namespace motortune
