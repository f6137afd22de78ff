// Identification stage "model choice": a friction model never fits worse than the model it contains.
//
// Stiction contains Coulomb (Vs = Vc). Its fit is smooth to the end and starts from its own guess, and
// could end worse than the Coulomb fit of the same log (issue 12: RMSE 0.576 vs 0.460 mm on a
// benchmark, 35.9 vs 0.61 rad on an Arduino log). So identify(stiction) also fits Coulomb, refits
// stiction from the Coulomb solution where its own fit is worse, and where both are worse reports the
// Coulomb fit in the stiction model's terms (static = coulomb) with a kSubsetFitsBetter warning.
// Compared by the exact-model RMSE on the same segments (FitFigures::rmse).
//
// --friction auto fits none, then Coulomb (refitted from none's solution where its own fit is worse),
// then stiction from Coulomb's solution. A candidate that still fits worse than the model it contains
// stands in with that model's figures (from_subset), so the RMSE never rises along none ⊂ Coulomb ⊂
// stiction. The choice: the lowest BIC = n ln(SSE/n) + k ln n on the exact-model residuals (n
// residuals, k plant parameters; the delay and the segment states are common to all and cancel), or,
// with a validation log, the lowest open-loop prediction RMSE there (a simpler model within
// kValidationTie of the best wins the tie). A candidate with an implausible value (static or Coulomb
// friction above every drive the motor moved under) is not chosen while another is plausible.
#pragma once

#include <string>
#include <vector>

#include "motortune/identify_types.hpp"

namespace motortune::identification {

/// Whether `superset` fits worse than `subset`: a higher exact-model RMSE beyond rounding
/// (kNestedTolerance relative).
constexpr double kNestedTolerance = 1e-9;
bool fits_worse(const IdentifyResult& superset, const IdentifyResult& subset);
bool fits_worse(double superset_rmse, double subset_rmse);

/// The Coulomb result in the stiction model's terms: names K, tau, coulomb, static, offset, static =
/// coulomb with coulomb's stddev (and correlations), friction kStiction.
IdentifyResult coulomb_as_stiction(const IdentifyResult& coulomb);

/// The candidate entry of a fitted model with `parameters` plant parameters (BIC from the exact-model
/// figures and plant given: a superset that fits worse gets its subset's, from_subset true).
ModelCandidate candidate_of(FrictionModel friction, int parameters, const FitFigures& figures, const PlantModel& plant,
                            bool from_subset);

constexpr double kValidationTie = 0.01;  // relative prediction RMSE within which the simpler model wins

/// Index of the chosen candidate (in order none, coulomb, stiction) and the reason, by BIC or, when
/// every candidate has a prediction_rmse, by validation; `implausible[i]`: candidate i is not chosen
/// while another is plausible. Fills choice.chosen, criterion, reason.
std::size_t choose_model(ModelChoice& choice, const std::vector<bool>& implausible);

}  // namespace motortune::identification
