// Identification stage "model choice" (model_choice.hpp).
#include "model_choice.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace motortune::identification {

bool fits_worse(const IdentifyResult& superset, const IdentifyResult& subset) {
  return superset.fit.rmse > subset.fit.rmse * (1.0 + kNestedTolerance);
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

}  // namespace motortune::identification
