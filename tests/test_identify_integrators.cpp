// Tests of the integrators identification differentiates through (src/identify/integrators.hpp,
// private): the smooth (regularized) model and the exact Karnopp integrator templated on the scalar.
// (Moved from test_plant.cpp with the integrators themselves.)
#include "../src/identify/integrators.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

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

TEST(SmoothAdvance, IsExactForTheLinearPlant) {
  // Without friction the exponential Rosenbrock–Euler step solves the linear ODE exactly.
  const SmoothPlant<double> p{kLabK, kLabTau, 0.0, 0.0, 0.1};
  double theta = 0.0, omega = 0.5;
  smooth_advance(p, theta, omega, 2.0, 0.3, 3, Regularization{});
  const KarnoppMotor motor(lab_plant());
  const MotorState x = motor.advance({0.0, 0.5}, 2.0 - 0.1, 0.3);
  EXPECT_NEAR(theta, x.position, 1e-12);
  EXPECT_NEAR(omega, x.velocity, 1e-12);
}

// As ε → 0 the smooth Coulomb model converges to the exact one: the error must shrink with ε.
TEST(SmoothAdvance, ConvergesToExactCoulombAsEpsilonShrinks) {
  const double vc = 0.4;
  const PlantModel m = lab_plant(vc, vc);
  const KarnoppMotor motor(m);
  const SmoothPlant<double> p{kLabK, kLabTau, vc, vc, 0.0};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> input(-2.0, 2.0);
  std::vector<double> inputs(100);
  for (double& v : inputs) v = input(rng);
  double previous_error = std::numeric_limits<double>::infinity();
  for (double eps : {1e-1, 1e-2, 1e-3}) {
    MotorState exact;
    double theta = 0.0, omega = 0.0, max_error = 0.0;
    for (double v : inputs) {
      exact = motor.advance(exact, v, 0.01);
      smooth_advance(p, theta, omega, v, 0.01, 500, Regularization{eps, 1.0});
      max_error = std::max(max_error, std::fabs(theta - exact.position));
    }
    EXPECT_LT(max_error, previous_error) << "epsilon " << eps;
    previous_error = max_error;
  }
  // 1e-3 rad/s regularization: the creep below ε costs at most ~ε·duration = 1e-3 rad.
  EXPECT_LT(previous_error, 2e-3);
}

// A forward-mode dual number with one derivative: the least a scalar must offer ExactIntegrator
// (ceres::Jet offers the same), so the templated integrator is checked here without Ceres.
struct Dual {
  double a = 0.0;  // value
  double d = 0.0;  // derivative
  Dual() = default;
  explicit Dual(double value, double derivative = 0.0) : a(value), d(derivative) {}
};
Dual operator+(Dual x, Dual y) { return Dual(x.a + y.a, x.d + y.d); }
Dual operator-(Dual x, Dual y) { return Dual(x.a - y.a, x.d - y.d); }
Dual operator-(Dual x) { return Dual(-x.a, -x.d); }
Dual operator*(Dual x, Dual y) { return Dual(x.a * y.a, x.d * y.a + x.a * y.d); }
Dual operator*(Dual x, double c) { return Dual(x.a * c, x.d * c); }
Dual operator/(Dual x, Dual y) { return Dual(x.a / y.a, (x.d * y.a - x.a * y.d) / (y.a * y.a)); }
Dual& operator+=(Dual& x, Dual y) { return x = x + y; }
Dual& operator-=(Dual& x, Dual y) { return x = x - y; }
Dual& operator/=(Dual& x, Dual y) { return x = x / y; }
bool operator==(Dual x, double c) { return x.a == c; }
bool operator<(Dual x, double c) { return x.a < c; }
bool operator>(Dual x, double c) { return x.a > c; }
bool operator>(Dual x, Dual y) { return x.a > y.a; }
bool operator<=(Dual x, Dual y) { return x.a <= y.a; }
Dual exp(Dual x) { return Dual(std::exp(x.a), std::exp(x.a) * x.d); }
Dual log(Dual x) { return Dual(std::log(x.a), x.d / x.a); }
Dual abs(Dual x) { return x.a < 0.0 ? -x : x; }

// Inputs that make a lab motor with Vc 0.3, Vs 0.45, offset 0.1 slide, stop, stick, break away and
// reverse: levels held 150 ms (1.8 τ), cycling through a drive forward, one inside the stick band
// (−0.35, 0.55) V (the motor stops and sticks), a drive backward (breakaway), and forward again
// while still moving backward (a reversal); amplitudes seeded.
std::vector<double> eventful_inputs(std::uint64_t seed, int n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> drive(0.8, 1.5), held(-0.3, 0.5);
  std::vector<double> u;
  double current = 0.0;
  for (int k = 0; k < n; ++k) {
    if (k % 150 == 0) {
      const int block = (k / 150) % 4;
      current = block == 1 ? held(rng) : block == 2 ? -drive(rng) : drive(rng);
    }
    u.push_back(current);
  }
  return u;
}

TEST(ExactIntegrator, DoubleAgreesWithKarnoppMotor) {
  // The same algorithm (KarnoppMotor's general case is detail::karnopp_interval); the regular cases
  // differ by KarnoppMotor's folded constants only: rounding.
  constexpr double kRoundingTolerance = 1e-11;  // [rad], [rad/s] after 4,000 steps of O(1) values
  const PlantModel m = lab_plant(0.3, 0.45);
  const KarnoppMotor motor(m);
  const SmoothPlant<double> p{m.K, m.tau, m.coulomb, m.static_friction, 0.1};
  ExactIntegrator<double> exact(p);
  MotorState x;
  double theta = 0.0, omega = 0.0;
  int events = 0;
  const std::vector<double> u = eventful_inputs(11, 4000);
  for (std::size_t k = 0; k < u.size(); ++k) {
    const double h = k % 7 == 3 ? 0.0013 : 0.001;  // irregular intervals too
    const double before = x.velocity;
    x = motor.advance(x, u[k] - 0.1, h);
    exact.advance(theta, omega, u[k], h);
    events += before * x.velocity <= 0.0 && before != x.velocity;  // a stop, breakaway or reversal
    ASSERT_NEAR(theta, x.position, kRoundingTolerance) << "step " << k;
    ASSERT_NEAR(omega, x.velocity, kRoundingTolerance) << "step " << k;
  }
  EXPECT_GE(events, 15);  // the seeded inputs do take the event paths (26 blocks: 18)
}

TEST(ExactIntegrator, DerivativesMatchFiniteDifferencesThroughStopsAndBreakaways) {
  // Between the value-decided branch switches the exact solution is smooth in the parameters, and the
  // stop instant t* = −τ ln(w/(w − ω0)) carries its derivative: forward mode must agree with central
  // differences. (Step 1e-7: no decision flips for these inputs; truncation ~1e-14, rounding ~1e-9.)
  constexpr double kStep = 1e-7;
  constexpr double kTolerance = 1e-5;  // relative to the derivative's scale
  const std::vector<double> u = eventful_inputs(5, 3000);
  const double base[5] = {kLabK, kLabTau, 0.3, 0.45, 0.1};  // K, τ, Vc, Vs, offset
  auto simulate = [&](int which, double shift) {
    Dual q[5];
    for (int i = 0; i < 5; ++i) q[i] = Dual(base[i] + (i == which ? shift : 0.0), i == which ? 1.0 : 0.0);
    const SmoothPlant<Dual> p{q[0], q[1], q[2], q[3], q[4]};
    ExactIntegrator<Dual> exact(p);
    Dual theta(0.0), omega(0.0);
    for (double v : u) exact.advance(theta, omega, v, 0.001);
    return theta;
  };
  {
    const KarnoppMotor motor(lab_plant(base[2], base[3]));
    MotorState x;
    int stops = 0;
    for (double v : u) {
      const bool moving = x.velocity != 0.0;
      x = motor.advance(x, v - base[4], 0.001);
      stops += moving && x.velocity == 0.0;
    }
    ASSERT_GE(stops, 3);  // the derivatives do go through stops and breakaways (20 blocks: 4 stops)
  }
  for (int which : {0, 1, 2, 4}) {  // (Vs acts through the stick test only: no derivative)
    const double forward = simulate(which, 0.0).d;
    const double central = (simulate(which, kStep).a - simulate(which, -kStep).a) / (2.0 * kStep);
    EXPECT_NEAR(forward, central, kTolerance * (1.0 + std::fabs(central))) << "parameter " << which;
    EXPECT_NE(forward, 0.0) << "parameter " << which;
  }
  EXPECT_EQ(simulate(3, 0.0).d, 0.0);
}

TEST(ExactIntegrator, MotorAtRestCarriesNoDerivative) {
  // Stuck (|u − offset| ≤ Vs from rest): ω stays exactly 0 and neither θ nor ω depend on the parameters.
  const Dual K(kLabK, 1.0), tau(kLabTau, 1.0), vc(0.4, 1.0), offset(0.1, 1.0);
  const SmoothPlant<Dual> p{K, tau, vc, vc, offset};
  ExactIntegrator<Dual> exact(p);
  Dual theta(0.5), omega(0.0, 1.0);  // (a derivative on ω0 too: at rest it must not leak into θ)
  for (int k = 0; k < 100; ++k) exact.advance(theta, omega, 0.45, 0.001);
  EXPECT_EQ(theta.a, 0.5);
  EXPECT_EQ(theta.d, 0.0);
  EXPECT_EQ(omega.a, 0.0);
  EXPECT_EQ(omega.d, 0.0);
}

}  // namespace
}  // namespace motortune
