// Tests of the plant model: the exact Karnopp integrator (the integrators identification differentiates
// through are tested in test_identify_integrators.cpp).
#include "motortune/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace motortune {
namespace {

// The lab report's plant.
constexpr double kLabK = 4.9;     // rad/(V·s)
constexpr double kLabTau = 0.085; // s

PlantModel lab_plant(double coulomb = 0.0, double static_friction = 0.0) {
  PlantModel m;
  m.K = kLabK;
  m.tau = kLabTau;
  m.coulomb = coulomb;
  m.static_friction = static_friction;
  return m;
}

// Fine-step reference for the Karnopp model: RK4 while sliding, with the sliding direction frozen
// over each fine step; a fine step whose end velocity changes sign is cut at the zero found by
// linear interpolation, and the stick test is applied there. Its error is O(h) per crossing.
MotorState reference_advance(const PlantModel& m, MotorState x, double v, double duration, double h) {
  const double vs = std::max(m.static_friction, m.coulomb);
  double t = 0.0;
  while (t < duration - 1e-15) {
    const double step = std::min(h, duration - t);
    if (x.velocity == 0.0) {
      if (std::fabs(v) <= vs) return x;  // stays stuck: v is constant over the whole call
    }
    const double s = x.velocity != 0.0 ? (x.velocity > 0 ? 1.0 : -1.0) : (v > 0 ? 1.0 : -1.0);
    auto f = [&](double w) { return (m.K * (v - m.coulomb * s) - w) / m.tau; };
    const double k1 = f(x.velocity);
    const double k2 = f(x.velocity + 0.5 * step * k1);
    const double k3 = f(x.velocity + 0.5 * step * k2);
    const double k4 = f(x.velocity + step * k3);
    const double w_next = x.velocity + step / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    if (w_next * s < 0.0) {
      const double fraction = x.velocity / (x.velocity - w_next);
      x.position += 0.5 * x.velocity * fraction * step;
      x.velocity = 0.0;
      t += fraction * step;
      continue;
    }
    x.position += step / 6.0 * (x.velocity + 2 * (x.velocity + 0.5 * step * k1) +
                                2 * (x.velocity + 0.5 * step * k2) + (x.velocity + step * k3));
    x.velocity = w_next;
    t += step;
  }
  return x;
}

TEST(KarnoppMotor, LinearStepMatchesClosedForm) {
  const KarnoppMotor motor(lab_plant());
  const double u = 2.0;
  // Closed form from rest: θ(t) = K u (t − τ(1 − e^{−t/τ})), ω(t) = K u (1 − e^{−t/τ}).
  for (double t : {0.001, 0.01, 0.085, 0.5, 2.0}) {
    const MotorState x = motor.advance({}, u, t);
    EXPECT_NEAR(x.position, kLabK * u * (t - kLabTau * (1 - std::exp(-t / kLabTau))), 1e-12);
    EXPECT_NEAR(x.velocity, kLabK * u * (1 - std::exp(-t / kLabTau)), 1e-12);
  }
}

TEST(KarnoppMotor, StaysAtRestBelowStaticFriction) {
  const KarnoppMotor motor(lab_plant(0.3, 0.5));
  const MotorState x = motor.advance({1.0, 0.0}, 0.49, 1.0);
  EXPECT_EQ(x.position, 1.0);
  EXPECT_EQ(x.velocity, 0.0);
  const MotorState y = motor.advance({1.0, 0.0}, -0.5, 1.0);  // |v| = Vs: still stuck (≤)
  EXPECT_EQ(y.velocity, 0.0);
}

TEST(KarnoppMotor, BreaksAwayAboveStaticFrictionAndSlidesWithCoulomb) {
  const double vc = 0.3, vs = 0.5, v = 0.8, t = 0.2;
  const KarnoppMotor motor(lab_plant(vc, vs));
  const MotorState x = motor.advance({}, v, t);
  // Once sliding, the drive is reduced by Vc (not Vs): ω = K(v − Vc)(1 − e^{−t/τ}).
  EXPECT_NEAR(x.velocity, kLabK * (v - vc) * (1 - std::exp(-t / kLabTau)), 1e-12);
  const MotorState neg = motor.advance({}, -v, t);
  EXPECT_NEAR(neg.velocity, -x.velocity, 1e-12);  // friction is symmetric
}

TEST(KarnoppMotor, CoastsToRestAtTheClosedFormInstant) {
  // With v = 0 a moving motor decelerates under Coulomb friction and stops for good at
  // t* = τ ln(1 + ω0/(K Vc)), having travelled ω0 τ − K Vc τ ... (closed form below).
  const double vc = 0.4, w0 = 3.0;
  const KarnoppMotor motor(lab_plant(vc, vc));
  const double w = -kLabK * vc;
  const double t_stop = kLabTau * std::log((w - w0) / w);
  const double travel = w * t_stop + kLabTau * (w0 - w) * (1 - w / (w - w0));
  const MotorState before = motor.advance({0.0, w0}, 0.0, 0.999 * t_stop);
  EXPECT_GT(before.velocity, 0.0);
  const MotorState after = motor.advance({0.0, w0}, 0.0, 10.0);
  EXPECT_EQ(after.velocity, 0.0);
  EXPECT_NEAR(after.position, travel, 1e-12);
}

TEST(KarnoppMotor, ReversesWhenTheDriveExceedsStaticFrictionAtTheCrossing) {
  const double vc = 0.2, vs = 0.4;
  const KarnoppMotor motor(lab_plant(vc, vs));
  const MotorState x = motor.advance({0.0, 2.0}, -3.0, 1.0);
  EXPECT_LT(x.velocity, 0.0);
  EXPECT_NEAR(x.velocity, kLabK * (-3.0 + vc), 1e-3);  // close to its new steady state after 1 s ≈ 12 τ
}

// Exact vs fine-step reference over random ZOH input sequences, with friction and reversals.
// Error bound: the reference's O(h) crossing error, h = 1e-6 s, scaled by the velocity scale
// K·|u| ≈ 30 rad/s: |Δθ| ≲ 30·1e-6 per crossing; 1e-4 rad over a 2 s run leaves room for ~3 crossings.
TEST(KarnoppMotor, AgreesWithFineStepReferenceOnRandomInputs) {
  constexpr double kFineStep = 1e-6;
  constexpr double kPositionTolerance = 1e-4;  // rad, see above
  constexpr double kVelocityTolerance = 1e-3;  // rad/s
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> input(-3.0, 3.0);
  const PlantModel m = lab_plant(0.4, 0.6);
  const KarnoppMotor motor(m);
  MotorState exact, fine;
  const double hold = 0.01;
  for (int k = 0; k < 200; ++k) {
    const double v = input(rng);
    exact = motor.advance(exact, v, hold);
    fine = reference_advance(m, fine, v, hold, kFineStep);
    ASSERT_NEAR(exact.position, fine.position, kPositionTolerance) << "sample " << k;
    ASSERT_NEAR(exact.velocity, fine.velocity, kVelocityTolerance) << "sample " << k;
    if (fine.velocity == 0.0) {
      EXPECT_EQ(exact.velocity, 0.0) << "sample " << k;
    }
  }
}

TEST(KarnoppMotor, PrecomputedDecayGivesTheSameResult) {
  const KarnoppMotor motor(lab_plant(0.3, 0.3));
  const double h = 0.002;
  const MotorState a = motor.advance({0.1, -1.0}, 2.0, h);
  const MotorState b = motor.advance({0.1, -1.0}, 2.0, motor.hold(h));
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.velocity, b.velocity);
}

// The closed loop's fast path folds the bias (load − offset) and the Coulomb term into per-direction
// offsets once (BiasedHold); it must be the same arithmetic as advance(x, drive, bias, h), and equal to
// advancing with the summed drive up to rounding. Seeded, across stuck, sliding, stopping and
// reversing intervals.
TEST(KarnoppMotor, BiasedHoldMatchesTheUnbiasedAdvance) {
  constexpr double kRoundingTolerance = 1e-12;  // relative: one re-association of a sum of O(1) terms
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> state(-3.0, 3.0), drive(-2.0, 2.0), bias(-0.6, 0.6);
  const KarnoppMotor motor(lab_plant(0.3, 0.45));
  const KarnoppMotor::Hold h = motor.hold(0.001);
  int stuck = 0, sliding = 0;
  for (int i = 0; i < 5000; ++i) {
    const MotorState x{state(rng), i % 4 == 0 ? 0.0 : state(rng)};
    const double d = drive(rng), b = bias(rng);
    const MotorState with_bias = motor.advance(x, d, b, h);
    const MotorState folded = motor.advance(x, d, motor.biased(h, b));
    EXPECT_EQ(with_bias.position, folded.position) << "case " << i;
    EXPECT_EQ(with_bias.velocity, folded.velocity) << "case " << i;
    const MotorState summed = motor.advance(x, d + b, h);
    EXPECT_NEAR(summed.position, folded.position, kRoundingTolerance * (1.0 + std::fabs(x.position)));
    EXPECT_NEAR(summed.velocity, folded.velocity, kRoundingTolerance * (1.0 + std::fabs(x.velocity)));
    if (folded.velocity == 0.0) ++stuck;
    if (folded.velocity * x.velocity > 0.0) ++sliding;
  }
  EXPECT_GT(stuck, 100);     // the seeded cases do reach both regular paths
  EXPECT_GT(sliding, 1000);
}

TEST(PlantModelProblem, NamesTheOffendingParameter) {
  PlantModel m = lab_plant(0.5, 0.3);
  EXPECT_NE(std::string(plant_model_problem(m)).find("static"), std::string::npos);
  m = lab_plant();
  m.tau = -1;
  EXPECT_NE(std::string(plant_model_problem(m)).find("tau"), std::string::npos);
  m = lab_plant();
  m.K = std::nan("");
  EXPECT_NE(std::string(plant_model_problem(m)).find("K"), std::string::npos);
  // K < 0 breaks the sign convention the friction relies on (it would push the motion along).
  m = lab_plant(0.3, 0.3);
  m.K = -kLabK;
  EXPECT_NE(std::string(plant_model_problem(m)).find("K must be finite and > 0"), std::string::npos);
  EXPECT_STREQ(plant_model_problem(lab_plant(0.3, 0.5)), "");
}

}  // namespace
}  // namespace motortune
