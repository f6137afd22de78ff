// motortune I/O — what a log's timestamps say, told truthfully (issue 15): the median interval, the
// range and a histogram (Arduino logs taken against micros() are 0.23 ms apart at rest and 7–15 ms
// at speed: a "sample time" would mislead), plus two helpers the command line uses around identify:
// hints when fitted constants are absurd in the stated units, and the onset of motion for
// `--input-signal step:…,time=auto`.
// Thread safety: pure functions. Never throw (an empty or one-sample log gives an empty summary).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace motortune::io {

/// Statistics of the intervals Δt_k = t_{k+1} − t_k of one or several runs (intervals within a run only).
struct SamplingSummary {
  std::size_t samples = 0;     ///< samples in all runs [-]
  std::size_t intervals = 0;   ///< intervals counted [-]
  double median = 0.0;         ///< median interval [s]
  double min = 0.0;            ///< shortest interval [s]
  double max = 0.0;            ///< longest interval [s]
  double p05 = 0.0;            ///< 5th percentile [s]
  double p95 = 0.0;            ///< 95th percentile [s]
  bool uniform = false;        ///< 5th..95th percentiles within ±5 % of the median
  /// Histogram on log-spaced bins from min to max (kHistogramBins bins; one bin when min and max agree
  /// to 1e-9 relative, the rounding of uniform t_k):
  /// edges has bins + 1 entries [s], counts one per bin (the last bin includes max).
  std::vector<double> edges;
  std::vector<std::size_t> counts;
  /// One line for a report: "1200 samples, median 5 ms (200 Hz), range 0.2–28 ms, non-uniform".
  std::string description;
};

inline constexpr std::size_t kHistogramBins = 12;

/// The summary of several runs' time columns [s] (each strictly increasing).
SamplingSummary describe_sampling(const std::vector<const std::vector<double>*>& times);
SamplingSummary describe_sampling(const std::vector<double>& time);

/// What the fit found and in which units the user stated the log, for sanity_hints.
struct FitSanityInput {
  double K = 0.0;           ///< fitted gain [out/s per in]
  double tau = 0.0;         ///< fitted time constant [s]
  double duration = 0.0;    ///< longest run [s]
  double median_dt = 0.0;   ///< median sampling interval [s]
  double time_scale = 1.0;  ///< the --time-scale applied [s per time unit]
  std::string output_unit = "rad";  ///< the output's stated unit
};

/// Sentences such as "τ = 6.2e+05 s is longer than the log (6.3 s of time units?): is the time column
/// in µs? --time-scale 1e-6". Empty when nothing looks wrong. The rules, each from a unit slip seen in
/// practice: τ longer than the whole log, or a median interval ≥ 0.5 s (robot logs sample at 1 Hz or
/// faster): time in ms (median 0.5..200) or µs (above 200); τ shorter than a tenth of the median
/// interval with --time-scale ≠ 1: a scale applied twice; K above 1e4 out/s per in with a rad output:
/// counts or degrees (--output-scale 2*pi/CPR or pi/180).
std::vector<std::string> sanity_hints(const FitSanityInput& fit);

/// The instant a step input began, from an output at rest and then moving (a step log without an input
/// column). The rest band is the spread of the first quarter of the samples before the output first
/// leaves it by 5 % of its range; the first samples past the band at displacement d1 and past 4·d1
/// (t1, t2) are extrapolated back with the shape of a response from rest — parabolic for a position
/// (d ∝ (t − T)²), linear for a velocity (d ∝ t − T) — and the result clamped to [t_0, t1].
/// Returns NaN when the output never leaves the band (no motion) or the log has fewer than 3 samples.
double detect_motion_onset(const std::vector<double>& time, const std::vector<double>& output, bool position);

}  // namespace motortune::io
