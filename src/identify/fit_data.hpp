// Identification stage "fit data": the experiments checked, windowed and cut into shooting segments.
//
// In:  the experiments and the options.  Out: FitData — per experiment the windowed samples, the
// median sampling interval, and (make_segments) the shooting segments of a horizon. The input delay is
// not applied to the data: every consumer reads the delayed input through Series::input(k, delay), the
// one place where the delay shifts the input.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "motortune/identify_types.hpp"

namespace motortune::identification {

constexpr std::size_t kMinSamples = 20;        // per experiment, inside the fit window
constexpr double kGapFactor = 5.0;             // an interval this many medians long splits a segment
constexpr std::size_t kMinSegmentSamples = 4;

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
  std::vector<double> t, u, y;  ///< [s], [in], [out]
  std::vector<double> omega;    ///< velocity estimate [out/s] (the initial guess's filtered differences)
  /// The input applied at sample k under a delay of `delay` samples: u_{k−d} (u_0 before the first).
  double input(std::size_t k, int delay) const {
    const auto d = static_cast<std::size_t>(delay);
    return u[k >= d ? k - d : 0];
  }
};

struct FitData {
  std::vector<Series> series;
  std::vector<Segment> segments;  ///< the shooting segments (make_segments)
  double sample_time = 0.0;       ///< median sampling interval [s]
  double horizon = 0.0;           ///< the segments' horizon [s]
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
/// grid (snap_to_grid); throws DataError when one has fewer than kMinSamples samples in the window.
/// No segments yet.
FitData prepare(const std::vector<Experiment>& experiments, const IdentifyOptions& options);

/// Cuts every series into segments of `horizon` seconds, also at gaps longer than kGapFactor median
/// intervals (a remnant shorter than kMinSegmentSamples joins its predecessor; none shorter than half a
/// horizon at the end). Throws DataError when no stretch is long enough.
std::vector<Segment> make_segments(const FitData& data, double horizon);
/// The same, stored in `data` with the horizon.
void set_segments(FitData& data, double horizon);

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
std::string format_number(double value);  ///< %.6g
std::string format_significant(double value, int digits);  ///< %.*g
double median(std::vector<double> v);
double quantile_abs(const std::vector<double>& v, double q);
std::string column_name(const char* what, std::size_t column);

}  // namespace motortune::identification
