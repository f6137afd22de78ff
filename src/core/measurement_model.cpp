#include "motortune/measurement_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>

namespace motortune {
namespace {

std::string format(const char* pattern, double value) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, pattern, value);
  return buffer;
}

// σ of white noise on a smooth signal from its third differences: Δ³n has variance C(6,3)σ² = 20σ²,
// while the motion contributes its third derivative times Ts³, negligible but at the few samples where
// the drive steps — which a median ignores. MAD/0.6745 is σ for Gaussian data. NaN: too few samples.
double third_difference_noise(const std::vector<const std::vector<double>*>& outputs) {
  std::vector<double> magnitudes;
  for (const std::vector<double>* y : outputs) {
    const std::vector<double>& v = *y;
    for (std::size_t k = 3; k < v.size(); ++k) {
      const double d = v[k] - 3.0 * v[k - 1] + 3.0 * v[k - 2] - v[k - 3];
      if (std::isfinite(d)) magnitudes.push_back(std::fabs(d));
    }
  }
  if (magnitudes.size() < 20) return std::numeric_limits<double>::quiet_NaN();
  const auto middle = magnitudes.begin() + static_cast<std::ptrdiff_t>(magnitudes.size() / 2);
  std::nth_element(magnitudes.begin(), middle, magnitudes.end());
  constexpr double kMadToSigma = 1.0 / 0.6744897501960817;  // 1/Φ⁻¹(3/4)
  return *middle * kMadToSigma / std::sqrt(20.0);
}

}  // namespace

MeasurementModel estimate_measurement(const std::vector<const std::vector<double>*>& outputs,
                                      double residual_stddev, const MeasurementOverrides& overrides) {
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
  if (!std::isnan(overrides.noise_stddev)) {
    m.noise_stddev = overrides.noise_stddev;
    m.noise_method = "given (--noise)";
  } else {
    // The log itself, not the fit: the fit's residual also holds what the model misses (lag, stiction,
    // a wrong friction law), which is no sensor noise. The residual only caps the estimate.
    const double differences = third_difference_noise(outputs);
    const bool have_residual = std::isfinite(residual_stddev) && residual_stddev >= 0.0;
    const double cap = have_residual ? noise_before_quantization(residual_stddev, m.quantum) : 0.0;
    if (std::isfinite(differences) && (!have_residual || differences <= cap)) {
      m.noise_stddev = differences;
      m.noise_method = format("the log's third differences (median-based sigma %.4g)", differences);
    } else if (have_residual) {
      m.noise_stddev = std::isfinite(cap) ? cap : 0.0;
      m.noise_method = format("the fit's residual sigma %.4g", residual_stddev) +
                       (m.quantum > 0.0 ? std::string(" less the quantization's q/sqrt(12)") : std::string()) +
                       " (below the log's third differences)";
    } else {
      m.noise_method = "unknown (no data)";
    }
  }
  return m;
}

}  // namespace motortune
