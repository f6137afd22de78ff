// Tests of experiments/lab_report: the qualitative findings of the lab report, re-run on the lab plant
// with friction (datasets/lab_plant.model.json: K 4.9, τ 0.085, Vc = Vs = 0.3 V, 12 V, 1024-count
// encoder), Ts = 1 ms. The experiment code is linked in by experiments/lab_report/CMakeLists.txt; when
// the experiments are not built (MOTORTUNE_BUILD_EXPERIMENTS=OFF) these tests skip.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#if __has_include("lab_experiments.hpp")
#include "lab_experiments.hpp"
#include "motortune/io/json_files.hpp"
#define LAB_EXPERIMENTS_AVAILABLE 1
#endif

#ifdef LAB_EXPERIMENTS_AVAILABLE
namespace {

motortune::PlantModel lab_plant() {
  return motortune::io::read_model_file(std::string(MOTORTUNE_SOURCE_DIR) + "/datasets/lab_plant.model.json").plant;
}

double encoder_count(const motortune::PlantModel& plant) { return 1.0 / plant.counts_per_unit; }  // [rad]

}  // namespace

TEST(LabReport, KpAloneErrorStaysInsideTheDeadBandAndShrinksWithKp) {
  const auto plant = lab_plant();
  ASSERT_GT(plant.static_friction, 0.0);
  ASSERT_GT(plant.counts_per_unit, 0.0);
  const double count = encoder_count(plant);
  const auto rows = lab::kp_alone(plant, {1.0, 1.5, 2.0, 2.5});
  ASSERT_EQ(rows.size(), 4u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double error = rows[i].steady_state_error;
    SCOPED_TRACE("kp " + std::to_string(rows[i].kp));
    // Dead band: the motor stops once |kp·e| ≤ Vs; the controller sees the angle to one count.
    EXPECT_LE(std::fabs(error), plant.static_friction / rows[i].kp + count);
    // Friction leaves a real error, not a rounding artefact of the encoder.
    EXPECT_GT(std::fabs(error), count);
    if (i > 0) {
      EXPECT_LT(std::fabs(error), std::fabs(rows[i - 1].steady_state_error));
    }
  }
  // The lab's observation "the voltage cannot overcome friction": for the damped loops (kp ≤ 2, no
  // linear overshoot worth the name once friction brakes) the motor stops short of the target.
  for (std::size_t i = 0; i < 3; ++i) EXPECT_GT(rows[i].steady_state_error, 0.0) << "kp " << rows[i].kp;
}

TEST(LabReport, PidRemovesTheLoadErrorThatPdKeeps) {
  const auto plant = lab_plant();
  const double count = encoder_count(plant);
  const auto pd = motortune::design_pd(plant.K, plant.tau, 0.6, 15.0);
  const auto pid = motortune::design_pid(plant.K, plant.tau, 0.6, 15.0, 2.0);
  const auto result = lab::disturbance(plant, lab::lab_controller(plant, pd.kp, 0.0, pd.kd),
                                       lab::lab_controller(plant, pid.kp, pid.ki, pid.kd), 3.0, -1.5, 6.0);
  // PD at rest holds the load with kp·e alone: kp·e = |d| ± Vs.
  const double load = std::fabs(result.amplitude);
  EXPECT_GE(result.pd_error, (load - plant.static_friction) / pd.kp - count);
  EXPECT_LE(result.pd_error, (load + plant.static_friction) / pd.kp + count);
  // PID: the integral takes the load over, back to within one encoder count.
  EXPECT_LE(std::fabs(result.pid_error), count);
  EXPECT_LT(std::fabs(result.pid_error), 0.1 * result.pd_error);
}

TEST(LabReport, RiseTimeFallsWithP0UntilTheVoltageLimitStopsIt) {
  const auto plant = lab_plant();
  const auto rows = lab::p0_sweep(plant, 0.6, 15.0, {1, 2, 5, 10, 20, 50, 100, 200});
  std::size_t first_saturated = rows.size();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].nonlinear.metrics.saturated_fraction > 0.0) {
      first_saturated = i;
      break;
    }
  }
  ASSERT_LT(first_saturated, rows.size()) << "no p0 of the sweep reaches the 12 V limit";
  ASSERT_GE(first_saturated, 2u) << "the lab's designs p0 = 1, 2 must not saturate";
  for (std::size_t i = 1; i < first_saturated; ++i)
    EXPECT_LT(rows[i].nonlinear.metrics.rise_time, rows[i - 1].nonlinear.metrics.rise_time) << "p0 " << rows[i].p0;
  const double last_free = rows[first_saturated - 1].nonlinear.metrics.rise_time;
  // "Stops improving": no saturated run is more than 10 % faster than the last unsaturated one, while
  // the same gains without the limit are more than 10 % faster than with it (so it is the 12 V limit,
  // not the design, that stops the improvement).
  constexpr double kImprovementTolerance = 0.9;
  constexpr double kLimitMargin = 1.1;
  for (std::size_t i = first_saturated; i < rows.size(); ++i) {
    SCOPED_TRACE("p0 " + std::to_string(rows[i].p0));
    EXPECT_GT(rows[i].nonlinear.metrics.saturated_fraction, 0.0);
    EXPECT_GE(rows[i].nonlinear.metrics.rise_time, kImprovementTolerance * last_free);
    EXPECT_GT(rows[i].nonlinear.metrics.rise_time, kLimitMargin * rows[i].linear.rise_time);
  }
}

TEST(LabReport, LinearPdLoopReproducesTheSecondOrderTheory) {
  const auto plant = lab_plant();
  constexpr double kOvershootTolerance = 0.5;  // [% points]: the 1 ms hold adds a little phase lag
  constexpr double kRiseTolerance = 0.002;     // two samples at 1 kHz
  // Golden overshoots of the second-order step, 100·exp(−πζ/√(1−ζ²)) evaluated by hand (the
  // textbook tables, e.g. Ogata, Modern Control Engineering, §5-3: ζ 0.6 → 9.48 %, ζ 0.8 → 1.52 %), so
  // a wrong formula in lab::pd_design shows here rather than being compared with itself.
  constexpr double kGoldenTolerance = 1e-3;  // [% points]: the golden values' last digit
  struct Case {
    double zeta, wn, overshoot;
  };
  for (const Case& c : {Case{0.8, 10.0, 1.5165}, Case{0.6, 15.0, 9.4780}}) {
    const double zeta = c.zeta;
    const auto row = lab::pd_design(plant, zeta, c.wn);
    EXPECT_NEAR(row.theory.overshoot_percent, c.overshoot, kGoldenTolerance) << "zeta " << zeta;
    EXPECT_NEAR(row.linear.metrics.overshoot_percent, row.theory.overshoot_percent, kOvershootTolerance);
    EXPECT_NEAR(row.linear.metrics.rise_time, row.theory.rise_time_10_90, kRiseTolerance);
    // The 0→100 % rise time is later than the 10→90 % one for these ζ.
    EXPECT_GT(row.theory.rise_time_0_100, row.theory.rise_time_10_90);
  }
}

TEST(LabReport, IntegralWindsUpUntilTheMotorBreaksFreeAsPredicted) {
  auto plant = lab_plant();
  plant.static_friction = 0.6;
  const auto design = motortune::design_pid(plant.K, plant.tau, 0.6, 15.0, 1.0);
  const auto result = lab::windup(plant, lab::lab_controller(plant, design.kp, design.ki, design.kd), 0.1, 2.0);
  ASSERT_FALSE(result.moved_before_integral);
  ASSERT_FALSE(std::isnan(result.measured_breakaway));
  // t = (Vs − kp·e)/(ki·e); the discrete integral adds ki·Ts·e from the first sample on, so the sampled
  // break-away comes within one sample before the continuous prediction.
  EXPECT_NEAR(result.measured_breakaway, result.predicted_breakaway, lab::kSampleTime);
  EXPECT_GT(result.command_at_breakaway, plant.static_friction);
}

#else
TEST(LabReport, SkippedWithoutExperiments) {
  GTEST_SKIP() << "experiments/lab_report is not built (MOTORTUNE_BUILD_EXPERIMENTS=OFF)";
}
#endif
