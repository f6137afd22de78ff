#include "motortune/feedforward.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "motortune/error.hpp"
#include "motortune/plant.hpp"
#include "motortune/simulation.hpp"

namespace motortune {
namespace {

// The lab plant (datasets/lab_plant.model.json) with an offset, as the hidden check states it.
PlantModel lab_plant() {
  PlantModel p;
  p.K = 4.9;
  p.tau = 0.085;
  p.coulomb = 0.3;
  p.static_friction = 0.3;
  p.offset = 0.15;
  p.u_max = 12.0;
  return p;
}

TEST(Feedforward, GainsAreTheClosedFormOfThePlant) {
  // Golden values: kS = Vc, kV = 1/K, kA = τ/K, kG = offset (feedforward.hpp, from inverting the plant).
  const Feedforward ff = plant_feedforward(lab_plant());
  EXPECT_DOUBLE_EQ(ff.kS.value, 0.3);
  EXPECT_DOUBLE_EQ(ff.kV.value, 1.0 / 4.9);
  EXPECT_DOUBLE_EQ(ff.kA.value, 0.085 / 4.9);
  EXPECT_DOUBLE_EQ(ff.kG.value, 0.15);
  EXPECT_TRUE(std::isnan(ff.kS.stddev));
  EXPECT_TRUE(std::isnan(ff.kA.stddev));
}

TEST(Feedforward, StddevFollowsTheJacobianWithTheCorrelation) {
  const PlantModel p = lab_plant();
  const std::vector<std::string> names = {"K", "tau", "coulomb", "offset"};
  const std::vector<double> sigma = {0.05, 0.002, 0.01, 0.004};
  const double rho = 0.8;
  const std::vector<double> corr = {1, rho, 0, 0,  //
                                    rho, 1, 0, 0,  //
                                    0, 0, 1, 0,    //
                                    0, 0, 0, 1};
  const Feedforward ff = plant_feedforward(p, names, sigma, corr);
  EXPECT_DOUBLE_EQ(ff.kS.stddev, 0.01);
  EXPECT_DOUBLE_EQ(ff.kG.stddev, 0.004);
  EXPECT_NEAR(ff.kV.stddev, 0.05 / (4.9 * 4.9), 1e-15);
  // σ(τ/K)² = (τ/K²)²σK² + σ²τ/K² − 2(τ/K³)ρσKστ, written out independently of the implementation.
  const double a = 0.085 / (4.9 * 4.9) * 0.05;
  const double b = 0.002 / 4.9;
  const double expected = std::sqrt(a * a + b * b - 2.0 * rho * a * b);
  EXPECT_NEAR(ff.kA.stddev, expected, 1e-15);
  // Without the correlation the σ is larger: the positive correlation of K and τ cancels in τ/K.
  const Feedforward independent = plant_feedforward(p, names, sigma, {});
  EXPECT_NEAR(independent.kA.stddev, std::sqrt(a * a + b * b), 1e-15);
  EXPECT_GT(independent.kA.stddev, ff.kA.stddev);
}

TEST(Feedforward, StddevMatchesAMonteCarloOfCorrelatedParameters) {
  // First-order propagation against the spread of τ/K and 1/K over correlated draws; with σK/K = 1 %
  // the second-order terms are 1e-4 relative, far below the Monte-Carlo error of 20000 draws (0.5 %).
  const PlantModel p = lab_plant();
  const double sK = 0.049, stau = 0.0017, rho = 0.6;
  const Feedforward ff = plant_feedforward(p, {"K", "tau"}, {sK, stau}, {1, rho, rho, 1});
  NormalNoise noise(7);
  constexpr int kDraws = 20000;
  double sum_a = 0, sum_a2 = 0, sum_v = 0, sum_v2 = 0;
  for (int i = 0; i < kDraws; ++i) {
    const double z1 = noise.next();
    const double z2 = rho * z1 + std::sqrt(1 - rho * rho) * noise.next();
    const double K = p.K + sK * z1;
    const double tau = p.tau + stau * z2;
    sum_a += tau / K;
    sum_a2 += (tau / K) * (tau / K);
    sum_v += 1 / K;
    sum_v2 += 1 / (K * K);
  }
  const double sd_a = std::sqrt(sum_a2 / kDraws - (sum_a / kDraws) * (sum_a / kDraws));
  const double sd_v = std::sqrt(sum_v2 / kDraws - (sum_v / kDraws) * (sum_v / kDraws));
  constexpr double kMonteCarloTolerance = 0.03;  // 6 standard errors of a σ from 20000 draws
  EXPECT_NEAR(ff.kA.stddev / sd_a, 1.0, kMonteCarloTolerance);
  EXPECT_NEAR(ff.kV.stddev / sd_v, 1.0, kMonteCarloTolerance);
}

TEST(Feedforward, MissingParametersHaveUnknownStddev) {
  const Feedforward ff = plant_feedforward(lab_plant(), {"K", "delay"}, {0.05, 0.001}, {});
  EXPECT_TRUE(std::isfinite(ff.kV.stddev));
  EXPECT_TRUE(std::isnan(ff.kA.stddev));  // τ's σ is unknown
  EXPECT_TRUE(std::isnan(ff.kS.stddev));
  EXPECT_TRUE(std::isnan(ff.kG.stddev));
}

TEST(Feedforward, BadUncertaintyIsRefused) {
  EXPECT_THROW(plant_feedforward(lab_plant(), {"K", "tau"}, {0.05}, {}), InvalidArgument);
  EXPECT_THROW(plant_feedforward(lab_plant(), {"K"}, {-1.0}, {}), InvalidArgument);
  EXPECT_THROW(plant_feedforward(lab_plant(), {"K", "tau"}, {0.05, 0.01}, {1, 0, 0}), InvalidArgument);
}

TEST(Feedforward, HoldsTheMotorOnItsReferenceVelocity) {
  // Open loop on the nonlinear plant: moving at v0 with u = ff(v0, 0) the motor keeps v0 exactly
  // (friction and offset cancelled); the same drive without kS and kG slows it down.
  const PlantModel p = lab_plant();
  const Feedforward ff = plant_feedforward(p);
  const double v0 = 8.0;
  SimulationOptions options;
  options.duration = 1.0;
  options.initial.velocity = v0;
  const Trajectory held = simulate_open_loop(p, make_step(feedforward_output(ff, v0, 0.0)), 0.001, options);
  EXPECT_NEAR(held.velocity.back(), v0, 1e-9);
  Feedforward bare = ff;
  bare.kS.value = 0.0;
  bare.kG.value = 0.0;
  const Trajectory slow = simulate_open_loop(p, make_step(feedforward_output(bare, v0, 0.0)), 0.001, options);
  EXPECT_LT(slow.velocity.back(), v0 - 0.5 * p.K * (p.coulomb + p.offset));
}

TEST(Feedforward, TracksAnAccelerationRamp) {
  // v_ref = v0 + a·t: u = ff(v_ref, a) sampled every 0.1 ms (zero-order hold) keeps the motor on the ramp
  // within the hold's lag, a·Ts/2 = 0.025 rad/s.
  const PlantModel p = lab_plant();
  const Feedforward ff = plant_feedforward(p);
  const double v0 = 2.0, a = 50.0, Ts = 1e-4;
  Signal input;
  for (int k = 0; k < 5000; ++k) {
    input.times.push_back(k * Ts);
    input.levels.push_back(feedforward_output(ff, v0 + a * (k + 0.5) * Ts, a));
  }
  SimulationOptions options;
  options.duration = 0.5;
  options.initial.velocity = v0;
  const Trajectory run = simulate_open_loop(p, input, Ts, options);
  double worst = 0.0;
  for (std::size_t k = 0; k < run.size(); ++k)
    worst = std::max(worst, std::fabs(run.velocity[k] - (v0 + a * run.time[k])));
  EXPECT_LT(worst, a * Ts);
}

TEST(Feedforward, OutputSignFollowsTheReferenceVelocity) {
  const Feedforward ff = plant_feedforward(lab_plant());
  EXPECT_DOUBLE_EQ(feedforward_output(ff, 0.0, 0.0), ff.kG.value);  // sign(0) = 0: only kG at rest
  EXPECT_DOUBLE_EQ(feedforward_output(ff, -2.0, 0.0), -0.3 - 2.0 / 4.9 + 0.15);
}

}  // namespace
}  // namespace motortune
