// Identification stage "model choice" (model_choice.hpp).
#include "model_choice.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "fit_data.hpp"

namespace motortune::identification {

bool fits_worse(const IdentifyResult& superset, const IdentifyResult& subset) {
  return fits_worse(superset.fit.rmse, subset.fit.rmse);
}
bool fits_worse(double superset_rmse, double subset_rmse) {
  return superset_rmse > subset_rmse * (1.0 + kNestedTolerance);
}

IdentifyResult coulomb_as_stiction(const IdentifyResult& coulomb) {
  IdentifyResult r = coulomb;
  r.friction = FrictionModel::kStiction;
  r.plant.static_friction = r.plant.coulomb;
  // Insert "static" after "coulomb": same value, and the same row of the covariance (Vs = Vc).
  std::size_t at = 0;
  while (at < coulomb.names.size() && coulomb.names[at] != "coulomb") ++at;
  if (at == coulomb.names.size()) return r;  // (not a Coulomb result)
  const std::size_t pos = at + 1;
  r.names.insert(r.names.begin() + static_cast<std::ptrdiff_t>(pos), "static");
  r.values.insert(r.values.begin() + static_cast<std::ptrdiff_t>(pos), coulomb.values[at]);
  auto duplicate = [&](auto& v, const auto& from) {
    if (at < from.size()) v.insert(v.begin() + static_cast<std::ptrdiff_t>(pos), from[at]);
  };
  duplicate(r.stddev, coulomb.stddev);
  duplicate(r.stddev_source, coulomb.stddev_source);
  duplicate(r.stddev_linearized, coulomb.stddev_linearized);
  duplicate(r.stddev_empirical, coulomb.stddev_empirical);
  const std::size_t n = r.names.size();
  auto source = [&](std::size_t i) { return i == pos ? at : i < pos ? i : i - 1; };
  auto widen = [&](const std::vector<std::vector<double>>& from) {
    std::vector<std::vector<double>> c(n, std::vector<double>(n));
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) c[i][j] = from[source(i)][source(j)];
    return c;
  };
  r.correlation = widen(coulomb.correlation);
  if (coulomb.correlation_linearized.size() == coulomb.names.size())
    r.correlation_linearized = widen(coulomb.correlation_linearized);
  return r;
}

ModelCandidate candidate_of(FrictionModel friction, int parameters, const FitFigures& figures, const PlantModel& plant,
                            bool from_subset) {
  ModelCandidate c;
  c.friction = friction;
  c.rmse = figures.rmse;
  c.samples = figures.samples;
  c.parameters = parameters;
  const double n = static_cast<double>(std::max<std::size_t>(1, c.samples));
  const double mse = std::max(c.rmse * c.rmse, std::numeric_limits<double>::min());
  c.bic = n * std::log(mse) + c.parameters * std::log(n);
  c.from_subset = from_subset;
  c.plant = plant;
  return c;
}

std::size_t choose_model(ModelChoice& choice, const std::vector<bool>& implausible) {
  const std::vector<ModelCandidate>& c = choice.candidates;
  bool validated = !c.empty();
  for (const ModelCandidate& m : c) validated = validated && std::isfinite(m.prediction_rmse);
  bool any_plausible = false;
  for (std::size_t i = 0; i < c.size(); ++i) any_plausible = any_plausible || !implausible[i];
  auto eligible = [&](std::size_t i) { return !any_plausible || !implausible[i]; };
  std::size_t best = c.size();
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!eligible(i)) continue;
    if (best == c.size()) {
      best = i;
    } else if (validated) {
      // (In order of complexity: a richer model must predict better than the tie margin.)
      if (c[i].prediction_rmse < c[best].prediction_rmse * (1.0 - kValidationTie)) best = i;
    } else if (c[i].bic < c[best].bic) {
      best = i;
    }
  }
  choice.chosen = c[best].friction;
  choice.criterion = validated ? "validation" : "bic";
  std::string list;
  for (std::size_t i = 0; i < c.size(); ++i) {
    list += (i ? ", " : "") + std::string(to_string(c[i].friction)) + " " +
            format_number(validated ? c[i].prediction_rmse : c[i].bic);
    if (c[i].from_subset) list += " (fitted worse than the model it contains: that fit)";
    if (implausible[i] && any_plausible) list += " (implausible: friction above the drive)";
  }
  choice.reason = std::string(to_string(choice.chosen)) + (validated ? " predicts the --validate log best (prediction rmse: "
                                                                     : " has the lowest BIC (n ln(SSE/n) + k ln n: ") +
                  list + ")";
  if (!validated && best + 1 < c.size() && !c[best + 1].from_subset && eligible(best + 1))
    choice.reason += "; " + std::string(to_string(c[best + 1].friction)) + "'s lower rmse (" + format_number(c[best + 1].rmse) +
                     " vs " + format_number(c[best].rmse) + ") does not pay for its extra parameter";
  return best;
}

}  // namespace motortune::identification
