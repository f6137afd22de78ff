#include "motortune/measurement_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "motortune/format.hpp"

namespace motortune {
namespace {

// σ of white noise on a smooth signal from its third differences: Δ³n has variance C(6,3)σ² = 20σ²,
// while the motion contributes its third derivative times Ts³, negligible but at the few samples where
// the drive steps — which trimming the largest 5 % ignores. A trimmed mean rather than a median: on a
// quantized log Δ³y takes only multiples of q, and a median would be one of them (σ in steps of
// 0.33 q); a mean of them is not. For |d| ~ half-normal(σ_d) cut at its 95th percentile (1.96 σ_d),
// E|d| = σ_d·√(2/π)·(1 − e^{−1.96²/2})/0.95 = 0.7169 σ_d. NaN: too few samples.
double third_difference_noise(const std::vector<const std::vector<double>*>& outputs, bool fresh_only) {
  std::vector<double> magnitudes;
  std::vector<double> fresh;
  for (const std::vector<double>* y : outputs) {
    if (fresh_only) {
      // The first sample of each run of identical values: what the sensor delivered, once.
      fresh.clear();
      for (std::size_t k = 0; k < y->size(); ++k)
        if (k == 0 || (*y)[k] != (*y)[k - 1]) fresh.push_back((*y)[k]);
    }
    const std::vector<double>& v = fresh_only ? fresh : *y;
    for (std::size_t k = 3; k < v.size(); ++k) {
      const double d = v[k] - 3.0 * v[k - 1] + 3.0 * v[k - 2] - v[k - 3];
      if (std::isfinite(d)) magnitudes.push_back(std::fabs(d));
    }
  }
  if (magnitudes.size() < 20) return std::numeric_limits<double>::quiet_NaN();
  constexpr double kKept = 0.95;
  constexpr double kTrimmedMeanToSigma = 1.0 / 0.71689;  // see above
  const auto cut = magnitudes.begin() + static_cast<std::ptrdiff_t>(kKept * static_cast<double>(magnitudes.size()));
  std::nth_element(magnitudes.begin(), cut, magnitudes.end());
  double sum = 0.0;
  for (auto it = magnitudes.begin(); it != cut; ++it) sum += *it;
  const double mean = sum / static_cast<double>(cut - magnitudes.begin());
  return mean * kTrimmedMeanToSigma / std::sqrt(20.0);
}

double median_of(std::vector<double> values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace

double detect_refresh_period(const std::vector<const std::vector<double>*>& outputs,
                             const std::vector<const std::vector<double>*>& times, double quantum) {
  constexpr double kMotionQuanta = 4.0;     // a change of the motion, not a count flickering
  constexpr std::size_t kMinChanges = 20;   // too few changes decide nothing
  constexpr double kHeldShare = 0.5;        // half the motion changes follow a repeated value
  constexpr double kRegularSpread = 0.25;   // a run within this fraction of the median is regular …
  constexpr double kRegularShare = 0.6;     // … and this share of the runs must be
  std::vector<double> runs, intervals;
  std::size_t held = 0;
  for (std::size_t e = 0; e < outputs.size() && e < times.size(); ++e) {
    const std::vector<double>& y = *outputs[e];
    const std::vector<double>& t = *times[e];
    if (t.size() != y.size()) continue;
    std::size_t run = 1;
    for (std::size_t k = 1; k < y.size(); ++k) {
      if (std::isfinite(t[k] - t[k - 1]) && t[k] > t[k - 1]) intervals.push_back(t[k] - t[k - 1]);
      if (!std::isfinite(y[k]) || !std::isfinite(y[k - 1])) {
        run = 1;
        continue;
      }
      if (y[k] == y[k - 1]) {
        ++run;
        continue;
      }
      if (std::fabs(y[k] - y[k - 1]) > kMotionQuanta * quantum) {
        runs.push_back(static_cast<double>(run));
        if (run >= 2) ++held;
      }
      run = 1;
    }
  }
  if (runs.size() < kMinChanges || intervals.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (static_cast<double>(held) < kHeldShare * static_cast<double>(runs.size()))
    return std::numeric_limits<double>::quiet_NaN();
  const double samples = median_of(runs);
  if (!(samples >= 2.0)) return std::numeric_limits<double>::quiet_NaN();
  // A refresh is regular: most runs are the median's length (± a quarter). A coarse encoder at low
  // speed repeats values too, but in runs of every length (shared gkeiel logs, 3.5° counts at 500 Hz:
  // 12 % and 38 % of the runs at the median, against 100 % for a sensor held every 4 rows).
  std::size_t regular = 0;
  for (double r : runs) regular += std::fabs(r - samples) <= kRegularSpread * samples ? 1 : 0;
  if (static_cast<double>(regular) < kRegularShare * static_cast<double>(runs.size()))
    return std::numeric_limits<double>::quiet_NaN();
  return samples * median_of(intervals);
}

MeasurementModel estimate_measurement(const std::vector<const std::vector<double>*>& outputs,
                                      double residual_stddev, const MeasurementOverrides& overrides,
                                      const std::vector<const std::vector<double>*>& times) {
  MeasurementModel m;
  if (!std::isnan(overrides.counts_per_unit)) {
    m.counts_per_unit = overrides.counts_per_unit > 0.0 ? overrides.counts_per_unit : 0.0;
    m.quantum = m.counts_per_unit > 0.0 ? 1.0 / m.counts_per_unit : 0.0;
    m.quantum_method = "given (--counts-per-unit)";
  } else {
    std::vector<double> pooled;
    std::size_t total = 0;
    for (const std::vector<double>* y : outputs) total += y->size();
    pooled.reserve(total);
    for (const std::vector<double>* y : outputs) pooled.insert(pooled.end(), y->begin(), y->end());
    const QuantumEstimate q = detect_quantum(pooled);
    if (q.found) {
      m.quantum = q.quantum;
      m.counts_per_unit = q.counts_per_unit;
    }
    m.quantum_method = q.method;
  }
  m.refresh_period = detect_refresh_period(outputs, times, m.quantum);
  const bool held = std::isfinite(m.refresh_period);
  if (!std::isnan(overrides.noise_stddev)) {
    m.noise_stddev = overrides.noise_stddev;
    m.noise_method = "given (--noise)";
  } else {
    // The log itself, not the fit: the fit's residual also holds what the model misses (lag, stiction,
    // a wrong friction law), which is no sensor noise. The residual only caps the estimate.
    const double differences = third_difference_noise(outputs, held);
    const bool have_residual = std::isfinite(residual_stddev) && residual_stddev >= 0.0;
    const double cap = have_residual ? noise_before_quantization(residual_stddev, m.quantum) : 0.0;
    if (std::isfinite(differences) && (!have_residual || differences <= cap)) {
      m.noise_stddev = differences;
      m.noise_method =
          "the log's third differences (trimmed-mean sigma " + format_number(differences, 4) + ")" +
          (held ? ", on the fresh samples only (held every " + format_number(m.refresh_period, 4) + " s)" : "");
    } else if (have_residual) {
      m.noise_stddev = std::isfinite(cap) ? cap : 0.0;
      m.noise_method = "the fit's residual sigma " + format_number(residual_stddev, 4) +
                       (m.quantum > 0.0 ? std::string(" less the quantization's q/sqrt(12)") : std::string()) +
                       " (below the log's third differences)";
    } else {
      m.noise_method = "unknown (no data)";
    }
  }
  return m;
}

}  // namespace motortune
