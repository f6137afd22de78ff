// motortune — the sensor as a log shows it: model.json's "measurement" section.
//
// The tuner simulates what the controller's sensor adds (tune.hpp, the measurement path): white noise
// of σ = noise_stddev, then rounding to counts of 1/counts_per_unit. Both come from the log:
//   * the quantum from the lattice of the logged values (measurement.hpp detect_quantum; every log of
//     one identification is taken as one sensor, so their values are pooled);
//   * the noise from the log itself: the third differences Δ³y of a smooth motion sampled fast are
//     the noise's (variance 20σ²; the motion adds its third derivative·Ts³, large only where the drive
//     steps, which a mean of |Δ³y| trimmed of its largest 5 % ignores; σ = that mean/(0.7169·√20)).
//     Where the noise dithers the quantization this is the whole measurement error, √(σ² + q²/12),
//     and the tuner adds q²/12 again: an estimate that errs towards quieter gains. Measured on
//     simulated staircase logs (truth → estimate, mrad): 1.0 under q = 1.53 → 1.06; 2.0 under 1.53 →
//     2.02; 0.5 under 1.53 → 0.63; 1.0 unquantized → 0.98; 1.0 under q = 6.1 (not dithered) → 1.67.
//     The fit's residual σ, less q²/12, caps it: that holds the noise plus whatever the model misses
//     (lag, stiction), so it bounds the noise from above but does not estimate it.
// A value given by the user (--counts-per-unit, --noise) replaces the estimate and says so.
//   * held samples: a sensor that refreshes slower than the log repeats its last value (a motor
//     controller's encoder read every 20 ms, logged every 5 ms). Seen as runs of identical values ended
//     by changes far larger than a quantum: among the changes of at least 4 quanta (any change when no
//     quantum is found), at least 20 in all, when at least half follow a run of 2 or more samples the
//     sensor holds, and at least 60 % of those runs within ±25 % of the median run (a refresh is
//     regular; a coarse encoder's repeats come in runs of every length), with refresh_period = the median run length × the median sampling interval. The
//     noise is then taken from the fresh samples only (the first of each run): a staircase in time has
//     third differences of the motion, not of the sensor.
// A filtered velocity's lag is not detected yet: velocity_lag stays NaN (written as null).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "motortune/measurement.hpp"

namespace motortune {

struct MeasurementModel {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double counts_per_unit = 0.0;     ///< quantization [counts/out]; 0 = none found
  double quantum = 0.0;             ///< 1/counts_per_unit [out]; 0 = none
  std::string quantum_method;       ///< how the quantum was found (or why none), one sentence
  double noise_stddev = 0.0;        ///< σ of the white noise before quantization [out]
  std::string noise_method;         ///< how σ was found, one sentence
  double refresh_period = kNaN;     ///< period of a sensor that holds its samples [s]; NaN = not detected
  double velocity_lag = kNaN;       ///< lag of a filtered velocity signal [s]; NaN = not detected
};

/// What the user gave instead of an estimate; NaN = estimate it.
struct MeasurementOverrides {
  double counts_per_unit = MeasurementModel::kNaN;  ///< [counts/out] (0 = no quantization)
  double noise_stddev = MeasurementModel::kNaN;     ///< [out]
};

/// The measurement of one sensor from its logged values (all logs pooled) and the fit's residual σ
/// [out]. `times` (the logs' time stamps [s], one vector per output, or empty: no refresh detection)
/// give the refresh period of held samples. Never throws; non-finite values are skipped.
MeasurementModel estimate_measurement(const std::vector<const std::vector<double>*>& outputs,
                                      double residual_stddev, const MeasurementOverrides& overrides = {},
                                      const std::vector<const std::vector<double>*>& times = {});

/// Held samples (see the header): the refresh period [s], or NaN when the sensor does not hold.
/// `quantum` [out] (0 = none) sets what counts as a change of the motion.
double detect_refresh_period(const std::vector<const std::vector<double>*>& outputs,
                             const std::vector<const std::vector<double>*>& times, double quantum);

}  // namespace motortune
