// Identification stage "model choice": a friction model never fits worse than the model it contains.
//
// Stiction contains Coulomb (Vs = Vc). Its fit is smooth to the end and starts from its own guess, and
// could end worse than the Coulomb fit of the same log (issue 12: RMSE 0.576 vs 0.460 mm on a
// benchmark, 35.9 vs 0.61 rad on an Arduino log). So identify(stiction) also fits Coulomb, refits
// stiction from the Coulomb solution where its own fit is worse, and where both are worse reports the
// Coulomb fit in the stiction model's terms (static = coulomb) with a kSubsetFitsBetter warning.
// Compared by the exact-model RMSE on the same segments (FitFigures::rmse).
#pragma once

#include "motortune/identify_types.hpp"

namespace motortune::identification {

/// Whether `superset` fits worse than `subset`: a higher exact-model RMSE beyond rounding
/// (kNestedTolerance relative).
constexpr double kNestedTolerance = 1e-9;
bool fits_worse(const IdentifyResult& superset, const IdentifyResult& subset);

/// The Coulomb result in the stiction model's terms: names K, tau, coulomb, static, offset, static =
/// coulomb with coulomb's stddev (and correlations), friction kStiction.
IdentifyResult coulomb_as_stiction(const IdentifyResult& coulomb);

}  // namespace motortune::identification
