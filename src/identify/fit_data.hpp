// Identification stage "fit data": the experiments checked, windowed and cut into shooting segments.
//
// In:  the experiments and the options.  Out: FitData — per experiment the windowed samples, the
// median sampling interval, and (make_segments) the shooting segments of a horizon. The input delay is
// not applied to the data: every consumer reads the delayed input through Series::input(k, delay) or
// walks it with DelayedInput, the one place where the delay shifts the input.
//
// Sampling. Time stamps need not be uniform: every stage works on the real intervals, and the input
// is the zero-order hold of the logged rows, u(t) = u_j on [t_j, t_{j+1}). The input delay d is in
// seconds: the plant is driven by u(t − d), which changes between rows where t_j + d falls inside an
// interval — DelayedInput splits the interval there (a breakpoint within kBreakTolerance of an interval
// of a row time is that row time, so a uniform log at a delay of whole intervals integrates exactly as
// one piece per interval). The delay search steps by the median row interval (delay_step).
//
// Gaps. A segment is split only at a real gap: an interval longer than
//     gap(τ) = max(kGapTau · τ, kGapFactor · median interval)
// (τ the time constant: of the initial guess for the final segments, a fifth of the provisional
// horizon before it). The exact integrator carries the state across any held interval, so a
// non-uniform log (an Arduino's 0.23 ms at rest and 7–15 ms at speed) is one stretch; only an interval
// long against the plant's own memory — where an unlogged change of the input would go unseen — starts
// a new segment.
//
// Held samples. A sensor that refreshes slower than the rows are logged repeats its value (runs of
// identical values ended by jumps of many quanta: detect_refresh_period, measurement_model.hpp, the
// same test the measurement section uses). Then the fit uses the fresh samples only: the row where
// the value changed, at that row's time (the sensor's value of its refresh, which happened at most one
// row interval earlier, on average half of one: that lag enters the fitted delay), and while the value
// stays, one row per refresh period (a refresh that read the same value, e.g. at rest). The input keeps
// every row. Repeats would count one measurement several times (σ too small, residuals coloured) and
// put its staircase into τ.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "motortune/format.hpp"
#include "motortune/identify_types.hpp"

namespace motortune::identification {

constexpr std::size_t kMinSamples = 20;        // per experiment, inside the fit window
constexpr double kGapFactor = 5.0;             // a gap is at least this many median intervals …
constexpr double kGapTau = 2.0;                // … and this many time constants (e^-2: 14 % memory left)
constexpr std::size_t kMinSegmentSamples = 4;
constexpr double kBreakTolerance = 1e-6;       // × the interval: a delayed input change this near a row time is at it

/// Samples [begin, end) of series `series`: one shooting segment with its own initial state.
struct Segment {
  std::size_t series = 0;
  std::size_t begin = 0;  ///< first sample
  std::size_t end = 0;    ///< one past the last sample
  std::size_t size() const { return end - begin; }
};

/// One experiment inside the fit window.
struct Series {
  const Experiment* source = nullptr;
  std::vector<double> t, u, y;  ///< the fitted samples: [s], the row's input [in], [out]
  std::vector<double> ti, ui;   ///< the input's timeline, every row in the window: [s], [in] (held)
  double tolerance = 0.0;       ///< kBreakTolerance × the median interval [s]
  std::vector<double> omega;    ///< velocity estimate [out/s] (the initial guess's filtered differences)
  /// Index of the input row in force at `time`: the last j with ti_j ≤ time (+ tolerance); 0 before.
  std::size_t input_index(double time) const;
  /// The input in force at sample k under a delay of `delay` seconds: u(t_k − d), zero-order hold
  /// (u_0 before the first row).
  double input(std::size_t k, double delay) const { return ui[input_index(t[k] - delay)]; }
};

/// Walks the delayed input u(t − d) over consecutive intervals [t_k, t_{k+1}] of a series as pieces of
/// constant input (allocation-free; the per-sample loops use it). start(t) first, then over(a, b, f)
/// for consecutive intervals: f(u, h) for each piece, in order, h summing to b − a.
struct DelayedInput {
  const double* ti = nullptr;
  const double* ui = nullptr;
  std::size_t n = 0;
  double delay = 0.0;      ///< [s]
  double tolerance = 0.0;  ///< [s]
  std::size_t j = 0;       ///< the input row in force

  DelayedInput(const Series& s, double delay_seconds, double start_time)
      : ti(s.ti.data()), ui(s.ui.data()), n(s.ti.size()), delay(delay_seconds), tolerance(s.tolerance),
        j(s.input_index(start_time - delay_seconds)) {}
  double current() const { return ui[j]; }
  template <typename Piece>
  void over(double a, double b, Piece&& piece) {
    double from = a;
    while (j + 1 < n && ti[j + 1] + delay < b - tolerance) {
      const double at = ti[j + 1] + delay;
      if (at > from + tolerance) {
        piece(ui[j], at - from);
        from = at;
      }
      ++j;
    }
    piece(ui[j], b - from);
    while (j + 1 < n && ti[j + 1] + delay <= b + tolerance) ++j;  // (a change at b starts the next interval)
  }
};

struct FitData {
  std::vector<Series> series;
  std::vector<Segment> segments;  ///< the shooting segments (make_segments)
  double sample_time = 0.0;       ///< median row interval [s] (the delay search's step)
  double fit_interval = 0.0;      ///< median interval of the fitted samples [s] (= sample_time unless held)
  double horizon = 0.0;           ///< the segments' horizon [s]
  std::size_t gaps = 0;           ///< intervals that split a segment as gaps (make_segments)
  double gap_threshold = 0.0;     ///< … longer than this [s]
  double refresh_period = 0.0;    ///< held samples' refresh period [s]; 0 = not held
  std::size_t rows = 0;           ///< rows in the window, all series
  std::size_t samples() const {
    std::size_t n = 0;
    for (const Segment& s : segments) n += s.size();
    return n;
  }
};

/// Throws InvalidArgument naming the first option out of its domain.
void validate_options(const IdentifyOptions& options);

/// A time column within kGridTolerance of a uniform grid (every interval within that fraction of the
/// mean interval) is that grid: t_k = t_0 + k·h, h the mean interval to 9 significant digits. So the
/// formatting of the time stamps cannot move a result (the same 2 ms data written as %.3f decimals
/// moved τ by 9 %: the rounding of the intervals decided where segments and sub-steps begin). Returns
/// whether it snapped.
constexpr double kGridTolerance = 1e-3;
bool snap_to_grid(std::vector<double>& t);

/// Checks (check_experiment) and windows the experiments, snaps a nearly uniform time column to its
/// grid (snap_to_grid), keeps the fresh samples of a held sensor (see the header); throws DataError
/// when one has fewer than kMinSamples samples in the window. No segments yet. The result points into
/// `experiments` (Series::source, for messages): they must outlive it.
FitData prepare(const std::vector<Experiment>& experiments, const IdentifyOptions& options);

/// The interval that splits a segment as a gap [s]: max(kGapTau · τ, kGapFactor · fit_interval).
double gap_interval(const FitData& data, double tau);

/// Cuts every series into segments of `horizon` seconds, also at gaps (gap_interval at `tau`) (a
/// remnant shorter than kMinSegmentSamples joins its predecessor; none shorter than half a horizon at
/// the end). `gaps` (optional) counts the gaps. Throws DataError when no stretch is long enough.
std::vector<Segment> make_segments(const FitData& data, double horizon, double tau, std::size_t* gaps = nullptr);
/// The same, stored in `data` with the horizon and the gap count.
void set_segments(FitData& data, double horizon, double tau);

/// The range of the input over all series.
struct InputRange {
  double lo = 0.0, hi = 0.0;  ///< [in]
  double scale() const;       ///< max(|lo|, |hi|)
};
InputRange input_range(const FitData& data);

/// Throws DataError when the input never changes and the model has friction or an offset (then only
/// K·(u − offset − friction) is observed).
void check_input_varies(const FitData& data, const InputRange& range, const IdentifyOptions& options);

// Helpers shared by the stages.
double median(std::vector<double> v);
double quantile_abs(const std::vector<double>& v, double q);
std::string column_name(const char* what, std::size_t column);

}  // namespace motortune::identification
