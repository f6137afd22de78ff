// Tests of the closed- and open-loop simulation: closed forms, the lab report's findings on the
// friction plant, delays and disturbances between samples, noise and quantization, seeded properties.
#include "motortune/simulation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "motortune/error.hpp"
#include "motortune/metrics.hpp"

namespace motortune {
namespace {

constexpr double kLabK = 4.9;      // rad/(V·s), lab report
constexpr double kLabTau = 0.085;  // s, lab report

PlantModel lab_plant(double coulomb = 0.0, double u_max = std::numeric_limits<double>::infinity()) {
  PlantModel m;
  m.K = kLabK;
  m.tau = kLabTau;
  m.coulomb = coulomb;
  m.static_friction = coulomb;
  m.u_max = u_max;
  return m;
}

// Pole placement of the lab report, written out here so this test does not depend on design.cpp.
PidGains pd(double zeta, double wn, double Ts) {
  PidGains g;
  g.kp = kLabTau * wn * wn / kLabK;
  g.kd = (2 * zeta * wn * kLabTau - 1) / kLabK;
  g.Ts = Ts;
  return g;
}
PidGains pid(double zeta, double wn, double p0, double Ts) {
  PidGains g;
  g.kp = kLabTau * (wn * wn + 2 * zeta * wn * p0) / kLabK;
  g.ki = kLabTau * wn * wn * p0 / kLabK;
  g.kd = (kLabTau * (2 * zeta * wn + p0) - 1) / kLabK;
  g.Ts = Ts;
  return g;
}

double final_error(const Trajectory& t) { return t.reference.back() - t.output.back(); }

// The sampled PD loop on the linear plant approaches the continuous closed loop
// K kp/(τ s² + (1 + K kd) s + K kp) = ωn²/(s² + 2ζωn s + ωn²) as Ts → 0. With derivative on
// measurement there is no zero, so y(t) = 1 − e^{−ζωn t}(cos ωd t + ζ/√(1−ζ²) sin ωd t).
// The hold and the backward-difference derivative delay the loop by O(Ts); at Ts = 1e-5 s the
// deviation is a few 1e-4 of the step.
TEST(ClosedLoop, LinearPdMatchesTheClosedFormSecondOrderResponse) {
  constexpr double kTs = 1e-5;
  constexpr double kTolerance = 2e-3;  // of a unit step, O(Ts·ωn) discretization, see above
  const double zeta = 0.6, wn = 15.0;
  SimulationOptions options;
  options.duration = 1.0;
  const Trajectory t = simulate_closed_loop(lab_plant(), pd(zeta, wn, kTs), make_step(1.0), options);
  const double wd = wn * std::sqrt(1 - zeta * zeta);
  double worst = 0.0;
  for (std::size_t i = 0; i < t.size(); i += 100) {
    const double s = t.time[i];
    const double exact =
        1 - std::exp(-zeta * wn * s) * (std::cos(wd * s) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * s));
    worst = std::max(worst, std::fabs(t.output[i] - exact));
  }
  EXPECT_LT(worst, kTolerance);
}

TEST(ClosedLoop, SampleTimesAreExactMultiplesAndIncludeTheEnd) {
  SimulationOptions options;
  options.duration = 0.5;
  const Trajectory t = simulate_closed_loop(lab_plant(), pd(0.8, 10, 0.001), make_step(1.0), options);
  ASSERT_EQ(t.size(), 501u);
  EXPECT_DOUBLE_EQ(t.time.back(), 0.5);
  EXPECT_EQ(t.time[0], 0.0);
}

// Lab report: "PD leaves a steady-state error because the voltage cannot overcome friction".
// At rest the motor stays stuck while |kp·e| ≤ Vs, so the error that remains is at most Vs/kp and,
// since the PD drive decays to kp·e at rest, it is non-zero whenever the motor stops short.
TEST(ClosedLoop, PdOnTheFrictionPlantLeavesAnErrorBoundedByTheDeadBand) {
  const double vc = 0.3;
  const PidGains g = pd(0.8, 10, 0.001);
  SimulationOptions options;
  options.duration = 3.0;
  const Trajectory t = simulate_closed_loop(lab_plant(vc, 12.0), g, make_step(1.0), options);
  const double e = final_error(t);
  EXPECT_GT(std::fabs(e), 0.2 * vc / g.kp);   // a visible error, the size of the dead band
  EXPECT_LE(std::fabs(e), vc / g.kp + 1e-12);  // never more than the dead band allows
  EXPECT_EQ(t.velocity.back(), 0.0);           // and the motor is stuck, not still creeping
}

// Lab report: the integral term removes that error (it winds up until the motor breaks free).
TEST(ClosedLoop, PidOnTheFrictionPlantRemovesTheSteadyStateError) {
  const double vc = 0.3;
  SimulationOptions options;
  options.duration = 20.0;
  const Trajectory pd_run = simulate_closed_loop(lab_plant(vc, 12.0), pd(0.6, 15, 0.001), make_step(1.0), options);
  const Trajectory pid_run =
      simulate_closed_loop(lab_plant(vc, 12.0), pid(0.6, 15, 2.0, 0.001), make_step(1.0), options);
  EXPECT_LT(std::fabs(final_error(pid_run)), 0.05 * std::fabs(final_error(pd_run)));
}

// The integral winds up slowly while the motor sticks: the output is frozen for a while, then moves.
TEST(ClosedLoop, IntegralWindsUpUntilTheMotorBreaksFree) {
  PlantModel m = lab_plant(0.3, 12.0);
  m.static_friction = 0.6;
  PidGains g;
  g.kp = 0.4;  // kp·e = 0.4·1 V < Vs: the proportional part alone cannot start the motor
  g.ki = 0.5;
  g.Ts = 0.001;
  SimulationOptions options;
  options.duration = 3.0;
  const Trajectory t = simulate_closed_loop(m, g, make_step(1.0), options);
  // Breakaway when kp·1 + ki·t > Vs → t > (0.6 − 0.4)/0.5 = 0.4 s (integral is ki·Σe·Ts).
  const auto first_motion = std::find_if(t.velocity.begin(), t.velocity.end(), [](double w) { return w != 0.0; });
  ASSERT_NE(first_motion, t.velocity.end());
  const double t_break = t.time[static_cast<std::size_t>(first_motion - t.velocity.begin())];
  EXPECT_NEAR(t_break, 0.4, 0.002);  // two samples: the breakaway is decided at a sample instant
}

// Lab report: a larger p0 responds faster — until the 12 V saturation limits it.
TEST(ClosedLoop, LargerP0IsFasterUntilSaturationLimitsIt) {
  SimulationOptions options;
  options.duration = 3.0;
  auto rise = [&](double p0, double u_max, double step) {
    const Trajectory t = simulate_closed_loop(lab_plant(0.0, u_max), pid(0.6, 15, p0, 0.001), make_step(step), options);
    return step_metrics(t.time, t.reference, t.output).rise_time;
  };
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_LT(rise(2.0, inf, 1.0), rise(1.0, inf, 1.0));
  EXPECT_LT(rise(8.0, inf, 1.0), rise(2.0, inf, 1.0));
  // Saturated: no controller limited to 12 V rises 10→90 % of a 10 rad step faster than full voltage
  // does from rest: θ(t) = K·12·(t − τ(1 − e^{−t/τ})) reaches 9 rad no earlier than this bound.
  const double bound_90 = [] {
    double t = 0.0;
    while (kLabK * 12.0 * (t - kLabTau * (1 - std::exp(-t / kLabTau))) < 9.0) t += 1e-5;
    return t;
  }();
  const double saturated_fast = rise(8.0, 12.0, 10.0);
  const double saturated_slow = rise(2.0, 12.0, 10.0);
  EXPECT_GT(saturated_fast, 0.5 * bound_90);  // rise is 10→90 %, so compare with a margin
  EXPECT_GT(saturated_fast, 2.0 * rise(8.0, inf, 10.0));  // saturation, not p0, now sets the pace
  EXPECT_LT(std::fabs(saturated_fast - saturated_slow), 0.5 * saturated_slow);
}

// An input delay of a non-integer number of samples shifts the open-loop response exactly:
// from rest, θ(t) = K u (s − τ(1 − e^{−s/τ})), s = t − delay.
TEST(OpenLoop, FractionalInputDelayShiftsTheResponseExactly) {
  PlantModel m = lab_plant();
  m.delay = 0.0025;  // 2.5 samples at 1 ms
  SimulationOptions options;
  options.duration = 0.3;
  const Trajectory t = simulate_open_loop(m, make_step(2.0), 0.001, options);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double s = std::max(0.0, t.time[i] - m.delay);
    EXPECT_NEAR(t.output[i], kLabK * 2.0 * (s - kLabTau * (1 - std::exp(-s / kLabTau))), 1e-12) << i;
  }
}

TEST(OpenLoop, WholeSampleDelayEqualsShiftedSamples) {
  PlantModel m = lab_plant(0.2);
  m.delay = 0.003;
  SimulationOptions options;
  options.duration = 0.5;
  const Signal input = make_staircase({1, -1, 2, -2}, 0.1);
  const Trajectory delayed = simulate_open_loop(m, input, 0.001, options);
  m.delay = 0.0;
  const Trajectory direct = simulate_open_loop(m, input, 0.001, options);
  for (std::size_t i = 3; i < delayed.size(); ++i) EXPECT_NEAR(delayed.output[i], direct.output[i - 3], 1e-12);
}

// A disturbance step between two samples is integrated exactly: d acts like an input from T on.
TEST(OpenLoop, DisturbanceBetweenSamplesIsExact) {
  SimulationOptions options;
  options.duration = 0.2;
  options.disturbance = {0.0505, -1.0};
  const Trajectory t = simulate_open_loop(lab_plant(), make_step(1.0), 0.001, options);
  auto ramp = [](double s) { return s <= 0 ? 0.0 : kLabK * (s - kLabTau * (1 - std::exp(-s / kLabTau))); };
  for (std::size_t i = 0; i < t.size(); ++i)
    EXPECT_NEAR(t.output[i], ramp(t.time[i]) - ramp(t.time[i] - 0.0505), 1e-12) << i;
}

TEST(OpenLoop, InputSaturationLimitsTheAppliedVoltage) {
  SimulationOptions options;
  options.duration = 0.1;
  const Trajectory limited = simulate_open_loop(lab_plant(0.0, 3.0), make_step(10.0), 0.001, options);
  const Trajectory three = simulate_open_loop(lab_plant(), make_step(3.0), 0.001, options);
  EXPECT_EQ(limited.output.back(), three.output.back());
  EXPECT_EQ(limited.input.back(), 10.0);  // the log records the command, not the clamped value
}

TEST(Measurement, SeededNoiseIsReproducibleAndHasTheRequestedSpread) {
  SimulationOptions options;
  options.duration = 10.0;
  options.measurement.noise_stddev = 0.01;
  options.measurement.seed = 123;
  PlantModel m = lab_plant();
  const Trajectory a = simulate_open_loop(m, make_step(0.0), 0.001, options);
  const Trajectory b = simulate_open_loop(m, make_step(0.0), 0.001, options);
  EXPECT_EQ(a.output, b.output);
  double sum = 0, sum2 = 0;
  for (double y : a.output) {
    sum += y;
    sum2 += y * y;
  }
  const double n = static_cast<double>(a.size());
  const double stddev = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  EXPECT_NEAR(stddev, 0.01, 0.01 * 5 / std::sqrt(2 * n));  // 5 standard errors of a sample σ
  EXPECT_NEAR(sum / n, 0.0, 5 * 0.01 / std::sqrt(n));
  options.measurement.seed = 124;
  EXPECT_NE(simulate_open_loop(m, make_step(0.0), 0.001, options).output, a.output);
}

TEST(Measurement, QuantizationRoundsToWholeCounts) {
  SimulationOptions options;
  options.duration = 0.5;
  options.measurement.counts_per_unit = 100.0;
  const Trajectory t = simulate_open_loop(lab_plant(), make_step(1.0), 0.001, options);
  for (double y : t.output) EXPECT_NEAR(y * 100.0, std::nearbyint(y * 100.0), 1e-9);
}

// Seeded property: any stabilizing PD from the lab's pole placement gives finite, bounded output
// on the friction plant with saturation.
TEST(ClosedLoopProperty, StabilizingDesignsGiveFiniteBoundedOutputs) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> zeta(0.5, 1.5), wn(8.0, 40.0), vc(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double z = zeta(rng), w = wn(rng);
    if (2 * z * w * kLabTau <= 1.0) continue;
    SimulationOptions options;
    options.duration = 2.0;
    const Trajectory t = simulate_closed_loop(lab_plant(vc(rng), 12.0), pd(z, w, 0.001), make_step(1.0), options);
    for (std::size_t i = 0; i < t.size(); ++i) {
      ASSERT_TRUE(std::isfinite(t.output[i]) && std::isfinite(t.input[i])) << trial;
      ASSERT_LT(std::fabs(t.output[i]), 3.0) << "trial " << trial << " zeta " << z << " wn " << w;
    }
  }
}

// Seeded property: after a saturating step, anti-windup reduces the overshoot.
TEST(ClosedLoopProperty, AntiWindupReducesOvershootAfterSaturation) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> p0(2.0, 6.0), step(3.0, 8.0);
  for (int trial = 0; trial < 10; ++trial) {
    PidGains g = pid(0.7, 15, p0(rng), 0.001);
    g.u_max = 12.0;
    const double amplitude = step(rng);
    SimulationOptions options;
    options.duration = 4.0;
    auto overshoot = [&](AntiWindup mode) {
      g.anti_windup = mode;
      const Trajectory t = simulate_closed_loop(lab_plant(0.0, 12.0), g, make_step(amplitude), options);
      return step_metrics(t.time, t.reference, t.output).overshoot_percent;
    };
    const double none = overshoot(AntiWindup::kNone);
    EXPECT_LT(overshoot(AntiWindup::kClamping), none) << "trial " << trial;
    EXPECT_LT(overshoot(AntiWindup::kBackCalculation), none) << "trial " << trial;
  }
}

// SampledPlant::run() keeps the state in registers and has its own loops for no delay, whole-sample
// and fractional delays; it must give exactly what measure()/apply() give, sample for sample, in
// every feature combination (and fall back correctly around noise and a disturbance).
TEST(ClosedLoopProperty, RunMatchesMeasureAndApplyBitForBit) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 48; ++trial) {
    PlantModel plant = lab_plant(0.3 * unit(rng), trial % 3 == 0 ? 12.0 : 4.0);
    plant.static_friction = plant.coulomb * (1.0 + unit(rng));
    plant.offset = 0.2 * (unit(rng) - 0.5);
    const double Ts = 0.001;
    switch (trial % 4) {  // no delay, whole samples, fractional, less than one sample
      case 0: plant.delay = 0.0; break;
      case 1: plant.delay = 3 * Ts; break;
      case 2: plant.delay = 2.4 * Ts; break;
      default: plant.delay = 0.6 * Ts; break;
    }
    if (trial % 5 == 0) plant.counts_per_unit = 162.97;
    SimulationOptions options;
    options.duration = 1.0;
    if (trial % 6 == 1) options.measurement.noise_stddev = 1e-3;
    if (trial % 7 == 2) options.disturbance = {0.4003, -1.5};
    PidGains gains = pid(0.6, 15.0, trial % 2 == 0 ? 1.0 : 2.0, Ts);
    gains.Tf = 0.002;
    if (trial % 8 == 3) gains.anti_windup = AntiWindup::kBackCalculation;
    const std::size_t n = 1000;

    SampledPlant by_call(plant, Ts, options);
    PidController controller_a(gains);
    std::vector<double> y_call, u_call;
    for (std::size_t k = 0; k < n; ++k) {
      const double y = by_call.measure();
      const double u = controller_a.update(1.0, y);
      y_call.push_back(y);
      u_call.push_back(u);
      by_call.apply(u);
    }
    SampledPlant by_run(plant, Ts, options);
    PidController controller_b(gains);
    std::vector<double> y_run, u_run;
    const std::size_t applied = by_run.run(n, [&](std::size_t, double y) {
      const double u = controller_b.update(1.0, y);
      y_run.push_back(y);
      u_run.push_back(u);
      return u;
    });
    ASSERT_EQ(applied, n) << "trial " << trial;
    ASSERT_EQ(y_run.size(), n);
    for (std::size_t k = 0; k < n; ++k) {
      ASSERT_EQ(y_call[k], y_run[k]) << "trial " << trial << " sample " << k;
      ASSERT_EQ(u_call[k], u_run[k]) << "trial " << trial << " sample " << k;
    }
    EXPECT_EQ(by_call.state().position, by_run.state().position) << "trial " << trial;
    EXPECT_EQ(by_call.state().velocity, by_run.state().velocity) << "trial " << trial;
  }
}

TEST(ClosedLoopProperty, RunStopsWhereTheControllerReturnsNaN) {
  SimulationOptions options;
  SampledPlant plant(lab_plant(0.3, 12.0), 0.001, options);
  PidController controller(pid(0.6, 15.0, 1.0, 0.001));
  const std::size_t applied = plant.run(500, [&](std::size_t i, double y) {
    return i == 123 ? std::numeric_limits<double>::quiet_NaN() : controller.update(1.0, y);
  });
  EXPECT_EQ(applied, 123u);
  EXPECT_EQ(plant.sample_index(), 123);
}

TEST(Signals, StaircaseAndStepValues) {
  const Signal s = make_staircase({1.0, -2.0, 3.0}, 0.5, 0.1);
  EXPECT_EQ(s.at(0.0), 0.0);
  EXPECT_EQ(s.at(0.1), 1.0);
  EXPECT_EQ(s.at(0.6), -2.0);  // 0.1 + 0.5 up to rounding switches at that sample
  EXPECT_EQ(s.at(100.0), 3.0);
  EXPECT_EQ(make_step(2.0, 1.0).at(0.999), 0.0);
}

TEST(Signals, PrbsIsTwoLevelAndChirpBounded) {
  const Signal p = make_prbs(1.5, 0.01, 7, 3);
  for (double t = 0; t < 2.0; t += 0.001) EXPECT_EQ(std::fabs(p.at(t)), 1.5);
  const Signal c = make_chirp(2.0, 0.5, 5.0, 4.0);
  for (double t = 0; t < 4.0; t += 0.001) EXPECT_LE(std::fabs(c.at(t)), 2.0);
  EXPECT_NEAR(c.at(0.25), 2.0 * std::sin(2 * M_PI * (0.5 * 0.25 + 4.5 * 0.0625 / 8.0)), 1e-12);
}

TEST(SimulationErrors, InvalidArgumentsAreRejected) {
  SimulationOptions options;
  options.duration = -1;
  EXPECT_THROW(simulate_closed_loop(lab_plant(), pd(0.8, 10, 0.001), make_step(1), options), InvalidArgument);
  options.duration = 1;
  PlantModel bad = lab_plant();
  bad.tau = 0;
  EXPECT_THROW(simulate_open_loop(bad, make_step(1), 0.001, options), InvalidArgument);
  EXPECT_THROW(simulate_open_loop(lab_plant(), make_step(1), 0.0, options), InvalidArgument);
  EXPECT_THROW(make_staircase({}, 1.0), InvalidArgument);
  EXPECT_THROW(make_prbs(1, 0.01, 40, 1), InvalidArgument);
}

}  // namespace
}  // namespace motortune
