// motortune report — the sampling as identify saw it (model.json "sampling", issue 15): the median row
// interval, the range, the held-sample refresh period, the gaps and a histogram of the intervals. A log
// taken against micros() is 0.2 ms apart at rest and 15 ms apart at speed: one "sample time" misleads.
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "report_internal.hpp"

namespace motortune::report::detail {

void sampling_table(Html& h, const Inputs& in, const io::Units& u) {
  if (!in.model_sections.sampling) return;
  const SamplingSummary& s = *in.model_sections.sampling;
  // Intervals print in ms when the time unit is seconds (robot logs sample at 0.1..50 ms).
  const bool ms = u.time == "s";
  const double scale = ms ? 1e3 : 1.0;
  const std::string unit = ms ? "ms" : escape(u.time);
  const auto interval = [&](double v) { return num(v * scale, 4) + " " + unit; };
  const std::size_t intervals = std::accumulate(s.histogram_counts.begin(), s.histogram_counts.end(), std::size_t{0});
  const bool uniform = s.max_interval <= 1.01 * s.min_interval;
  std::vector<std::vector<std::string>> rows = {
      {"rows fitted (inside the fit window)", std::to_string(s.rows) +
                                                  (s.fitted_samples != s.rows ? " rows, " + std::to_string(s.fitted_samples) + " fresh samples fitted" : "")},
      {"median interval", interval(s.median_interval) + (s.median_interval > 0 ? " (" + num(1.0 / s.median_interval, 4) + " Hz)" : "")},
      {"range (shortest – longest)", interval(s.min_interval) + " – " + interval(s.max_interval) + (uniform ? " (uniform)" : " (non-uniform)")},
      {"held samples: refresh period", std::isnan(s.refresh_period) ? "none (every row a fresh sample)" : interval(s.refresh_period)},
      {"gaps (intervals over " + (s.gap_threshold > 0 ? interval(s.gap_threshold) : std::string("the gap rule")) + ")",
       std::to_string(s.gaps) + (s.gaps > 0 ? " (each starts a new shooting segment)" : "")}};
  h.p("Sampling as the fit saw it (<code>sampling</code> in the model file): the fit integrates over each actual "
      "interval, holding the input from row to row.");
  h.raw(table({"sampling", "value"}, rows));
  if (s.histogram_counts.empty() || s.histogram_edges.size() != s.histogram_counts.size() + 1) return;
  Plot p;
  p.title = "Row intervals: " + std::to_string(intervals) + " intervals in " + std::to_string(s.histogram_counts.size()) +
            (s.histogram_counts.size() == 1 ? " bin" : " log-spaced bins");
  p.x_label = "interval [" + std::string(ms ? "ms" : u.time) + "]";
  p.y_label = "intervals [-]";
  Bars bars{{}, {}, "intervals per bin", "#0072B2"};
  for (const double e : s.histogram_edges) bars.edges.push_back(e * scale);
  for (const std::size_t c : s.histogram_counts) bars.heights.push_back(static_cast<double>(c));
  if (uniform) {  // one bin: drawn ±10 % around the median, so the axis shows the interval itself
    const double e = s.median_interval > 0 ? s.median_interval * scale : 1.0;
    bars.edges = {0.9 * e, 1.1 * e};
    bars.heights = {static_cast<double>(intervals)};
  }
  p.log_x = bars.edges.front() > 0 && bars.edges.back() > 3.0 * bars.edges.front();
  if (p.log_x) {  // the bins' own span, not out to whole decades
    p.x_min = bars.edges.front() / 1.25;
    p.x_max = bars.edges.back() * 1.25;
  }
  p.bars.push_back(bars);
  if (s.median_interval > 0) p.vlines.push_back({s.median_interval * scale, "median " + interval(s.median_interval), "#D55E00"});
  if (!std::isnan(s.refresh_period) && s.refresh_period * scale >= bars.edges.front() && s.refresh_period * scale <= bars.edges.back())
    p.vlines.push_back({s.refresh_period * scale, "refresh " + interval(s.refresh_period), "#009E73"});
  p.height = 220;
  h.raw(figure(p, "Histogram of the row intervals (<code>sampling.histogram</code>: bins log-spaced from the shortest to the "
                  "longest interval; one bin when the log is uniform)."));
}

}  // namespace motortune::report::detail
