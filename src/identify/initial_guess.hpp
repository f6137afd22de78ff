// Identification stage "initial guess", with nothing from the user.
//
// In:  the fit data on provisional segments, the options, the delay range.
// Out: InitialGuess — parameters, delay and their simulated cost, the filter span and the velocity
//      estimate it came from.
// Method: ω = K ū − τ ω' − K Vc sign ω − K·offset by linear least squares over the moving samples, on
// differences filtered over ±m samples (ū: the delayed input averaged over the same window). Each
// filter span m, and then each delay of the range at the best span, is judged by the cost of the exact
// model simulated on the provisional segments from the data's velocity estimate (shooting_cost).
#pragma once

#include <cstddef>
#include <vector>

#include "fit_data.hpp"
#include "parameters.hpp"

namespace motortune::identification {

/// Velocity and acceleration estimates per series (filtered differences), and the scale of the motion.
struct Derivatives {
  std::vector<std::vector<double>> omega, accel;  ///< [out/s], [out/s²]
  double velocity_scale = 1.0;  ///< 90th percentile of |ω| over the samples that move [out/s]
};

/// Centered difference of v over ±m samples with the real intervals (one-sided at the ends).
std::vector<double> central_difference(const std::vector<double>& t, const std::vector<double>& v, std::size_t m);
std::vector<double> moving_average(const std::vector<double>& v, std::size_t m);
Derivatives differences(const FitData& data, OutputKind kind, std::size_t m);

/// The least-squares guess at filter span m and delay `delay`; false when the regression is singular
/// (too little motion) or K = 0. Not yet projected onto the model's domain (clamp_guess).
bool linear_guess(const FitData& data, const Derivatives& der, const IdentifyOptions& options, std::size_t m,
                  double delay, PlantParameters& p);
/// The same on the delayed input's prefix sums (delayed_input_prefix at that delay), to share them
/// between spans.
bool linear_guess(const FitData& data, const Derivatives& der, const IdentifyOptions& options, std::size_t m,
                  const std::vector<std::vector<double>>& input_prefix, PlantParameters& p);

/// Per series the prefix sums of the delayed input u(t_k − delay) (Series::input) over the fitted
/// samples: element k + 1 is the sum over samples 0..k.
std::vector<std::vector<double>> delayed_input_prefix(const FitData& data, double delay);

/// Projects a raw guess onto the model's domain (τ within [2 Ts, max(4 Ts, span)], friction ≥ 0, …).
void clamp_guess(PlantParameters& p, const IdentifyOptions& options, double sample_time, double span);

/// Σ (ŷ − y)² of the exact model over data.segments, each started from der's velocity estimate: the
/// cheap criterion that ranks candidates (∞ for a non-physical or non-finite p).
double shooting_cost(const FitData& data, const Derivatives& der, double delay, const PlantParameters& p,
                     FrictionModel friction, OutputKind kind);

/// The step of the delay search [s]: the median row interval (the delay is u(t − i·step), i whole,
/// which need not be a whole number of intervals where the sampling is not uniform).
double delay_step(const FitData& data);

/// The delays a fit may take [steps of delay_step]: the fixed one, or 0..max_delay_samples.
struct DelayRange {
  int min = 0, max = 0;
};
DelayRange delay_range(const IdentifyOptions& options);

struct InitialGuess {
  PlantParameters p;
  double delay = 0.0;     ///< [s]
  int delay_index = 0;    ///< the delay in steps of the median row interval
  double cost = 0.0;      ///< shooting_cost of p at delay on the provisional segments
  std::size_t span = 0;   ///< the filter half-width m [samples]
  Derivatives derivatives;
};

/// Throws DataError when no span gives a guess (no motion to regress on, or a negative gain).
InitialGuess initial_guess(const FitData& data, const IdentifyOptions& options, const DelayRange& delays);

/// The provisional horizon the guess is judged on [s]: options.horizon, or max(0.5, 20 Ts).
double guess_horizon(const IdentifyOptions& options, double sample_time);

}  // namespace motortune::identification
