// Identification stages "problem" and "delay search with the coarse fit".
//
// shooting_problem — In: the fit data on its final segments, the options, the initial guess.
//   Out: the ShootingProblem of the final stage (ε, sub-step, bounds, the stuck-state prior), at the
//   guess's delay, smooth model.
// search_delay — In: that problem, the guess, the delay range. Out: CoarseFit — the smooth fit at 3ε
//   (on a long log on a stratified subset of the segments) at the delay found, and that subset.
//   Method: hill climb over whole steps of the median row interval (delay_step; seconds, not rows:
//   on a non-uniform log a step is no whole number of intervals) from the guess's delay (probes of kProbeIterations warm
//   iterations, followed only while they lower the cost), then the shortest delay whose cost is within
//   kDelayPreference of the lowest (in closed loop the delay trades off against K and τ along a nearly
//   flat valley; a real delay gains far more per sample).
#pragma once

#include <cstddef>
#include <vector>

#include "initial_guess.hpp"
#include "shooting_fit.hpp"

namespace motortune::identification {

/// The shooting horizon of the fit [s]: options.horizon, or 5 τ within [max(0.2, 20 Ts), 1] s.
double fit_horizon(const IdentifyOptions& options, double tau, double sample_time);

ShootingProblem shooting_problem(const FitData& data, const IdentifyOptions& options, const InitialGuess& guess);

/// Every segment index of the stratified subset (about kCoarseSamples samples; all on a short log):
/// every r-th segment in the order of their mean velocity, so that both directions and all speeds keep
/// their proportions (every r-th in time order aliased with a periodic excitation).
std::vector<std::size_t> coarse_subset(const FitData& data, const std::vector<Segment>& segments);

struct CoarseFit {
  Fit fit;                          ///< on the subset's segments
  double delay = 0.0;               ///< [s]
  int delay_index = 0;              ///< the delay in steps of delay_step
  int iterations = 0;               ///< all probes and fits together
  std::vector<std::size_t> subset;  ///< indices into the problem's segments
};

CoarseFit search_delay(const ShootingProblem& problem, const InitialGuess& guess, const DelayRange& delays,
                       int max_iterations);

}  // namespace motortune::identification
