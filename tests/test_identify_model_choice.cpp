// Tests of the friction model choice (--friction auto; src/identify/model_choice.cpp): the nested
// candidates never fit worse than the model they contain, and the choice finds the friction a seeded
// simulated log was made with — none, Coulomb or stiction.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "motortune/error.hpp"
#include "motortune/identify.hpp"
#include "motortune/simulation.hpp"

namespace motortune {
namespace {

constexpr double kNoise = 1e-3;  // [rad]

// The lab's plant (K 4.9 rad/(V·s), τ 0.085 s) with an offset and the given friction.
PlantModel plant_with(double coulomb, double static_friction) {
  PlantModel p;
  p.K = 4.9;
  p.tau = 0.085;
  p.coulomb = coulomb;
  p.static_friction = static_friction;
  p.offset = 0.1;
  return p;
}

Experiment make_log(const PlantModel& plant, const Signal& input, double duration, std::uint64_t seed) {
  SimulationOptions options;
  options.duration = duration;
  options.measurement.noise_stddev = kNoise;
  options.measurement.seed = seed;
  const Trajectory tr = simulate_open_loop(plant, input, 0.001, options);
  Experiment e;
  e.source = "simulated";
  e.time = tr.time;
  e.input = tr.input;
  e.output = tr.output;
  return e;
}

// Steps of both polarities and several amplitudes (Coulomb and offset told apart).
Experiment staircase_log(const PlantModel& plant, std::uint64_t seed) {
  return make_log(plant, make_staircase({2.0, -2.0, 4.0, -4.0, 6.0, -3.0, 1.5, -6.0, 3.0, -1.0, 5.0, -5.0}, 0.5), 6.0,
                  seed);
}

// A slow sweep: the drive crosses the break-away level slowly, from rest, in both directions.
Experiment sweep_log(const PlantModel& plant, std::uint64_t seed) {
  return make_log(plant, make_chirp(3.0, 0.3, 2.0, 6.0), 6.0, seed);
}

IdentifyOptions automatic() {
  IdentifyOptions o;
  o.friction = FrictionModel::kAuto;
  return o;
}

void print(const char* what, const IdentifyResult& r) {
  std::printf("  %s: chose %s (%s)\n", what, to_string(r.friction), r.model_choice.reason.c_str());
}

TEST(ModelChoice, FrictionlessLogChoosesNone) {
  const IdentifyResult r = identify({staircase_log(plant_with(0.0, 0.0), 3)}, automatic());
  print("no friction", r);
  EXPECT_EQ(r.friction, FrictionModel::kNone);
  EXPECT_EQ(r.model_choice.chosen, FrictionModel::kNone);
  EXPECT_EQ(r.model_choice.criterion, "bic");
  ASSERT_EQ(r.model_choice.candidates.size(), 3u);
  EXPECT_EQ(r.names, (std::vector<std::string>{"K", "tau", "offset"}));
}

TEST(ModelChoice, CoulombLogChoosesCoulomb) {
  const IdentifyResult r = identify({staircase_log(plant_with(0.4, 0.4), 4)}, automatic());
  print("coulomb", r);
  EXPECT_EQ(r.friction, FrictionModel::kCoulomb);
  EXPECT_NEAR(r.plant.coulomb, 0.4, 0.02);
}

TEST(ModelChoice, StictionLogChoosesStiction) {
  const IdentifyResult r = identify({sweep_log(plant_with(0.4, 1.0), 5)}, automatic());
  print("stiction", r);
  EXPECT_EQ(r.friction, FrictionModel::kStiction);
  EXPECT_GT(r.plant.static_friction, 0.8);
}

TEST(ModelChoice, WithAValidationLogTheCandidatesAreComparedThere) {
  const PlantModel truth = plant_with(0.4, 0.4);
  ValidationFigures figures;
  const IdentifyResult r = identify({staircase_log(truth, 8)}, automatic(), {staircase_log(truth, 9)}, {}, figures);
  print("coulomb, validated", r);
  EXPECT_EQ(r.model_choice.criterion, "validation");
  EXPECT_EQ(r.friction, FrictionModel::kCoulomb);
  for (const ModelCandidate& c : r.model_choice.candidates) EXPECT_TRUE(std::isfinite(c.prediction_rmse));
  EXPECT_EQ(figures.prediction_rmse, r.model_choice.candidates[1].prediction_rmse);  // the chosen one's figures
  EXPECT_LT(figures.prediction_rmse, 1.3 * kNoise);
  EXPECT_GT(r.model_choice.candidates[0].prediction_rmse, 10.0 * kNoise);  // none misses the friction
}

TEST(ModelChoice, ExplicitModelHasNoChoiceAndTheBoundNeedsOne) {
  const Experiment log = staircase_log(plant_with(0.4, 0.4), 10);
  EXPECT_TRUE(identify({log}, IdentifyOptions{}).model_choice.candidates.empty());
  EXPECT_THROW(cramer_rao_stddev(plant_with(0.4, 0.4), {log}, automatic(), kNoise), InvalidArgument);
}

TEST(ModelChoice, NestedCandidatesNeverFitWorse) {
  for (const PlantModel& truth : {plant_with(0.0, 0.0), plant_with(0.4, 0.4), plant_with(0.4, 1.0)})
    for (std::uint64_t seed : {6u, 7u}) {
      const IdentifyResult r = identify({seed == 6u ? staircase_log(truth, seed) : sweep_log(truth, seed)}, automatic());
      const std::vector<ModelCandidate>& c = r.model_choice.candidates;
      ASSERT_EQ(c.size(), 3u);
      std::printf("  Vc %.1f Vs %.1f seed %d: rmse none %.6g coulomb %.6g stiction %.6g\n", truth.coulomb,
                  truth.static_friction, static_cast<int>(seed), c[0].rmse, c[1].rmse, c[2].rmse);
      EXPECT_LE(c[1].rmse, c[0].rmse * (1.0 + 1e-9));
      EXPECT_LE(c[2].rmse, c[1].rmse * (1.0 + 1e-9));
    }
}

}  // namespace
}  // namespace motortune
