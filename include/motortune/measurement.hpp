// motortune — sensor quantization, detected from the logged values alone.
//
// A quantized sensor logs values on a lattice y = origin + n·q, n integer: an encoder's counts scaled
// to rad (q = 2π/4096, 2π/400, 2π·k/N through a gear), an ADC potentiometer (270°/1024, 3.5° steps,
// possibly with a calibration offset as origin), a 0.05 mm caliper, plain counts (q = 1). The fit of a
// plant to such a log sees the quantization error as noise of variance q²/12; knowing q separates the
// two (noise_before_quantization) and tells the report how coarse the sensor is.
//
// Contract. detect_quantum never throws and never reports a lattice by chance: a false positive is
// worse than a miss, so every doubt ends in found = false with `method` saying why, in one sentence.
// `values` are in log (time) order; NaN and ±inf are missing samples — they are skipped (and counted in
// `method`), the rest must be ≥ 20 finite values. `levels` (distinct finite values) and
// `text_resolution` are filled whenever they could be computed, found or not.
//
// Algorithm (n values, L distinct; O(n log n), O(n) memory):
//  1. Print grid. Logs go through text (%.6f, %.4f, %.9g, %.17g) and back, so a lattice value is only
//     known to half a printed step. d_i = the fewest decimals (0…17) that write value i exactly
//     (|y·10^d − round(y·10^d)| ≤ 1e-3 with |y·10^d| ≤ 1e12: beyond that a double cannot tell).
//     text_resolution = 10^−max d_i, 0 if some value needs full binary precision. The format is the
//     one that more values fill: fixed decimals (%.Nf: most values use all max d_i decimals; tolerance
//     tol_i = text_resolution/2) or significant digits (%.Ng: most values use all s = max(d_i + e_i + 1)
//     digits, e_i the decimal exponent; tol_i = ½·10^(e_i − s + 1)). Every tol_i also gets 64 ulp of the
//     largest |y| for binary rounding, and that alone is the tolerance of full-precision logs and of
//     integer-valued logs, which are read as counts (exact: a continuous quantity is not written
//     without decimals — the one case where the format is trusted over the values).
//  2. Candidates. The distinct values are sorted (values apart by binary rounding only are merged);
//     g = the smallest gap between neighbours is a multiple m·q of the quantum, m unknown (a lattice
//     may show only 2q and 3q gaps): try q₀ = g/k for k = 1…64, coarsest first, keeping only
//     q₀ ≥ 3ρ, ρ = the print step of the largest value (text_resolution for fixed decimals, 0 for
//     counts and full precision). THE PRINT RULE: a lattice at the print step itself (continuous values
//     printed with %.3f are all multiples of 1e-3) or under 3× it is no evidence of a sensor → not
//     found, "the values are only rounded to their printed decimals (1e-3)". Consequently a 0.01 mm
//     sensor whose origin is a multiple of 0.01 cannot be told from a continuous value printed %.2f and
//     is reported not found; with a calibration offset off that grid, or q = 0.05 mm, it is found.
//  3. Fit. The sorted levels are walked, each given the integer index the running least-squares line
//     predicts (Welford co-moments, so large indices stay exact); then the levels are fitted against
//     their indices by two-pass least squares, re-indexed and refitted until the indices settle. The
//     quantum is that slope, not a gap: its error shrinks with the span of indices.
//  4. Strictness. EVERY finite value must lie within 1.5·tol_i of origin + n·q (1.5: the fitted line
//     itself errs by a fraction of tol). One value off the lattice — an outlier, an interpolated or
//     filtered sample — means the log is not purely quantized: not found, and the method says so.
//  5. Evidence. A continuous value lands within ±1.5·tol_i of a lattice of spacing q with chance
//     3·tol_i/q. Σ log10(q / (3·tol_i)) over the merged levels, less the two largest terms (two levels
//     define a lattice), must reach 8: a chance lattice is below 1e-8 even after trying 64 divisors.
//  6. Ramp. An exact noise-free ramp sampled uniformly is an arithmetic progression — a lattice of its
//     own making. A sensor's indices jitter: the index step between consecutive samples must change at
//     least 10 times and at ≥ 1/4 of the samples that move; an exact ramp only changes at its kinks.
// Found: steps 2–6 all pass for some k. quantum = the fitted slope, counts_per_unit = 1/quantum,
// origin = the lattice point nearest 0 (in [−q/2, q/2]), so values = origin + n·quantum.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace motortune {

/// The lattice a logged measurement lies on: y = origin + n·quantum for integers n.
struct QuantumEstimate {
  bool found = false;            ///< the values lie on a lattice coarser than their printed decimals
  double quantum = 0.0;          ///< lattice spacing q [out]; 0 when not found
  double counts_per_unit = 0.0;  ///< 1/q [counts/out]; 0 when not found
  double origin = 0.0;           ///< lattice origin, the lattice point nearest 0 [out]; 0 when not found
  std::size_t levels = 0;        ///< distinct finite values seen [-]
  double text_resolution = 0.0;  ///< the decimal resolution the values are written with [out]; 0 = none (full binary precision)
  std::string method;            ///< how it was found, or why not, in one sentence for a report
};

/// Detects the lattice of a quantized sensor in `values` (log order). Never throws; see the header
/// comment for the algorithm and the exact rule for found.
QuantumEstimate detect_quantum(const std::vector<double>& values);

/// σ of the noise before quantization, from the residual σ of a fit that saw the quantized values:
/// sqrt(max(0, s² − q²/12)) (q = 0: s) [out]. Quantization error is uniform on ±q/2 and independent of
/// the noise when the noise is not much smaller than q, so variances subtract. A negative q counts as |q|;
/// a negative or non-finite s, or a non-finite q, gives NaN (never throws).
double noise_before_quantization(double residual_stddev, double quantum);

}  // namespace motortune
