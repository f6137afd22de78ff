#include "motortune/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <sstream>
#include <string>

#include "motortune/error.hpp"

namespace motortune {
namespace {

// |Δ| at or below this fraction of the step scale means the output did not move: relative metrics
// would divide rounding noise by rounding noise.
constexpr double kNoRiseFraction = 1e-9;

void require(bool ok, const std::string& message) {
  if (!ok) throw InvalidArgument(message);
}

std::string percent(double fraction) {
  std::ostringstream out;
  out << fraction * 100.0 << " %";
  return out.str();
}

void validate(std::span<const double> time, std::span<const double> reference,
              std::span<const double> output, std::span<const double> input,
              const StepMetricsOptions& options) {
  const std::size_t n = time.size();
  require(reference.size() == n && output.size() == n,
          "step metrics: time, reference and output must have the same length (here " +
              std::to_string(n) + ", " + std::to_string(reference.size()) + ", " +
              std::to_string(output.size()) + ")");
  require(input.empty() || input.size() == n,
          "step metrics: input must be empty or as long as time (here " + std::to_string(input.size()) +
              " vs " + std::to_string(n) + ")");
  require(n >= 3, "step metrics need at least 3 samples (here " + std::to_string(n) + ")");
  for (std::size_t i = 0; i < n; ++i) {
    require(std::isfinite(time[i]), "step metrics: time[" + std::to_string(i) + "] is not finite");
    require(std::isfinite(reference[i]),
            "step metrics: reference[" + std::to_string(i) + "] is not finite");
    require(std::isfinite(output[i]), "step metrics: output[" + std::to_string(i) + "] is not finite");
    if (!input.empty())
      require(std::isfinite(input[i]), "step metrics: input[" + std::to_string(i) + "] is not finite");
    if (i > 0)
      require(time[i] > time[i - 1], "step metrics: time must be strictly increasing (sample " +
                                         std::to_string(i) + " is not after sample " +
                                         std::to_string(i - 1) + ")");
  }
  require(options.settling_band > 0.0 && options.settling_band < 1.0,
          "step metrics: settling_band must be in (0, 1)");
  require(options.rise_low > 0.0 && options.rise_low < options.rise_high && options.rise_high <= 1.0,
          "step metrics: rise levels need 0 < rise_low < rise_high <= 1");
  require(options.final_fraction > 0.0 && options.final_fraction <= 1.0,
          "step metrics: final_fraction must be in (0, 1]");
  require(!std::isnan(options.u_max) && options.u_max > 0.0,
          "step metrics: u_max must be > 0 (infinity for no limit)");
}

// First time at or after sample `from` where the normalized response z = (y − y_init)/Δ reaches
// `level`, interpolated linearly between the samples around the crossing; NaN if it never does.
double first_crossing(std::span<const double> time, std::span<const double> output, std::size_t from,
                      double y_init, double delta, double level) {
  const auto normalized = [&](std::size_t i) { return (output[i] - y_init) / delta; };
  for (std::size_t i = from; i < time.size(); ++i) {
    const double z = normalized(i);
    if (z < level) continue;
    if (i == from) return time[i];
    const double z_before = normalized(i - 1);
    return time[i - 1] + (level - z_before) / (z - z_before) * (time[i] - time[i - 1]);
  }
  return StepMetrics::kNaN;
}

}  // namespace

StepMetrics step_metrics(std::span<const double> time, std::span<const double> reference,
                         std::span<const double> output, std::span<const double> input,
                         const StepMetricsOptions& options) {
  validate(time, reference, output, input, options);
  const std::size_t n = time.size();
  StepMetrics m;

  // Step instant: the first sample whose reference differs from r_0; a log whose reference never
  // changes (already stepped when the log starts) steps at t_0.
  std::size_t step = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (reference[i] != reference[0]) {
      step = i;
      break;
    }
  }
  const double t_step = time[step];
  m.step_time = t_step;
  m.initial_value = output[step];
  m.reference_final = reference[n - 1];

  // Final value: mean over the trailing final_fraction of the samples (at least one).
  const auto final_count = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::floor(options.final_fraction * static_cast<double>(n) + 1e-9)));
  const std::size_t final_begin = n - final_count;
  // Summed as deviations from the tail's first sample, so a motor stuck at one value (the usual end
  // of a run with friction) has exactly that value as y_final and no rounding-noise overshoot.
  const double anchor = output[final_begin];
  double deviation_sum = 0.0;
  for (std::size_t i = final_begin; i < n; ++i) deviation_sum += output[i] - anchor;
  m.final_value = anchor + deviation_sum / static_cast<double>(final_count);
  m.steady_state_error = m.reference_final - m.final_value;

  // Error integrals over [t_s, t_end], trapezoidal rule on |e|, e² and (t − t_s)|e|.
  double iae = 0.0, ise = 0.0, itae = 0.0;
  for (std::size_t i = step + 1; i < n; ++i) {
    const double h = time[i] - time[i - 1];
    const double e0 = std::fabs(reference[i - 1] - output[i - 1]);
    const double e1 = std::fabs(reference[i] - output[i]);
    iae += 0.5 * h * (e0 + e1);
    ise += 0.5 * h * (e0 * e0 + e1 * e1);
    itae += 0.5 * h * ((time[i - 1] - t_step) * e0 + (time[i] - t_step) * e1);
  }
  m.iae = iae;
  m.ise = ise;
  m.itae = itae;

  if (!input.empty()) {
    double max_abs = 0.0;
    std::size_t saturated = 0;
    for (const double u : input) {
      max_abs = std::max(max_abs, std::fabs(u));
      if (std::fabs(u) >= options.u_max) ++saturated;
    }
    m.max_abs_input = max_abs;
    if (std::isfinite(options.u_max))
      m.saturated_fraction = static_cast<double>(saturated) / static_cast<double>(n);
    // The hold: two passes (mean, then spread), so a large mean voltage costs no precision.
    const std::size_t hold = n / 2;
    double sum = 0.0, variation = 0.0;
    for (std::size_t i = hold; i < n; ++i) sum += input[i];
    const double mean = sum / static_cast<double>(n - hold);
    double square = 0.0;
    for (std::size_t i = hold; i < n; ++i) {
      square += (input[i] - mean) * (input[i] - mean);
      if (i > hold) variation += std::fabs(input[i] - input[i - 1]);
    }
    m.hold_input_stddev = std::sqrt(square / static_cast<double>(n - hold));
    const double duration = time[n - 1] - time[hold];
    m.hold_input_total_variation = duration > 0.0 ? variation / duration : StepMetrics::kNaN;
  }

  const double delta = m.final_value - m.initial_value;
  const double step_scale =
      std::max({1.0, std::fabs(m.reference_final - m.initial_value),
                std::fabs(m.reference_final - reference[0])});
  if (std::fabs(delta) <= kNoRiseFraction * step_scale) {
    std::ostringstream note;
    note << "never rises: the output changes by " << delta
         << " from the step to the final value, so rise time, settling time, overshoot and peak are "
            "undefined";
    m.notes.push_back(note.str());
    return m;
  }
  const double direction = delta > 0.0 ? 1.0 : -1.0;

  // Peak: the extreme output in the direction of Δ after the step (first occurrence).
  std::size_t peak_index = step;
  for (std::size_t i = step + 1; i < n; ++i) {
    if ((output[i] - output[peak_index]) * direction > 0.0) peak_index = i;
  }
  m.peak = output[peak_index];
  m.peak_time = time[peak_index] - t_step;
  m.overshoot_percent =
      100.0 * std::max(0.0, (m.peak - m.final_value) * direction) / std::fabs(delta);

  // Rise time: first crossings of the low and high levels.
  const double t_low = first_crossing(time, output, step, m.initial_value, delta, options.rise_low);
  const double t_high = first_crossing(time, output, step, m.initial_value, delta, options.rise_high);
  if (std::isnan(t_low) || std::isnan(t_high)) {
    m.notes.push_back("never reaches " + percent(std::isnan(t_low) ? options.rise_low : options.rise_high) +
                      " of the change after the step, so the rise time is undefined");
  } else {
    m.rise_time = t_high - t_low;
  }

  // Settling: the last sample outside the band. "For good" cannot be claimed when the output leaves
  // the band inside the trailing window that defines y_final: there the log ends before the response
  // is steady, and a settling time would be an artefact of where the record happens to stop.
  const double band = options.settling_band * std::fabs(delta);
  std::size_t last_outside = step;  // |y_s − y_final| = |Δ| > band, so the step sample is outside
  for (std::size_t i = n; i-- > step;) {
    if (std::fabs(output[i] - m.final_value) > band) {
      last_outside = i;
      break;
    }
  }
  if (last_outside + 1 >= n || last_outside >= final_begin) {
    m.notes.push_back("never settles within " + percent(options.settling_band) +
                      " of the change before the final " + percent(options.final_fraction) +
                      " of the log, so the settling time is undefined");
  } else {
    const std::size_t j = last_outside;
    const double edge = output[j] > m.final_value ? m.final_value + band : m.final_value - band;
    const double fraction = (output[j] - edge) / (output[j] - output[j + 1]);
    m.settling_time = time[j] + fraction * (time[j + 1] - time[j]) - t_step;
  }
  return m;
}

}  // namespace motortune
