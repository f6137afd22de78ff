#include "motortune/io/sampling.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "motortune/format.hpp"

namespace motortune::io {
namespace {

constexpr double kUniformTolerance = 0.05;   // p05..p95 within ±5 % of the median: uniform
constexpr double kOnsetRangeFraction = 0.05;  // the output has surely moved once 5 % of its range away
constexpr double kOnsetRestFraction = 0.25;   // the first quarter of the time before that is at rest
constexpr double kOnsetQuanta = 8.0;          // first displacement used: ≥ 8 sensor steps (quantization ≤ 1/8)

std::string format_time(double seconds) {
  // Thresholds just below the unit, so that 0.99999999 ms (a rounded 1 ms interval) reads "1 ms".
  if (seconds >= 0.9995) return format_number(seconds, 3) + " s";
  if (seconds >= 0.9995e-3) return format_number(seconds * 1e3, 3) + " ms";
  return format_number(seconds * 1e6, 3) + " µs";
}

double quantile(const std::vector<double>& sorted, double p) {
  const double index = p * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(index));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (index - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

SamplingSummary describe_sampling(const std::vector<double>& time) { return describe_sampling({&time}); }

SamplingSummary describe_sampling(const std::vector<const std::vector<double>*>& times) {
  SamplingSummary s;
  std::vector<double> dt;
  for (const std::vector<double>* t : times) {
    if (t == nullptr) continue;
    s.samples += t->size();
    for (std::size_t k = 1; k < t->size(); ++k) {
      const double d = (*t)[k] - (*t)[k - 1];
      if (std::isfinite(d) && d > 0.0) dt.push_back(d);
    }
  }
  s.intervals = dt.size();
  if (dt.empty()) {
    s.description = std::to_string(s.samples) + " samples, no sampling interval";
    return s;
  }
  std::sort(dt.begin(), dt.end());
  s.min = dt.front();
  s.max = dt.back();
  s.median = quantile(dt, 0.5);
  s.p05 = quantile(dt, 0.05);
  s.p95 = quantile(dt, 0.95);
  s.uniform = s.p05 >= (1.0 - kUniformTolerance) * s.median && s.p95 <= (1.0 + kUniformTolerance) * s.median;
  constexpr double kSameInterval = 1e-9;  // relative: intervals equal up to the rounding of t_k
  const std::size_t bins = s.max > s.min * (1.0 + kSameInterval) ? kHistogramBins : 1;
  s.edges.resize(bins + 1);
  s.counts.assign(bins, 0);
  const double log_lo = std::log(s.min), log_hi = std::log(s.max);
  for (std::size_t b = 0; b <= bins; ++b)
    s.edges[b] = b == bins ? s.max : std::exp(log_lo + (log_hi - log_lo) * static_cast<double>(b) / static_cast<double>(bins));
  for (double d : dt) {
    const std::size_t b = bins == 1 ? 0
                              : static_cast<std::size_t>((std::log(d) - log_lo) / (log_hi - log_lo) *
                                                         static_cast<double>(bins));
    ++s.counts[std::min(b, bins - 1)];
  }
  s.description =
      std::to_string(s.samples) + " samples, median interval " + format_time(s.median) + " (" +
      format_number(1.0 / s.median, 4) + " Hz" + "), range " + format_time(s.min) + " to " + format_time(s.max) +
      (s.uniform ? ", uniform" : ", non-uniform (5-95 % " + format_time(s.p05) + " to " + format_time(s.p95) + ")");
  return s;
}

std::vector<std::string> sanity_hints(const FitSanityInput& fit) {
  std::vector<std::string> hints;
  const auto time_unit_hint = [&](const std::string& what) {
    // The median interval in the stated seconds tells which unit the column was in.
    if (fit.median_dt > 200.0)
      hints.push_back(what + ": is the time column in µs? --time-scale 1e-6");
    else if (fit.median_dt >= 0.5)
      hints.push_back(what + ": is the time column in ms? --time-scale 1e-3");
    else
      hints.push_back(what + ": check --time-scale (the time column must convert to seconds)");
  };
  const std::string tau = "τ = " + format_number(fit.tau, 2) + " s";
  if (std::isfinite(fit.tau) && fit.duration > 0.0 && fit.tau > fit.duration)
    time_unit_hint(tau + " is longer than the whole log (" + format_number(fit.duration, 2) + " s)");
  else if (fit.median_dt >= 0.5)
    time_unit_hint("the median sampling interval is " + format_number(fit.median_dt, 2) + " s");
  if (std::isfinite(fit.tau) && fit.median_dt > 0.0 && fit.tau < 0.1 * fit.median_dt && fit.time_scale != 1.0)
    hints.push_back(tau + " is a tenth of the sampling interval or less: is the time column already in seconds? "
                    "(--time-scale " + format_number(fit.time_scale, 2) + " is applied)");
  if (std::isfinite(fit.K) && std::fabs(fit.K) > 1e4 && fit.output_unit == "rad")
    hints.push_back("K = " + format_number(fit.K, 2) +
                    " rad/s per input unit is very large: is the output in encoder "
                    "counts or degrees? --output-scale 2*pi/COUNTS_PER_REV or --output-scale pi/180");
  return hints;
}

double detect_motion_onset(const std::vector<double>& time, const std::vector<double>& output, bool position) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = std::min(time.size(), output.size());
  if (n < 3) return nan;
  const double y0 = output[0];
  const auto [lo, hi] = std::minmax_element(output.begin(), output.begin() + static_cast<std::ptrdiff_t>(n));
  const double range = *hi - *lo;
  if (!(range > 0.0) || !std::isfinite(range)) return nan;
  std::size_t moved = 0;
  while (moved < n && std::fabs(output[moved] - y0) <= kOnsetRangeFraction * range) ++moved;
  if (moved >= n) return nan;
  const auto rest = std::max<std::size_t>(1, static_cast<std::size_t>(kOnsetRestFraction * static_cast<double>(moved)));
  double band = 0.0;
  for (std::size_t i = 0; i < rest; ++i) band = std::max(band, std::fabs(output[i] - y0));
  double quantum = std::numeric_limits<double>::infinity();  // smallest step of the sensor seen
  for (std::size_t i = 1; i < n; ++i) {
    const double step = std::fabs(output[i] - output[i - 1]);
    if (step > 0.0) quantum = std::min(quantum, step);
  }
  const double first = std::min(std::max(2.0 * band, kOnsetQuanta * quantum), kOnsetRangeFraction * range);
  std::size_t k1 = 0;
  while (k1 < n && std::fabs(output[k1] - y0) < first) ++k1;
  if (k1 >= n || k1 == 0) return nan;
  std::size_t k2 = k1 + 1;
  const double d1 = std::fabs(output[k1] - y0);
  while (k2 < n && std::fabs(output[k2] - y0) < 4.0 * d1) ++k2;
  const double t1 = time[k1];
  if (k2 >= n) return time[k1 - 1];
  const double d2 = std::fabs(output[k2] - y0), t2 = time[k2];
  double onset;
  if (position) {
    const double s1 = std::sqrt(d1), s2 = std::sqrt(d2);
    onset = (t1 * s2 - t2 * s1) / (s2 - s1);
  } else {
    onset = (t1 * d2 - t2 * d1) / (d2 - d1);
  }
  if (!std::isfinite(onset)) return time[k1 - 1];
  return std::clamp(onset, time[0], t1);
}

}  // namespace motortune::io
