// Tests of the cascaded position P → velocity PID (cascade.hpp): SimpleFOC's recurrence written out
// again from its source, the mapping to and from the 2-DOF PID, and the closed loops of both.
#include "motortune/cascade.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "motortune/simulation.hpp"
#include "support/simplefoc.hpp"

namespace motortune {
namespace {

using test_support::SimpleFocAngleMode;

constexpr double kExact = 1e-12;    // a few multiply-adds per sample: rounding only
constexpr double kMapping = 1e-12;  // the mappings are products and quotients of the gains

CascadeGains simplefoc_like() {
  CascadeGains c;
  c.position_p = 20.0;
  c.velocity_p = 0.5;
  c.velocity_i = 10.0;
  c.velocity_d = 0.001;
  c.output_ramp = 1000.0;
  c.velocity_filter_tf = 0.005;
  c.velocity_limit = 20.0;
  c.output_limit = 12.0;
  c.Ts = 0.001;
  return c;
}

SimpleFocAngleMode reference_of(const CascadeGains& c) {
  return SimpleFocAngleMode{{c.position_p, 0.0, 0.0, 0.0, c.velocity_limit},
                            {c.velocity_p, c.velocity_i, c.velocity_d, c.output_ramp, c.output_limit},
                            {c.velocity_filter_tf},
                            c.velocity_limit,
                            c.Ts};
}

TEST(CascadeController, MatchesSimpleFocRecurrenceSampleForSample) {
  const CascadeGains c = simplefoc_like();
  CascadeController controller(c);
  SimpleFocAngleMode reference = reference_of(c);
  // A measured angle that moves, reverses and saturates both loops (velocity limit, ramp, clamp).
  for (int k = 0; k < 2000; ++k) {
    const double t = k * c.Ts;
    const double y = 0.8 * std::sin(7.0 * t) + (k % 17 == 0 ? 0.01 : 0.0);
    const double r = t < 1.0 ? 2.0 : -3.0;
    ASSERT_NEAR(controller.update(r, y), reference.move(r, y), kExact) << "sample " << k;
  }
}

TEST(CascadeController, VelocitySetPointClampedAndOutputRampLimited) {
  CascadeGains c = simplefoc_like();
  CascadeController controller(c);
  const double u = controller.update(10.0, 0.0);  // Kp·e = 200 rad/s, clamped to 20
  EXPECT_DOUBLE_EQ(controller.velocity_setpoint(), 20.0);
  EXPECT_NEAR(u, 1000.0 * 0.001, kExact);  // the ramp from u_{−1} = 0: 1 V in one 1 ms sample
}

TEST(CascadeController, BackwardEulerIntegratesCurrentErrorOnly) {
  CascadeGains c;
  c.velocity_i = 3.0;
  c.Ts = 0.01;
  c.integral = CascadeIntegral::kBackwardEuler;
  CascadeController controller(c);
  double expected = 0.0;
  for (double v : {1.0, 0.5, -0.25}) {
    expected += 3.0 * 0.01 * v;
    EXPECT_NEAR(controller.update_velocity(v, 0.0), expected, kExact);
  }
}

TEST(CascadeMapping, CascadeToPidFollowsTheDerivation) {
  CascadeGains c;
  c.position_p = 25.0;
  c.velocity_p = 0.08;
  c.velocity_i = 1.5;
  const PidGains g = cascade_to_pid(c);
  EXPECT_NEAR(g.kp, 0.08 * 25.0 + 1.5, kMapping);
  EXPECT_NEAR(g.ki, 1.5 * 25.0, kMapping);
  EXPECT_NEAR(g.kd, 0.08, kMapping);
  EXPECT_NEAR(g.setpoint_weight, 0.08 * 25.0 / (0.08 * 25.0 + 1.5), kMapping);
  EXPECT_EQ(g.derivative_on, DerivativeOn::kMeasurement);
}

TEST(CascadeMapping, RoundTripsBothWays) {
  CascadeGains c;
  c.position_p = 25.0;
  c.velocity_p = 0.08;
  c.velocity_i = 1.5;
  c.velocity_filter_tf = 0.002;
  c.output_limit = 12.0;
  CascadeGains back;
  ASSERT_TRUE(pid_to_cascade(cascade_to_pid(c), back));
  EXPECT_NEAR(back.position_p, c.position_p, kMapping * 25.0);
  EXPECT_NEAR(back.velocity_p, c.velocity_p, kMapping);
  EXPECT_NEAR(back.velocity_i, c.velocity_i, kMapping);
  EXPECT_EQ(back.velocity_filter_tf, c.velocity_filter_tf);
  EXPECT_EQ(back.output_limit, c.output_limit);

  PidGains g;  // a 2-DOF PID as the tuner gives it: off the cascade set b(1 − b)kp² = kd·ki
  g.kp = 3.2;
  g.ki = 20.0;
  g.kd = 0.09;
  g.setpoint_weight = 0.6;
  EXPECT_FALSE(pid_to_cascade(g, back));
  ASSERT_TRUE(nearest_cascade(g, back));
  PidGains again = cascade_to_pid(back);
  EXPECT_NEAR(again.kp, g.kp, kMapping);
  EXPECT_NEAR(again.ki, g.ki, kMapping * 20.0);
  EXPECT_NEAR(again.kd, g.kd, kMapping);
  // kd·ki/kp² = 0.1758: b' ∈ {0.5 ± 0.2724}, the nearer to 0.6 is 0.7724.
  EXPECT_NEAR(again.setpoint_weight, 0.5 * (1.0 + std::sqrt(1.0 - 4.0 * 0.09 * 20.0 / (3.2 * 3.2))), kMapping);
  // On the set, pid_to_cascade inverts exactly and nearest_cascade agrees with it.
  g.setpoint_weight = again.setpoint_weight;
  CascadeGains exact;
  ASSERT_TRUE(pid_to_cascade(g, exact));
  EXPECT_NEAR(exact.position_p, back.position_p, kMapping * back.position_p);
  EXPECT_NEAR(exact.velocity_i, back.velocity_i, kMapping * back.velocity_i);
  again = cascade_to_pid(exact);
  EXPECT_NEAR(again.kp, g.kp, kMapping);
  EXPECT_NEAR(again.setpoint_weight, g.setpoint_weight, kMapping);
}

TEST(CascadeMapping, PidWithoutCascadeEquivalentIsRefused) {
  CascadeGains out;
  out.position_p = -7.0;
  PidGains g;
  g.kp = 2.0;
  g.ki = 10.0;
  g.kd = 0.0;  // no velocity gain
  EXPECT_FALSE(pid_to_cascade(g, out));
  g.kd = 0.1;
  g.setpoint_weight = 1.0;  // Kvi = kp(1 − b) = 0 with ki > 0
  EXPECT_FALSE(pid_to_cascade(g, out));
  g.kp = 0.5;  // kp² < 4·kd·ki: no cascade has this loop
  EXPECT_FALSE(nearest_cascade(g, out));
  g.kp = 2.0;
  g.ki = 0.0;
  g.setpoint_weight = 0.5;  // a PD with b ≠ 1
  EXPECT_FALSE(pid_to_cascade(g, out));
  EXPECT_EQ(out.position_p, -7.0);
  g.setpoint_weight = 1.0;  // a PD with b = 1: Kp = kp/kd
  ASSERT_TRUE(pid_to_cascade(g, out));
  EXPECT_NEAR(out.position_p, 2.0 / 0.1, kMapping);
  EXPECT_EQ(out.velocity_i, 0.0);
}

// The lab plant of the other tests (K 4.9 rad/(V·s), τ 0.085 s, 0.3 V Coulomb, 12 V), unquantized.
PlantModel lab_plant() {
  PlantModel p;
  p.K = 4.9;
  p.tau = 0.085;
  p.coulomb = 0.3;
  p.static_friction = 0.3;
  p.u_max = 12.0;
  return p;
}

template <typename Controller>
std::vector<double> closed_loop(const PlantModel& plant, double Ts, double step, Controller controller) {
  SimulationOptions options;
  options.duration = 1.0;
  SampledPlant sampled(plant, Ts, options);
  std::vector<double> angle;
  sampled.run(1000, [&](std::size_t, double y) {
    angle.push_back(y);
    return controller(step, y);
  });
  return angle;
}

TEST(CascadeMapping, ClosedLoopsAgreeWithoutFilterAndClamps) {
  CascadeGains c;
  c.position_p = 20.0;
  c.velocity_p = 0.1;
  c.velocity_i = 2.0;
  c.integral = CascadeIntegral::kBackwardEuler;
  const PidGains g = cascade_to_pid(c);
  CascadeController cascade(c);
  PidController pid(g);
  const std::vector<double> a = closed_loop(lab_plant(), c.Ts, 0.5, [&](double r, double y) { return cascade.update(r, y); });
  const std::vector<double> b = closed_loop(lab_plant(), c.Ts, 0.5, [&](double r, double y) { return pid.update(r, y); });
  ASSERT_EQ(a.size(), b.size());
  double largest = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) largest = std::max(largest, std::fabs(a[k] - b[k]));
  // The same difference equation evaluated in a different order: rounding, amplified by the loop.
  EXPECT_LT(largest, 1e-9);
  EXPECT_GT(a.back(), 0.45);  // and a response, not two zeros
  // Tustin (SimpleFOC's form) differs from backward Euler by O(Ts) only.
  c.integral = CascadeIntegral::kTustin;
  CascadeController tustin(c);
  const std::vector<double> t = closed_loop(lab_plant(), c.Ts, 0.5, [&](double r, double y) { return tustin.update(r, y); });
  largest = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) largest = std::max(largest, std::fabs(a[k] - t[k]));
  EXPECT_LT(largest, 0.01 * 0.5);
}

TEST(CascadeGainsProblem, NamesTheOffendingField) {
  CascadeGains c;
  EXPECT_STREQ(cascade_gains_problem(c), "");
  c.velocity_filter_tf = -1.0;
  EXPECT_NE(std::string(cascade_gains_problem(c)).find("velocity_filter_tf"), std::string::npos);
  c = CascadeGains{};
  c.output_limit = 0.0;
  EXPECT_NE(std::string(cascade_gains_problem(c)).find("output_limit"), std::string::npos);
}

}  // namespace
}  // namespace motortune
