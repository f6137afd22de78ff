// Identification stage "parameters and layout": the plant parameters a fit varies, by name, and the
// layout that maps them to the Ceres parameter block of each friction model (only the parameters a
// model uses enter the block, so the Jets stay short: 1 segment state + 3..5 parameters).
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "integrators.hpp"
#include "motortune/identify_types.hpp"

namespace motortune::identification {

/// The fitted plant parameters. Templated so that ceres::Jet flows through the residuals.
template <typename T>
struct Parameters {
  T K = T(0.0);                 ///< velocity gain > 0 [out/(in·s)]
  T tau = T(0.0);               ///< mechanical time constant > 0 [s]
  T coulomb = T(0.0);           ///< Vc ≥ 0 (coulomb, stiction) [in]
  T static_excess = T(0.0);     ///< Vs − Vc ≥ 0 (stiction) [in]
  T coulomb_positive = T(0.0);  ///< Vc+ ≥ 0 (asymmetric) [in]
  T coulomb_negative = T(0.0);  ///< Vc− ≥ 0 (asymmetric) [in]
  T offset = T(0.0);            ///< input offset [in] (not in the asymmetric model: folded into Vc±)
};
using PlantParameters = Parameters<double>;

enum class Slot { kGain, kTimeConstant, kCoulomb, kStaticExcess, kCoulombPositive, kCoulombNegative, kOffset };

template <typename T>
constexpr T& field(Parameters<T>& p, Slot slot) {
  switch (slot) {
    case Slot::kGain: return p.K;
    case Slot::kTimeConstant: return p.tau;
    case Slot::kCoulomb: return p.coulomb;
    case Slot::kStaticExcess: return p.static_excess;
    case Slot::kCoulombPositive: return p.coulomb_positive;
    case Slot::kCoulombNegative: return p.coulomb_negative;
    case Slot::kOffset: break;
  }
  return p.offset;
}
template <typename T>
constexpr const T& field(const Parameters<T>& p, Slot slot) {
  return field(const_cast<Parameters<T>&>(p), slot);
}

/// Whether a slot is a friction level (bounded below by 0).
constexpr bool is_friction(Slot slot) {
  return slot == Slot::kCoulomb || slot == Slot::kStaticExcess || slot == Slot::kCoulombPositive ||
         slot == Slot::kCoulombNegative;
}

/// Block entry i of a friction model's Ceres parameter block is slot slots[i].
struct ParameterLayout {
  int size = 0;
  std::array<Slot, 5> slots{};
  /// Block index of `slot`, −1 when the model does not use it.
  constexpr int index_of(Slot slot) const {
    for (int i = 0; i < size; ++i)
      if (slots[static_cast<std::size_t>(i)] == slot) return i;
    return -1;
  }
};

constexpr ParameterLayout layout_of(FrictionModel friction) {
  switch (friction) {
    case FrictionModel::kNone: return {3, {Slot::kGain, Slot::kTimeConstant, Slot::kOffset}};
    case FrictionModel::kCoulomb: return {4, {Slot::kGain, Slot::kTimeConstant, Slot::kCoulomb, Slot::kOffset}};
    case FrictionModel::kStiction:
      return {5, {Slot::kGain, Slot::kTimeConstant, Slot::kCoulomb, Slot::kStaticExcess, Slot::kOffset}};
    case FrictionModel::kAsymmetric:
      return {4, {Slot::kGain, Slot::kTimeConstant, Slot::kCoulombPositive, Slot::kCoulombNegative}};
    case FrictionModel::kAuto: break;  // (resolved to a model before any stage)
  }
  return {};
}

/// The block of `p` under `layout` (block: at least layout.size doubles).
template <typename T>
void to_block(const Parameters<T>& p, const ParameterLayout& layout, T* block) {
  for (int i = 0; i < layout.size; ++i) block[i] = field(p, layout.slots[static_cast<std::size_t>(i)]);
}
/// The parameters of a block (the slots a model does not use are 0).
template <typename T>
Parameters<T> from_block(const T* block, const ParameterLayout& layout) {
  Parameters<T> p;
  for (int i = 0; i < layout.size; ++i) field(p, layout.slots[static_cast<std::size_t>(i)]) = block[i];
  return p;
}

/// The smooth model's plant of the parameters, per friction model.
template <typename T>
SmoothPlant<T> smooth_plant(const Parameters<T>& p, FrictionModel friction) {
  SmoothPlant<T> plant{p.K, p.tau, T(0.0), T(0.0), p.offset};
  switch (friction) {
    case FrictionModel::kNone:
      break;
    case FrictionModel::kCoulomb:
      plant.coulomb = p.coulomb;
      plant.static_friction = p.coulomb;
      break;
    case FrictionModel::kStiction:
      plant.coulomb = p.coulomb;
      plant.static_friction = p.coulomb + p.static_excess;
      break;
    case FrictionModel::kAsymmetric:
      plant.coulomb = T(0.5) * (p.coulomb_positive + p.coulomb_negative);
      plant.static_friction = plant.coulomb;
      plant.offset = p.offset + T(0.5) * (p.coulomb_positive - p.coulomb_negative);
      break;
    case FrictionModel::kAuto: break;  // (resolved to a model before any stage)
  }
  return plant;
}

/// The exact model's PlantModel (friction projected onto 0 ≤ Vc ≤ Vs; delay and u_max left default).
PlantModel exact_plant(const PlantParameters& p, FrictionModel friction);

/// The parameters of a known plant in a friction model's terms (asymmetric: Vc± = Vc ± offset).
PlantParameters parameters_of(const PlantModel& plant, FrictionModel friction);

/// Whether every parameter is finite.
bool all_finite(const PlantParameters& p);

/// A reported parameter: its slot and model.json name ("static" is reported as Vc + (Vs − Vc)).
struct ReportedParameter {
  Slot slot;
  std::string name;
  bool is_static() const { return slot == Slot::kStaticExcess; }
};

/// The reported parameters of a model, in IdentifyResult::names order.
std::vector<ReportedParameter> reported_parameters(FrictionModel friction, bool fit_offset);

/// The value reported for `r` (static: coulomb + static_excess).
double reported_value(const PlantParameters& p, const ReportedParameter& r);

}  // namespace motortune::identification
