// Private to src/tune: what the evaluator, the spec rules and the scoring share. Pure numerics (no NLopt).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include "motortune/error.hpp"
#include "motortune/reference.hpp"
#include "motortune/tune.hpp"

namespace motortune::tune_detail {

constexpr double kTimeTolerance = 1e-9;          // [s] sample instants equal up to rounding
constexpr std::size_t kMaxSamples = 20'000'000;  // per run; a larger run is a typo
constexpr int kMaxRealizations = 64;
constexpr double kFinalFraction = 0.05;  // as metrics.hpp: y_final over the last 5 % of samples

inline void require(bool ok, const std::string& message) {
  if (!ok) throw InvalidArgument(message);
}

inline std::size_t sample_count(double duration, double Ts) {
  return static_cast<std::size_t>(std::floor(duration / Ts + kTimeTolerance)) + 1;
}

inline std::size_t final_count(std::size_t n) {
  const auto m = static_cast<std::size_t>(std::floor(kFinalFraction * static_cast<double>(n) + 1e-9));
  return std::max<std::size_t>(1, m);
}

// Linear interpolation of the instant y crosses `level` between (t0, y0) and (t0 + h, y1).
inline double crossing(double t0, double y0, double y1, double h, double level) {
  const double dy = y1 - y0;
  if (dy == 0.0) return t0;
  return t0 + h * (level - y0) / dy;
}

inline bool profile_run(const TuneSpec& spec) { return spec.reference.kind != MotionProfile::Kind::kNone; }

inline double move_duration(const TuneSpec& spec) {
  return profile_run(spec) && motion_profile_problem(spec.reference).empty() ? MotionPlan(spec.reference).duration()
                                                                           : 0.0;
}

/// One simulated step run as CandidateEvaluator::run_step stores it: the output and the controller's
/// output on the spec's grid, with what the figures are judged against. Arrays of n samples.
struct StepTrace {
  const double* y = nullptr;          ///< output y_k: angle, or velocity on a velocity loop [out]
  const double* u = nullptr;          ///< controller output u_k [in]
  const double* time = nullptr;       ///< t_k [s]
  const double* half_step = nullptr;  ///< trapezoid weights 0.5·(t_k − t_{k−1}), 0 at k = 0 [s]
  const double* reference = nullptr;  ///< r_k [out]
  std::size_t n = 0;                  ///< samples
  std::size_t move_samples = 0;       ///< samples of a profile's move (0: a step)
  double Ts = 0.0;                    ///< sample time [s]
  double step = 0.0;                  ///< set point (a profile: its distance) [out]
  double u_limit = 0.0;               ///< output limit [in]
  double hunting_threshold = 0.0;     ///< smallest swing counted as a reversal [out]
  double settling_band = 0.0;         ///< settling band, fraction of the step [-]
  double profile_band = 0.0;          ///< a profile's settling band around its distance [out]
  bool velocity_loop = false;         ///< y is a velocity: no hunting figures
  bool judge_tracking = false;        ///< the largest tracking error over the move is a figure
};

/// Every step figure of TuneMetrics read off one trace (rise, overshoot, settling, errors, effort,
/// the hold's input figures, hunting, tracking). Allocation-free. (step_figures.cpp)
void read_step_figures(const StepTrace& trace, TuneMetrics& m);

}  // namespace motortune::tune_detail
