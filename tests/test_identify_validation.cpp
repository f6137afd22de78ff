// Tests of validation on held-out logs (identify.hpp validate_model; src/identify/validation.cpp):
// the open-loop prediction from a state fitted on a short leading window, and the whiteness verdict
// of the fit residuals. Seeded simulated logs with known truth.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "motortune/error.hpp"
#include "motortune/identify.hpp"
#include "motortune/simulation.hpp"
#include "support/lab_truth.hpp"

namespace motortune {
namespace {

constexpr double kNoise = 1e-3;  // [rad]

using test_support::lab_truth;

Experiment held_out_log(const PlantModel& plant, std::uint64_t seed) {
  SimulationOptions options;
  options.duration = 6.0;
  options.measurement.noise_stddev = kNoise;
  options.measurement.seed = seed;
  const Trajectory tr = simulate_open_loop(
      plant, make_staircase({2.0, -2.0, 4.0, -4.0, 6.0, -3.0, 1.5, -6.0, 3.0, -1.0, 5.0, -5.0}, 0.5), 0.001, options);
  Experiment e;
  e.source = "held_out";
  e.time = tr.time;
  e.input = tr.input;
  e.output = tr.output;
  return e;
}

// The right model predicts to the noise: its state error from a window of τ (85 samples) adds
// about √(12/85) = 0.38 σ (validation.hpp), so the RMSE is ≈ 1.07 σ; 1.3 σ leaves room for the seed.
constexpr double kRightModelPrediction = 1.3;

TEST(ValidateModel, RightModelPredictsToTheNoiseAndItsResidualsAreWhite) {
  const ValidationFigures v = validate_model(lab_truth(), {held_out_log(lab_truth(), 31)}, IdentifyOptions{});
  std::printf("right: prediction rmse %.4g (%.2f %%), fit rmse %.4g, p %.3g\n", v.prediction_rmse,
              v.prediction_nrmse_percent, v.fit.rmse, v.p_value);
  EXPECT_LT(v.prediction_rmse, kRightModelPrediction * kNoise);
  EXPECT_GT(v.prediction_rmse, 0.9 * kNoise);
  EXPECT_NEAR(v.fit.rmse, kNoise, 0.1 * kNoise);
  EXPECT_NEAR(v.state_window, 0.085, 1e-12);  // τ (above 5 row intervals)
  EXPECT_EQ(v.horizon, 1.0);
  EXPECT_GE(v.prediction_segments, 5u);
  EXPECT_TRUE(v.white) << "p " << v.p_value;
  EXPECT_EQ(v.verdict, "residuals white");
  EXPECT_EQ(v.lags, 20);
}

TEST(ValidateModel, FrictionlessModelWithGainTwiceOffPredictsBadlyAndIsColoured) {
  // The example: such a model still scored a 97.7 % fit with its states refitted.
  PlantModel wrong = lab_truth();
  wrong.K *= 2.0;
  wrong.coulomb = wrong.static_friction = 0.0;
  const ValidationFigures v = validate_model(wrong, {held_out_log(lab_truth(), 31)}, IdentifyOptions{});
  std::printf("wrong: prediction rmse %.4g (%.2f %%), fit rmse %.4g (%.2f %%), Q %.4g p %.3g outside %.2f\n",
              v.prediction_rmse, v.prediction_nrmse_percent, v.fit.rmse, v.fit.nrmse_fit_percent, v.ljung_box_q,
              v.p_value, v.outside_fraction);
  EXPECT_GT(v.prediction_rmse, 50.0 * kNoise);
  EXPECT_GT(v.prediction_rmse, 3.0 * v.fit.rmse);
  EXPECT_FALSE(v.white);
  EXPECT_LT(v.p_value, 1e-6);
  EXPECT_EQ(v.verdict, "residuals coloured: the model misses dynamics");
}

TEST(ValidateModel, HorizonZeroPredictsEachStretchToItsEnd) {
  const ValidationFigures v = validate_model(lab_truth(), {held_out_log(lab_truth(), 32)}, IdentifyOptions{}, {0.0, 20});
  EXPECT_EQ(v.prediction_segments, 1u);
  EXPECT_EQ(v.prediction_samples, 6001u - 86u);  // all rows after the 86-sample window (0 … 0.085 s)
}

TEST(ValidateModel, RejectsANegativeHorizonAndNoLags) {
  EXPECT_THROW(validate_model(lab_truth(), {held_out_log(lab_truth(), 1)}, IdentifyOptions{}, {-1.0, 20}), InvalidArgument);
  EXPECT_THROW(validate_model(lab_truth(), {held_out_log(lab_truth(), 1)}, IdentifyOptions{}, {1.0, 0}), InvalidArgument);
}

}  // namespace
}  // namespace motortune
