// Identification: the sampling summary and the unit hints (sampling.hpp).
#include "sampling.hpp"

#include <algorithm>
#include <cmath>

namespace motortune::identification {

SamplingSummary sampling_summary(const FitData& data) {
  SamplingSummary out;
  std::vector<double> intervals;
  for (const Series& s : data.series) {
    out.fitted_samples += s.t.size();
    for (std::size_t k = 1; k < s.ti.size(); ++k) intervals.push_back(s.ti[k] - s.ti[k - 1]);
  }
  out.rows = data.rows;
  out.median_interval = data.sample_time;
  out.gap_threshold = data.segments.empty() ? 0.0 : data.gap_threshold;
  out.gaps = data.gaps;
  if (data.refresh_period > 0.0) out.refresh_period = data.refresh_period;
  if (intervals.empty()) return out;
  const auto [lo, hi] = std::minmax_element(intervals.begin(), intervals.end());
  out.min_interval = *lo;
  out.max_interval = *hi;
  // Log-spaced bins: an Arduino's 0.23 ms and 15 ms both get their own. A uniform log (range within
  // 1 %) is one bin.
  const int bins = *hi > 1.01 * *lo ? kHistogramBins : 1;
  const double a = std::log(*lo), b = std::log(*hi);
  for (int i = 0; i <= bins; ++i)
    out.histogram_edges.push_back(i == 0 ? *lo : i == bins ? *hi : std::exp(a + (b - a) * i / bins));
  out.histogram_counts.assign(static_cast<std::size_t>(bins), 0);
  for (double h : intervals) {
    int i = bins > 1 ? static_cast<int>((std::log(h) - a) / (b - a) * bins) : 0;
    i = std::clamp(i, 0, bins - 1);
    ++out.histogram_counts[static_cast<std::size_t>(i)];
  }
  return out;
}

namespace {

// The --time-scale that brings the median interval into [10 µs, 0.1 s] and τ into [1e-4, 10] s, or 0.
double time_scale_hint(double median, double tau) {
  for (double scale : {1e-3, 1e-6, 1e-9, 1e3}) {
    const double m = median * scale, t = tau * scale;
    if (m >= 1e-5 && m <= 0.1 && t >= 1e-4 && t <= 10.0) return scale;
  }
  return 0.0;
}

}  // namespace

void sampling_warnings(const FitData& data, IdentifyResult& result) {
  if (data.refresh_period > 0.0) {
    std::size_t fresh = 0;
    for (const Series& s : data.series) fresh += s.t.size();
    result.warnings.push_back(Warning{
        WarningKind::kHeldSamples,
        {},
        {{"refresh_period", data.refresh_period},
         {"row_interval", data.sample_time},
         {"rows", static_cast<double>(data.rows)},
         {"fresh_samples", static_cast<double>(fresh)}},
        "the output holds its value between refreshes (every " + format_number(data.refresh_period) +
            " s, logged every " + format_number(data.sample_time) + " s): fitted on the " + std::to_string(fresh) +
            " fresh samples of " + std::to_string(data.rows) +
            " rows only, each at the row where it appeared (its refresh came up to a row interval earlier: "
            "that lag is part of the fitted delay); the repeats would count one measurement several times"});
  }
  const double tau = result.plant.tau, median = data.sample_time;
  if (tau > kTauAbsurd || (tau < kTauTiny && median < 1e-6)) {
    const double scale = time_scale_hint(median, tau);
    std::string message = "tau = " + format_number(tau) + " s is implausible for a motor (median row interval " +
                          format_number(median) + " s)";
    if (scale > 0.0)
      message += ": is the time column in " +
                 std::string(scale == 1e-3 ? "ms" : scale == 1e-6 ? "µs" : scale == 1e-9 ? "ns" : "ks") +
                 "? --time-scale " + format_number(scale);
    else
      message += ": check the time column's unit (--time-scale)";
    result.warnings.push_back(Warning{WarningKind::kImplausibleUnits,
                                      {"tau"},
                                      {{"value", tau}, {"median_interval", median}, {"time_scale", scale}},
                                      message});
  }
}

}  // namespace motortune::identification
