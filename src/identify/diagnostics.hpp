// Identification stage "diagnostics": the typed warnings of a result and the static-friction probe.
//
// In:  the result so far (names, values, stddev, correlation, status), the final fit and its problem,
//      the covariance stage, the split-half disagreements, the input range and velocity scale.
// Out: IdentifyResult::warnings (identify_types.hpp), in a fixed order; for stiction the stddev of
//      "static" widened where the exact model fits as well over a range of it.
#pragma once

#include <vector>

#include "consistency.hpp"
#include "final_fit.hpp"

namespace motortune::identification {

constexpr double kCorrelationWarning = 0.99;

/// The covariance stage's warnings (no covariance; parameters not told apart).
void covariance_warnings(const Uncertainty& uncertainty, IdentifyResult& result);

/// Everything the fit itself shows: the halves, τ against the horizon, correlations, bounds (the
/// parameters', the delay's), static friction above the drive the motor moved under, excitation,
/// convergence (a failed final fit: kFinalFitFailed).
void fit_warnings(const FinalFit& final, const std::vector<HalfDisagreement>& halves, const InputRange& range,
                  const DelayRange& delays, double velocity_scale, IdentifyResult& result);

/// Static friction acts only through the stick test, at break-away: the exact model (at the fitted
/// states) is probed over Vs from Vc up; where it fits as well over a range wider than ±2 stddev, the
/// stddev is widened to a quarter of it and a kStaticUndetermined warning gives it.
void check_static_friction(IdentifyResult& result, const PlantModel& plant, const FitData& data, double delay,
                           const std::vector<double>& omega0, OutputKind kind, double sigma2);

}  // namespace motortune::identification
