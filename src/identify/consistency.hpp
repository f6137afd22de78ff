// Identification stage "consistency check": the split-half refits.
//
// In:  the final fit and its problem, the reported parameters with their values and stddev, the
//      linearization of the covariance stage, the input range.
// Out: the parameters whose halves disagree (first vs second half of the segments in time order);
//      the stddev of K and τ widened in place to reach both halves' values where they do.
// Method: where the model holds the halves agree within their σ; an unlogged load, a plant that
// changes during the log or friction the model lacks make them disagree while the joint fit may still
// look good (bundled disturbance_pid.csv, a −1.5 V load step halfway: 96 % fit at τ 8× the truth).
// Both halves must hold kConsistencyMotion of the moving samples. The halves are first refitted by one
// Gauss–Newton step each from the joint linearization; only where that shows a disagreement by the
// optimizer, so that what is reported comes from converged fits. A parameter disagrees when its halves
// differ by more than kConsistencySigmas combined σ and kConsistencyRelative of its scale.
#pragma once

#include <string>
#include <vector>

#include "covariance.hpp"
#include "fit_data.hpp"

namespace motortune::identification {

struct HalfDisagreement {
  std::size_t index = 0;  ///< into the reported parameters
  double first = 0.0, second = 0.0;
};

std::vector<HalfDisagreement> check_halves(const ShootingProblem& problem, const Fit& fit,
                                           const std::vector<ReportedParameter>& names,
                                           const std::vector<double>& values, const Uncertainty& uncertainty,
                                           const InputRange& range, double velocity_scale, int max_iterations,
                                           std::vector<double>& stddev);

}  // namespace motortune::identification
