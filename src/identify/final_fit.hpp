// Identification stage "final fit".
//
// In:  the problem on all segments (shooting_problem) and the coarse fit (search_delay).
// Out: FinalFit — the fit at the final ε with the exact integrator (the smooth model for stiction) on
//      all segments, at the coarse fit's delay, and the problem it was fitted on (for the covariance,
//      the consistency check and the figures).
// Method: the segments left out of the coarse subset start from the data's velocity; with the exact
// integrator a segment that starts at rest with a drive its friction holds starts exactly at rest
// (ω0 = 0, where it stays) when that explains it at least as well. When the final fit fails, the
// coarse fit is kept and `failed` says so.
#pragma once

#include <string>

#include "delay_search.hpp"

namespace motortune::identification {

struct FinalFit {
  ShootingProblem problem;  ///< all segments, final ε, the integrator used, the delay
  Fit fit;
  int iterations = 0;       ///< all stages together
  bool failed = false;      ///< the final fit failed (numerical failure): `fit` is the coarse fit
  std::string failure;      ///< its optimizer message
};

FinalFit final_fit(const ShootingProblem& problem, const CoarseFit& coarse, int max_iterations);

/// The result's status: failed when the final fit failed (never the coarse fit's "converged"),
/// else the final fit's termination.
IdentifyStatus fit_status(const FinalFit& final);

}  // namespace motortune::identification
