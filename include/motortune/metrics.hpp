// motortune — step-response metrics, following MATLAB stepinfo (R2021b) conventions.
//
// Given samples (t_i, r_i, y_i[, u_i]) of one step response:
//   step instant t_s  the first sample whose reference differs from r_0 (a log that starts with the
//                     reference already stepped — the usual simulation — steps at t_0);
//   y_init            y at the step instant (measured before the controller could react);
//   y_final           mean of y over the last 5 % of the samples (at least one sample);
//   Δ = y_final − y_init, the change the metrics are relative to.
//   rise_time         t(90 %) − t(10 %): first crossings of y_init + 0.1Δ and y_init + 0.9Δ after t_s,
//                     linearly interpolated between samples;
//   settling_time     the first time after which |y − y_final| ≤ 2 % |Δ| for good, measured from t_s;
//                     the crossing out of the last excursion is interpolated;
//   overshoot_percent 100 · max(0, (peak − y_final)·sign Δ) / |Δ|;
//   peak, peak_time   the extreme y in the direction of Δ after t_s, and its time from t_s;
//   steady_state_error r_final − y_final (r_final the last reference sample);
//   iae, ise, itae    ∫|e|, ∫e², ∫(t − t_s)|e| dt over [t_s, t_end], e = r − y, trapezoidal rule;
//   max_abs_input     max |u| (NaN when u is not given);
//   saturated_fraction fraction of samples with |u| ≥ u_max (NaN when u or u_max is not given);
//   hold_input_stddev σ of u over the second half of the samples (the hold after the step: what the
//                     actuator sees at standstill, as tune.hpp's hold figures; NaN without u);
//   hold_input_total_variation Σ|u_i − u_{i−1}| over that half divided by its duration [in/s].
// A response that never rises (|Δ| ≤ 1e-9·max(1, |step|)) or never enters/settles in the band gives
// NaN for the affected figures and a reason in `notes`, never an invented number.
//   |step| is the larger of |r_final − y_init| and |r_final − r_0|. "Settled for good" needs the output
//   inside the band over the whole final-value window: a response that still leaves the band within the
//   last 5 % has not settled in this record (its settling time would only say where the log ends).
#pragma once

#include <limits>
#include <span>
#include <string>
#include <vector>

namespace motortune {

struct StepMetricsOptions {
  double settling_band = 0.02;   ///< settling band, fraction of |Δ| [-]
  double rise_low = 0.1;         ///< rise-time lower level, fraction of Δ [-]
  double rise_high = 0.9;        ///< rise-time upper level, fraction of Δ [-]
  double final_fraction = 0.05;  ///< trailing fraction of samples averaged for y_final [-]
  double u_max = std::numeric_limits<double>::infinity();  ///< input limit for saturated_fraction [in]
};

struct StepMetrics {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double step_time = kNaN;            ///< t_s, instant the reference steps [s]
  double initial_value = kNaN;        ///< y_init [out]
  double final_value = kNaN;          ///< y_final [out]
  double reference_final = kNaN;      ///< r at the last sample [out]
  double rise_time = kNaN;            ///< 10→90 % rise time [s]
  double settling_time = kNaN;        ///< 2 % settling time from t_s [s]
  double overshoot_percent = kNaN;    ///< overshoot [% of Δ]
  double peak = kNaN;                 ///< extreme output in the step direction [out]
  double peak_time = kNaN;            ///< time of the peak from t_s [s]
  double steady_state_error = kNaN;   ///< r_final − y_final [out]
  double iae = kNaN;                  ///< ∫|e| dt [out·s]
  double ise = kNaN;                  ///< ∫e² dt [out²·s]
  double itae = kNaN;                 ///< ∫(t − t_s)|e| dt [out·s²]
  double max_abs_input = kNaN;        ///< max |u| [in]
  double saturated_fraction = kNaN;   ///< fraction of samples at the input limit [-]
  double hold_input_stddev = kNaN;    ///< σ of u over the second half of the samples [in]
  double hold_input_total_variation = kNaN;  ///< Σ|Δu| per second over the second half [in/s]
  std::vector<std::string> notes;     ///< why a figure is NaN (e.g. "never settles within 2 %")
};

/// Computes the metrics. `input` may be empty. Throws InvalidArgument when the spans differ in length,
/// hold fewer than 3 samples, time is not strictly increasing, or any value is not finite.
StepMetrics step_metrics(std::span<const double> time, std::span<const double> reference,
                         std::span<const double> output, std::span<const double> input = {},
                         const StepMetricsOptions& options = {});

}  // namespace motortune
