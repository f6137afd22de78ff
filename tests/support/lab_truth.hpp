// The identification tests' true plant: the lab report's K 4.9 rad/(V·s) and τ 0.085 s, with a small
// gear motor's Coulomb friction (no sticking beyond it) and offset.
#pragma once

#include "motortune/plant.hpp"

namespace motortune::test_support {

inline PlantModel lab_truth() {
  PlantModel truth;
  truth.K = 4.9;
  truth.tau = 0.085;
  truth.coulomb = truth.static_friction = 0.4;  // [V]
  truth.offset = 0.1;                           // [V]
  return truth;
}

}  // namespace motortune::test_support
