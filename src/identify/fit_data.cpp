// Identification stage "fit data" (fit_data.hpp), and the public check_experiment.
#include "fit_data.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "motortune/error.hpp"
#include "motortune/identify.hpp"
#include "motortune/identify_fields.hpp"
#include "motortune/measurement.hpp"
#include "motortune/measurement_model.hpp"

namespace motortune {
namespace identification {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double quantile_abs(const std::vector<double>& v, double q) {
  std::vector<double> a;
  a.reserve(v.size());
  for (double x : v) a.push_back(std::fabs(x));
  if (a.empty()) return 0.0;
  const auto index = static_cast<std::size_t>(q * static_cast<double>(a.size() - 1));
  std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(index), a.end());
  return a[index];
}

std::string column_name(const char* what, std::size_t column) {
  return column > 0 ? std::string(what) + " (column " + std::to_string(column) + ")" : std::string(what);
}

namespace {
// "SOURCE:LINE:COLUMN" of sample i in column `column` of an experiment.
std::string where(const Experiment& e, std::size_t i, std::size_t column) {
  std::string s = e.source;
  if (!e.line.empty() && i < e.line.size()) {
    s += ":" + std::to_string(e.line[i]);
    if (column > 0) s += ":" + std::to_string(column);
  } else {
    s += ": sample " + std::to_string(i + 1);
  }
  return s;
}
}  // namespace

void validate_options(const IdentifyOptions& o) {
  // Each option's own domain, from the field table (the same check as the flags').
  for (const IdentifyField& field : identify_fields())
    if (const std::string problem = field_problem(field, get_field(field, o)); !problem.empty())
      throw InvalidArgument(std::string(field.key) + " " + problem);
  if (std::isnan(o.window_start) || std::isnan(o.window_end) || !(o.window_start < o.window_end))
    throw InvalidArgument("fit window: start must be before end");
}

bool snap_to_grid(std::vector<double>& t) {
  const std::size_t n = t.size();
  if (n < 3) return false;
  const double mean = (t.back() - t.front()) / static_cast<double>(n - 1);
  if (!(mean > 0.0)) return false;
  for (std::size_t k = 1; k < n; ++k)
    if (!(std::fabs((t[k] - t[k - 1]) - mean) <= kGridTolerance * mean)) return false;
  // The grid's interval to 9 significant digits: the same for any formatting of the same instants
  // (their rounding moves the mean interval by far less than that), and within 1e-9 of the truth.
  const double scale = std::pow(10.0, 8.0 - std::floor(std::log10(mean)));
  const double h = std::round(mean * scale) / scale;
  const double t0 = t.front();
  for (std::size_t k = 0; k < n; ++k) t[k] = t0 + static_cast<double>(k) * h;
  return true;
}

std::size_t Series::input_index(double time) const {
  // (upper_bound: the first row after time + tolerance; the one before it is in force.)
  const auto after = std::upper_bound(ti.begin(), ti.end(), time + tolerance);
  return after == ti.begin() ? 0 : static_cast<std::size_t>(after - ti.begin()) - 1;
}

namespace {

// The fresh samples of a held series (see fit_data.hpp): the rows where the value changed, and while
// it stays one row per refresh period. `slack` [s]: half a row interval.
void keep_fresh(Series& s, double period, double slack) {
  std::vector<double> t, u, y;
  double kept = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    if (k == 0 || s.y[k] != s.y[k - 1] || s.t[k] - kept >= period - slack) {
      t.push_back(s.t[k]);
      u.push_back(s.u[k]);
      y.push_back(s.y[k]);
      kept = s.t[k];
    }
  }
  s.t = std::move(t);
  s.u = std::move(u);
  s.y = std::move(y);
}

}  // namespace

FitData prepare(const std::vector<Experiment>& experiments, const IdentifyOptions& options) {
  FitData data;
  std::vector<double> intervals;
  for (const Experiment& e : experiments) {
    check_experiment(e, options.output_kind);
    Series s;
    s.source = &e;
    for (std::size_t k = 0; k < e.time.size(); ++k) {
      if (e.time[k] < options.window_start || e.time[k] > options.window_end) continue;
      s.t.push_back(e.time[k]);
      s.u.push_back(e.input[k]);
      s.y.push_back(e.output[k]);
    }
    if (s.t.size() < kMinSamples) {
      throw DataError(e.source + ": only " + std::to_string(s.t.size()) +
                      " samples inside the fit window; at least " + std::to_string(kMinSamples) +
                      " are needed");
    }
    snap_to_grid(s.t);
    for (std::size_t k = 1; k < s.t.size(); ++k) intervals.push_back(s.t[k] - s.t[k - 1]);
    data.rows += s.t.size();
    data.series.push_back(std::move(s));
  }
  data.sample_time = median(intervals);
  // Held samples: the same test as the measurement section's (all series as one sensor).
  std::vector<double> pooled;
  std::vector<const std::vector<double>*> outputs, times;
  for (const Series& s : data.series) {
    pooled.insert(pooled.end(), s.y.begin(), s.y.end());
    outputs.push_back(&s.y);
    times.push_back(&s.t);
  }
  const QuantumEstimate quantum = detect_quantum(pooled);
  const double period = detect_refresh_period(outputs, times, quantum.found ? quantum.quantum : 0.0);
  if (std::isfinite(period) && period > data.sample_time) data.refresh_period = period;
  std::vector<double> fit_intervals;
  for (Series& s : data.series) {
    s.ti = s.t;
    s.ui = s.u;
    s.tolerance = kBreakTolerance * data.sample_time;
    if (data.refresh_period > 0.0) keep_fresh(s, data.refresh_period, 0.5 * data.sample_time);
    if (s.t.size() < kMinSamples) {
      throw DataError(s.source->source + ": only " + std::to_string(s.t.size()) +
                      " fresh samples of the held output inside the fit window; at least " +
                      std::to_string(kMinSamples) + " are needed");
    }
    for (std::size_t k = 1; k < s.t.size(); ++k) fit_intervals.push_back(s.t[k] - s.t[k - 1]);
  }
  data.fit_interval = median(fit_intervals);
  return data;
}

double gap_interval(const FitData& data, double tau) {
  return std::max(kGapTau * tau, kGapFactor * data.fit_interval);
}

std::vector<Segment> make_segments(const FitData& data, double horizon, double tau, std::size_t* gaps) {
  std::vector<Segment> segments;
  const double gap = gap_interval(data, tau);
  if (gaps) *gaps = 0;
  for (std::size_t i = 0; i < data.series.size(); ++i) {
    const Series& s = data.series[i];
    std::size_t begin = 0;
    auto close = [&](std::size_t end) {
      if (end - begin >= kMinSegmentSamples) {
        segments.push_back(Segment{i, begin, end});
      } else if (!segments.empty() && segments.back().series == i && segments.back().end == begin) {
        segments.back().end = end;  // a short remnant joins its predecessor
      }
      begin = end;
    };
    for (std::size_t k = 1; k < s.t.size(); ++k) {
      if (s.t[k] - s.t[k - 1] > gap) {
        if (gaps) ++*gaps;
        close(k);
      } else if (s.t[k] - s.t[begin] >= horizon && s.t.back() - s.t[k] >= 0.5 * horizon) {
        close(k);  // (no remnant shorter than half a horizon at the end)
      }
    }
    close(s.t.size());
  }
  if (segments.empty())
    throw DataError(data.series.front().source->source +
                    ": no stretch of the log without sampling gaps is long enough to fit");
  return segments;
}

void set_segments(FitData& data, double horizon, double tau) {
  data.segments = make_segments(data, horizon, tau, &data.gaps);
  data.gap_threshold = gap_interval(data, tau);
  data.horizon = horizon;
}

double InputRange::scale() const { return std::max(std::fabs(lo), std::fabs(hi)); }

InputRange input_range(const FitData& data) {
  InputRange r{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const Series& s : data.series)
    for (double u : s.ui) r.lo = std::min(r.lo, u), r.hi = std::max(r.hi, u);
  return r;
}

void check_input_varies(const FitData& data, const InputRange& range, const IdentifyOptions& options) {
  const bool separable = options.friction == FrictionModel::kNone && !options.fit_offset;
  if (range.hi - range.lo <= 1e-12 * std::max(1.0, std::fabs(range.hi)) && !separable) {
    const Experiment& e = *data.series.front().source;
    throw DataError(e.source + ": the " + column_name("input", e.input_column) + " never changes (" +
                    format_number(range.lo) +
                    " throughout): with a constant input only K·(u − offset − friction) is observed, so "
                    "the gain K cannot be separated from the friction and the offset; record steps of "
                    "both polarities and several amplitudes (or fit with --friction none --no-offset)");
  }
}

}  // namespace identification

void check_experiment(const Experiment& e, OutputKind kind) {
  using identification::kMinSamples;
  const std::size_t n = e.time.size();
  if (e.input.size() != n || e.output.size() != n || (!e.line.empty() && e.line.size() != n))
    throw DataError(e.source + ": time, input and output columns have different lengths");
  if (n < kMinSamples) {
    throw DataError(e.source + ": too few samples (" + std::to_string(n) + "); at least " +
                    std::to_string(kMinSamples) + " are needed to fit the plant");
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(e.time[k]))
      throw DataError(identification::where(e, k, e.time_column) + ": time is not a finite number");
    if (!std::isfinite(e.input[k]))
      throw DataError(identification::where(e, k, e.input_column) + ": input is not a finite number");
    if (!std::isfinite(e.output[k]))
      throw DataError(identification::where(e, k, e.output_column) + ": output is not a finite number");
    if (k > 0 && !(e.time[k] > e.time[k - 1])) {
      throw DataError(identification::where(e, k, e.time_column) + ": time " + format_number(e.time[k]) +
                      " is not after the previous sample's " + format_number(e.time[k - 1]) +
                      "; time must be strictly increasing (several runs in one file: use --segment)");
    }
  }
  const auto [lo, hi] = std::minmax_element(e.output.begin(), e.output.end());
  if (*hi - *lo <= 1e-12 * std::max(1.0, std::fabs(*hi))) {
    throw DataError(e.source + ": the " + identification::column_name("output", e.output_column) +
                    " never changes (" + format_number(*lo) + " throughout): the " +
                    (kind == OutputKind::kPosition ? "motor never moved" : "velocity is constant") +
                    ", there is nothing to fit; check the column choice and that the motor was powered");
  }
}

}  // namespace motortune
