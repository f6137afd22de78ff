// Tests of the discrete PID controller against its defining difference equations (pid.hpp).
#include "motortune/pid.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace motortune {
namespace {

constexpr double kExact = 1e-12;  // the controller is a few multiply-adds: rounding only

PidGains gains(double kp, double ki, double kd, double Ts = 0.01) {
  PidGains g;
  g.kp = kp;
  g.ki = ki;
  g.kd = kd;
  g.Ts = Ts;
  return g;
}

TEST(PidController, ProportionalUsesSetpointWeight) {
  PidGains g = gains(2.0, 0.0, 0.0);
  g.setpoint_weight = 0.5;
  PidController pid(g);
  EXPECT_NEAR(pid.update(1.0, 0.2), 2.0 * (0.5 * 1.0 - 0.2), kExact);
}

TEST(PidController, IntegralAccumulatesKiTsTimesError) {
  PidController pid(gains(0.0, 3.0, 0.0, 0.01));
  double expected = 0.0;
  for (double e : {1.0, 0.5, -0.25, 2.0}) {
    expected += 3.0 * 0.01 * e;  // I_k = I_{k−1} + ki·Ts·e_k, output includes e_k
    EXPECT_NEAR(pid.update(e, 0.0), expected, kExact);
  }
}

TEST(PidController, NoDerivativeKickAtFirstSample) {
  PidController on_error([] { PidGains g = gains(0.0, 0.0, 1.0); g.derivative_on = DerivativeOn::kError; return g; }());
  EXPECT_EQ(on_error.update(1.0, 0.0), 0.0);
  PidController on_measurement(gains(0.0, 0.0, 1.0));
  EXPECT_EQ(on_measurement.update(0.0, 5.0), 0.0);
}

TEST(PidController, DerivativeOnMeasurementIgnoresReferenceSteps) {
  PidController pid(gains(0.0, 0.0, 1.0, 0.01));
  pid.update(0.0, 0.0);
  EXPECT_EQ(pid.update(1.0, 0.0), 0.0);          // reference step: no kick
  EXPECT_NEAR(pid.update(1.0, 0.1), -0.1 / 0.01, kExact);  // D = kd·(−Δy)/Ts with Tf = 0
}

TEST(PidController, DerivativeOnErrorKicksOnReferenceSteps) {
  PidGains g = gains(0.0, 0.0, 1.0, 0.01);
  g.derivative_on = DerivativeOn::kError;
  PidController pid(g);
  pid.update(0.0, 0.0);
  EXPECT_NEAR(pid.update(1.0, 0.0), 1.0 / 0.01, kExact);
}

TEST(PidController, FilteredDerivativeFollowsTheRecursion) {
  PidGains g = gains(0.0, 0.0, 0.5, 0.001);
  g.Tf = 0.004;
  PidController pid(g);
  double d = 0.0, previous = 0.0;
  for (int k = 0; k < 50; ++k) {
    const double y = 0.01 * k * k;
    const double s = -y;
    if (k == 0) previous = s;
    d = g.Tf / (g.Tf + g.Ts) * d + g.kd / (g.Tf + g.Ts) * (s - previous);
    previous = s;
    EXPECT_NEAR(pid.update(0.0, y), d, 1e-9) << k;
  }
}

TEST(PidController, FilteredDerivativeOfARampConvergesToKdTimesSlope) {
  PidGains g = gains(0.0, 0.0, 0.5, 0.001);
  g.Tf = 0.005;
  PidController pid(g);
  double u = 0.0;
  for (int k = 0; k < 200; ++k) u = pid.update(0.0, -2.0 * k * g.Ts);  // y = −2 t → s = 2 t
  EXPECT_NEAR(u, 0.5 * 2.0, 1e-9);  // after 40 filter time constants the transient is e^{−40}
}

TEST(PidController, OutputIsClampedToUMax) {
  PidGains g = gains(100.0, 0.0, 0.0);
  g.u_max = 12.0;
  PidController pid(g);
  EXPECT_EQ(pid.update(1.0, 0.0), 12.0);
  EXPECT_EQ(pid.update(-1.0, 0.0), -12.0);
}

TEST(PidController, ClampingHoldsTheIntegratorWhileSaturatedAndDrivenFurther) {
  PidGains g = gains(100.0, 10.0, 0.0, 0.01);
  g.u_max = 12.0;
  g.anti_windup = AntiWindup::kClamping;
  PidController pid(g);
  for (int k = 0; k < 100; ++k) pid.update(1.0, 0.0);
  EXPECT_EQ(pid.integral(), 0.0);  // saturated the whole time: nothing integrated
  // Out of saturation the integrator integrates again.
  pid.update(1.0, 0.95);
  EXPECT_NEAR(pid.integral(), 10.0 * 0.01 * 0.05, kExact);
}

TEST(PidController, WithoutAntiWindupTheIntegratorWindsUp) {
  PidGains g = gains(100.0, 10.0, 0.0, 0.01);
  g.u_max = 12.0;
  g.anti_windup = AntiWindup::kNone;
  PidController pid(g);
  for (int k = 0; k < 100; ++k) pid.update(1.0, 0.0);
  EXPECT_NEAR(pid.integral(), 100 * 10.0 * 0.01, 1e-9);
}

TEST(PidController, BackCalculationKeepsTheIntegratorNearTheLimit) {
  PidGains g = gains(5.0, 50.0, 0.0, 0.01);
  g.u_max = 12.0;
  g.anti_windup = AntiWindup::kBackCalculation;
  g.tracking_time = 0.05;
  PidController pid(g);
  for (int k = 0; k < 1000; ++k) pid.update(1.0, 0.0);
  // Fixed point of I = I + ki·Ts·e + (Ts/Tt)(u_max − (P + I + ki·Ts·e)):
  //   ki·e = (P + I* − u_max)/Tt  →  I* = u_max − P + ki·e·Tt − ki·Ts·e
  const double expected = 12.0 - 5.0 + 50.0 * 0.05 - 50.0 * 0.01;
  EXPECT_NEAR(pid.integral(), expected, 1e-9);
}

TEST(PidController, ResetClearsMemory) {
  PidController pid(gains(1.0, 1.0, 1.0));
  for (int k = 0; k < 10; ++k) pid.update(1.0, 0.1 * k);
  pid.reset();
  PidController fresh(gains(1.0, 1.0, 1.0));
  EXPECT_EQ(pid.update(0.3, 0.2), fresh.update(0.3, 0.2));
}

TEST(PidNames, RoundTrip) {
  for (AntiWindup m : {AntiWindup::kNone, AntiWindup::kClamping, AntiWindup::kBackCalculation}) {
    AntiWindup parsed;
    ASSERT_TRUE(parse_anti_windup(to_string(m), parsed));
    EXPECT_EQ(parsed, m);
  }
  DerivativeOn d;
  EXPECT_TRUE(parse_derivative_on("error", d));
  EXPECT_EQ(d, DerivativeOn::kError);
  AntiWindup unused;
  EXPECT_FALSE(parse_anti_windup("clamp", unused));
}

TEST(PidGainsProblem, NamesTheField) {
  PidGains g = gains(1, 1, 1);
  EXPECT_STREQ(pid_gains_problem(g), "");
  g.Ts = 0.0;
  EXPECT_NE(std::string(pid_gains_problem(g)).find("Ts"), std::string::npos);
  g = gains(1, std::nan(""), 1);
  EXPECT_NE(std::string(pid_gains_problem(g)).find("ki"), std::string::npos);
}

TEST(PidController, FeedforwardAddsBeforeTheClamp) {
  PidGains g = gains(2.0, 1.0, 0.0);
  g.u_max = 3.0;
  PidController with(g), without(g);
  EXPECT_NEAR(with.update(1.0, 0.0, 0.5), without.update(1.0, 0.0) + 0.5, kExact);  // 2 + 0.01 + 0.5
  EXPECT_EQ(with.update(1.0, 0.0, 5.0), 3.0);  // clamped with the feedforward in
  // The anti-windup judges the output with the feedforward: saturated by it, the integrator holds.
  const double held = with.integral();
  with.update(1.0, 0.0, 5.0);
  EXPECT_EQ(with.integral(), held);
}

}  // namespace
}  // namespace motortune
