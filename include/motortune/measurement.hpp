// motortune — sensor quantization, detected from the logged values alone.
//
// A quantized sensor logs values on a lattice y = origin + n·q, n integer: an encoder's counts scaled
// to rad (q = 2π/4096, 2π/400, 2π·k/N through a gear), an ADC potentiometer (270°/1024, 3.5° steps,
// possibly with a calibration offset as origin), a 0.05 mm caliper, plain counts (q = 1). The fit of a
// plant to such a log sees the quantization error as noise of variance q²/12; knowing q separates the
// two (noise_before_quantization) and tells the report how coarse the sensor is.
//
// Contract. detect_quantum never throws and is built never to report a chance lattice: a false positive is
// worse than a miss, so every doubt ends in found = false with `method` saying why, in one sentence.
// `values` are in log (time) order; NaN and ±inf are missing samples — they are skipped (and counted in
// `method`), the rest must be ≥ 20 finite values. `levels` (distinct finite values) and
// `text_resolution` are filled whenever they could be computed, found or not.
//
// Algorithm (n values, L distinct; O(n log n) time, O(n) memory; 10^6 values in well under a second):
//  1. Print grid. Logs go through text (%.6f, %.4f, %.9g, %.17g) and back, so a lattice value is only
//     known to half a printed step. For each distinct value: d_i = its coarsest decimal place (−17…17)
//     that writes it exactly — y·10^d an integer up to 8 ulp, while |y·10^d| ≤ 1e12 (beyond, a double
//     cannot tell) — e_i its decimal exponent, s_i = d_i + e_i + 1 its significant digits.
//     text_resolution = 10^−max(0, d_i) (the largest 10^−d, d ≥ 0, all values are multiples of), or 0
//     when some value needs full binary precision. The values fit both descriptions — fixed decimals
//     (%.Nf, half-step text_resolution/2) and significant digits (%.Ng, s = max s_i, half-step
//     ½·10^(e_i − s + 1)) — and the one that wrote them bounds the rounding, so tol_i is the larger
//     of the two: it never rejects the true lattice, and it only understates the evidence of step 5.
//     A written 0 gets the fixed-decimals half-step (%.4f writes −3e-5 as -0.0000). Every tol_i also
//     gets 64 ulp of the largest |y| for binary rounding, and that alone is the tolerance of
//     full-precision logs and of integer-valued logs, which are read as exact counts — unless ≥ 3 of
//     them are wider than s digits (then all end in zeros: a %.3g print, not counts).
//  2. Candidates. The distinct values are sorted (values apart by binary rounding only are merged);
//     g = the smallest gap between neighbours is a multiple m·q of the quantum, m unknown (a lattice
//     may show only 2q and 3q gaps): try q₀ = g/k for k = 1…64, coarsest first, keeping only
//     q₀ ≥ 3ρ, ρ = the print step at the largest value, 2·tol there without the ulp term (1e-3 for
//     %.3f; 0 for counts and full precision).
//     THE PRINT RULE: a lattice at the print step itself (continuous values printed with %.3f are all
//     multiples of 1e-3) or under 3× it is no evidence of a sensor → not found, "the values are only
//     rounded to their printed decimals (1e-3)". So a 0.01 mm sensor whose origin is a multiple of
//     0.01 cannot be told from a continuous value printed %.2f and is reported not found; with a
//     calibration offset off that grid, or q = 0.05 mm, it is found. The mirror image: integers are
//     trusted as counts, so a continuous value written with no decimals at all (%.0f, or %.2g of values
//     in 10…99) is reported as q = 1 — the one case where the format is trusted over the values.
//  3. Fit. Each neighbour gap gets its multiple m_j, smallest gaps first, q re-estimated after each by
//     weighted regression of the gaps on their multiples — so a big jump is only counted once q is
//     known well enough. The level indices are the running sums of the m_j; then weighted (1/tol²)
//     least squares of the levels against their indices gives q and the origin (re-indexed and refitted
//     until the indices settle). The quantum is that slope, not a gap: its error shrinks with the span.
//  4. Strictness. EVERY finite value must lie within its tol_i of one lattice origin + n·q — tested
//     exactly (the best lattice in the minimax sense, by a convex search over the slope), after a cheap
//     filter at 3 tol on the least-squares lattice. One value off the lattice — an outlier, an
//     interpolated or filtered sample — means the log is not purely quantized: not found.
//  5. Evidence. A continuous value lands within ±tol_i of a lattice of spacing q with chance 2·tol_i/q.
//     Σ log10(q / (2·tol_i)) over the merged levels, less the two largest terms (two levels define a
//     lattice), must reach 8: a chance lattice is below 1e-8 even after trying 64 divisors. And for
//     every prime p ≤ 64 the levels off the best sublattice of spacing p·q must reach 8 on their own —
//     else the lattice is p·q and a few stray values happened to land on a finer grid.
//  6. Ramp. An exact noise-free ramp sampled uniformly is an arithmetic progression — a lattice of its
//     own making. A sensor's indices jitter: the index step between consecutive samples must change at
//     least 10 times and at ≥ 1/4 of the samples that move; an exact ramp only changes at its kinks.
//     (A noise-free staircase of commensurate set-points with ≥ 5 steps passes this: it is not what a
//     sensor column looks like, but it is a lattice.)
// Found: the coarsest k that passes steps 3–4 passes 5 and 6 as well. quantum = the fitted slope, counts_per_unit = 1/quantum,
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
