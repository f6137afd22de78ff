// motortune — analytic PD/PID designs from the lab report, and linear analysis of a design.
//
// Plant (linear part of plant.hpp): P(s) = K e^{−s·delay} / (s (τ s + 1)).
// Controller (continuous equivalent of pid.hpp): C(s) = kp + ki/s + kd s/(Tf s + 1).
//
// Pole placement (Tf = 0, no delay), as in the lab report:
//   PD:  closed loop τ s² + (1 + K kd) s + K kp  ≡  τ (s² + 2ζωn s + ωn²)
//          kp = τ ωn² / K,   kd = (2ζωnτ − 1) / K        — requires 2ζωnτ > 1 (else kd ≤ 0)
//   PID: closed loop (s² + 2ζωn s + ωn²)(s + p0), p0 the third pole [rad/s]
//          kp = τ (ωn² + 2ζωn p0) / K,   ki = τ ωn² p0 / K,   kd = (τ (2ζωn + p0) − 1) / K
//   standard form kp (1 + 1/(Ti s) + Td s) → parallel: ki = kp/Ti, kd = kp·Td (Ti = ∞ gives ki = 0).
//
// Linear analysis:
//   * closed-loop poles: roots of s(τs + 1)(Tf s + 1)·s + K[(kp s + ki)(Tf s + 1) + kd s²] (delay ignored;
//     for ki = 0 the common factor s is removed, leaving the PD loop's order);
//   * zeros of the reference-to-output transfer: K (kp b s + ki)(Tf s + 1) with derivative on
//     measurement, plus K kd s² with derivative on error (b = set-point weight);
//   * loop margins of L(jω) = C(jω) P(jω) e^{−jω T_extra}: gain margin 1/|L| at the phase crossover
//     (arg L = −180° mod 360°) nearest 0 dB, phase margin 180° + arg L at the first gain crossover
//     |L| = 1 (the smallest over all if several), peak sensitivity Ms = max_ω |1/(1 + L)|.
//     `continuous` uses T_extra = delay; `sampled` adds the zero-order hold's Ts/2.
//   Frequencies are found on a log grid from 1e-3 to 1e5 rad/s and refined by bisection.
//   The phase is unwrapped by construction (sum of the factors' phases), so a loop that only touches
//   −180° asymptotically (PID on the integrator: double pole at 0) has no phase crossover there.
//   With several gain crossovers the smallest phase margin is reported (as MATLAB margin()).
//   With kd = 0 the filter Tf is ignored (the controller then has no derivative state).
#pragma once

#include <complex>
#include <limits>
#include <vector>

#include "motortune/pid.hpp"
#include "motortune/plant.hpp"

namespace motortune {

/// PD by pole placement. Throws InvalidArgument (naming the parameter) for K ≤ 0, τ ≤ 0, ζ ≤ 0,
/// ωn ≤ 0, and when 2ζωnτ ≤ 1. Only kp and kd are set; other fields keep their defaults.
PidGains design_pd(double K, double tau, double zeta, double wn);
/// PID by pole placement with third pole p0 > 0. Throws InvalidArgument as design_pd, and when
/// τ(2ζωn + p0) ≤ 1 (kd ≤ 0) — this replaces the PD condition 2ζωnτ > 1, which PID does not need.
PidGains design_pid(double K, double tau, double zeta, double wn, double p0);
/// Standard (ideal ISA) form to parallel gains. Ti may be +∞ (no integral); Td ≥ 0.
PidGains design_standard(double kp, double Ti, double Td);

struct LoopMargins {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  double gain_margin = kInf;       ///< gain margin [ratio]; ∞ when the phase never crosses −180°
  double gain_margin_db = kInf;    ///< the same in dB
  double phase_crossover = kInf;   ///< frequency where arg L = −180° [rad/s]; ∞ if none
  double phase_margin = kInf;      ///< phase margin [deg]; ∞ when |L| never crosses 1
  double crossover = kInf;         ///< gain-crossover frequency |L| = 1 [rad/s]
  double ms = kInf;                ///< peak sensitivity max |1/(1+L)| [-]
  double ms_frequency = kInf;      ///< frequency of the sensitivity peak [rad/s]
};

struct LinearAnalysis {
  std::vector<std::complex<double>> poles;  ///< closed-loop poles [rad/s]
  std::vector<std::complex<double>> zeros;  ///< reference-to-output zeros [rad/s]
  bool stable = false;                      ///< all poles in the open left half plane
  LoopMargins continuous;                   ///< margins with the plant delay only
  LoopMargins sampled;                      ///< margins adding the hold delay Ts/2
};

/// L(jω) = C(jω) P(jω) e^{−jω·extra_delay} (plant delay included). ω > 0 [rad/s].
std::complex<double> loop_response(const PlantModel& plant, const PidGains& gains, double omega,
                                   double extra_delay = 0.0);

/// Margins of the loop with additional delay `extra_delay` [s] on top of the plant's.
LoopMargins loop_margins(const PlantModel& plant, const PidGains& gains, double extra_delay = 0.0);

/// The frequency grid of the margin search (the default: 1e-3 … 1e5 rad/s, 200 points per decade).
/// Brackets are missed only if the phase changes by more than π between grid points; the delay's
/// phase changes by ω·T·(10^{1/p} − 1) per point, so a grid ending at ω_max needs
/// p ≫ ω_max·T/π·ln 10.
struct MarginGrid {
  double omega_min = 1e-3;     ///< [rad/s]
  double omega_max = 1e5;      ///< [rad/s]
  int points_per_decade = 200;  ///< [-]
};
/// The same on a given grid (the tuner's: up to the Nyquist frequency, where the sampled loop's
/// continuous model holds). Throws InvalidArgument for an empty or too coarse grid.
LoopMargins loop_margins(const PlantModel& plant, const PidGains& gains, double extra_delay, const MarginGrid& grid);

/// Poles, zeros, stability and both sets of margins. Uses only K, τ, delay of `plant`.
LinearAnalysis analyze_linear(const PlantModel& plant, const PidGains& gains);

}  // namespace motortune
