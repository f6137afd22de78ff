// Identification stage "parameters and layout" (parameters.hpp).
#include "parameters.hpp"

#include <algorithm>
#include <cmath>

namespace motortune::identification {

PlantModel exact_plant(const PlantParameters& p, FrictionModel friction) {
  const SmoothPlant<double> s = smooth_plant(p, friction);
  PlantModel m;
  m.K = s.K;
  m.tau = s.tau;
  m.coulomb = std::max(0.0, s.coulomb);
  m.static_friction = std::max(m.coulomb, s.static_friction);
  m.offset = s.offset;
  return m;
}

PlantParameters parameters_of(const PlantModel& plant, FrictionModel friction) {
  PlantParameters p;
  p.K = plant.K;
  p.tau = plant.tau;
  if (friction == FrictionModel::kAsymmetric) {
    p.coulomb_positive = plant.coulomb + plant.offset;
    p.coulomb_negative = plant.coulomb - plant.offset;
    return p;
  }
  p.coulomb = plant.coulomb;
  p.static_excess = std::max(0.0, plant.static_friction - plant.coulomb);
  p.offset = plant.offset;
  return p;
}

bool all_finite(const PlantParameters& p) {
  return std::isfinite(p.K) && std::isfinite(p.tau) && std::isfinite(p.coulomb) && std::isfinite(p.static_excess) &&
         std::isfinite(p.coulomb_positive) && std::isfinite(p.coulomb_negative) && std::isfinite(p.offset);
}

std::vector<ReportedParameter> reported_parameters(FrictionModel friction, bool fit_offset) {
  std::vector<ReportedParameter> names = {{Slot::kGain, "K"}, {Slot::kTimeConstant, "tau"}};
  switch (friction) {
    case FrictionModel::kNone:
      break;
    case FrictionModel::kCoulomb:
      names.push_back({Slot::kCoulomb, "coulomb"});
      break;
    case FrictionModel::kStiction:
      names.push_back({Slot::kCoulomb, "coulomb"});
      names.push_back({Slot::kStaticExcess, "static"});
      break;
    case FrictionModel::kAsymmetric:
      names.push_back({Slot::kCoulombPositive, "coulomb_positive"});
      names.push_back({Slot::kCoulombNegative, "coulomb_negative"});
      break;
    case FrictionModel::kAuto: break;  // (resolved to a model before any stage)
  }
  if (fit_offset && friction != FrictionModel::kAsymmetric) names.push_back({Slot::kOffset, "offset"});
  return names;
}

double reported_value(const PlantParameters& p, const ReportedParameter& r) {
  return r.is_static() ? p.coulomb + p.static_excess : field(p, r.slot);
}

}  // namespace motortune::identification
