// Tests of identification on logs as they come (issue 15): non-uniform sampling (an Arduino's
// micros() log, dense at rest and sparse at speed), real gaps, the delay in seconds, held samples (a
// sensor refreshed slower than the rows), the sampling summary and the unit hints. Logs are simulated
// here with the plant's exact integrator (KarnoppMotor) over each row interval with the row's input
// held, then seeded noise and encoder quantization.
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../src/identify/fit_data.hpp"
#include "support/cli_run.hpp"
#include "motortune/identify.hpp"
#include "motortune/plant.hpp"

namespace motortune {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kArduinoQuantum = 2.0 * kPi / 400.0;  // a 100-line encoder, 400 counts/rev [rad]

PlantModel truth() {
  PlantModel p;
  p.K = 5.0;
  p.tau = 0.08;
  p.coulomb = 0.5;
  p.static_friction = 0.5;
  p.offset = 0.1;
  return p;
}

// The input of a row at time t.
using InputOf = double (*)(double);
double step6(double t) { return t >= 1.0 ? 6.0 : 0.0; }
double staircase(double t) {
  static const double levels[] = {3.0, -3.0, 6.0, -6.0, 4.5, -1.5, 2.0, -4.5, 1.0, -2.0};
  if (t < 0.5) return 0.0;
  const auto i = static_cast<std::size_t>((t - 0.5) / 1.0) % 10;
  return levels[i];
}

// Simulated rows: `next(t, ω)` the interval after a row at t with velocity ω; the output position
// with white noise σ and quantization q (0: none).
Experiment simulate_rows(const PlantModel& p, InputOf input, double duration, double noise, double quantum,
                         std::uint32_t seed, double (*next)(double, double, std::mt19937&), const char* name) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const KarnoppMotor motor(p);
  MotorState x;
  Experiment e;
  e.source = name;
  for (double t = 0.0; t < duration;) {
    const double u = input(t);
    double y = x.position + noise * normal(rng);
    if (quantum > 0.0) y = quantum * std::round(y / quantum);
    e.time.push_back(t);
    e.input.push_back(u);
    e.output.push_back(y);
    const double h = next(t, x.velocity, rng);
    x = motor.advance(x, u - p.offset, h);
    t += h;
  }
  return e;
}

// An Arduino's loop: 0.23 ms between rows at rest, 7–15 ms at speed (serial printing takes longer
// when the counts change).
double arduino_interval(double, double omega, std::mt19937& rng) {
  if (std::fabs(omega) < 0.5) return 0.23e-3;
  return std::uniform_real_distribution<double>(7e-3, 15e-3)(rng);
}
double uniform_interval(double, double, std::mt19937&) { return 1e-3; }

double steady_speed(const PlantModel& p, double u) { return p.K * (u - p.coulomb - p.offset); }

// Issue 15's acceptance: τ within 5 %, the steady speed K·(6 − Coulomb − offset) within 3 %.
constexpr double kArduinoTau = 0.05;
constexpr double kArduinoSpeed = 0.03;

TEST(IdentifySampling, ArduinoStepLogRecoversTauAndSteadySpeed) {
  const PlantModel p = truth();
  const Experiment e =
      simulate_rows(p, step6, 6.0, 0.0, kArduinoQuantum, 1, arduino_interval, "arduino");
  ASSERT_GT(e.time.size(), 4000u);  // (dense at rest)
  const IdentifyResult r = identify({e}, IdentifyOptions{});
  EXPECT_NE(r.status, IdentifyStatus::kFailed) << r.termination;
  std::printf("  arduino: %zu rows, tau %+.2f %%, speed %+.2f %%, %zu segments, %zu gaps, delay %g s\n",
              e.time.size(), 100.0 * (r.plant.tau / p.tau - 1.0),
              100.0 * (steady_speed(r.plant, 6.0) / steady_speed(p, 6.0) - 1.0), r.fit.segments, r.sampling.gaps,
              r.plant.delay);
  EXPECT_NEAR(r.plant.tau, p.tau, kArduinoTau * p.tau);
  EXPECT_NEAR(steady_speed(r.plant, 6.0), steady_speed(p, 6.0), kArduinoSpeed * steady_speed(p, 6.0));
  // One stretch: no interval of this log is a gap (it was 23 segments in 6 s under "5 medians").
  EXPECT_EQ(r.sampling.gaps, 0u);
  EXPECT_LT(r.sampling.min_interval, 0.3e-3);
  EXPECT_GT(r.sampling.max_interval, 7e-3);
  std::size_t counted = 0;
  for (std::size_t c : r.sampling.histogram_counts) counted += c;
  EXPECT_EQ(counted, e.time.size() - 1);
  EXPECT_GT(r.sampling.histogram_counts.size(), 1u);
  EXPECT_FALSE(r.has_warning(WarningKind::kHeldSamples));
}

// Issue 15's command line: encoder counts against micros(), no input column, the step given as a
// signal. (The CSV rows as an Arduino prints them: counts,micros.)
TEST(IdentifySampling, ArduinoCommandLineRecoversTauAndSteadySpeed) {
  const PlantModel p = truth();
  const Experiment e = simulate_rows(p, step6, 6.0, 0.0, kArduinoQuantum, 8, arduino_interval, "arduino");
  const auto dir = testing::scratch_dir("identify_sampling");
  std::string csv = "counts,micros\n";
  for (std::size_t k = 0; k < e.time.size(); ++k)
    csv += std::to_string(std::lround(e.output[k] / kArduinoQuantum)) + "," +
           std::to_string(std::llround(e.time[k] * 1e6)) + "\n";
  testing::write_text(dir / "arduino.csv", csv);
  const testing::CliRun run = testing::run_cli(
      "identify '" + (dir / "arduino.csv").string() + "' --time 2 --time-scale 1e-6 --output 1 --output-scale "
      "'2*pi/400' --input-signal 'step:amplitude=6,time=1' -o '" + (dir / "model.json").string() + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json model = nlohmann::json::parse(testing::slurp(dir / "model.json"));
  PlantModel fitted;
  fitted.K = model["plant"]["K"].get<double>();
  fitted.tau = model["plant"]["tau"].get<double>();
  fitted.coulomb = model["plant"]["coulomb"].get<double>();
  fitted.offset = model["plant"]["offset"].get<double>();
  std::printf("  cli: tau %+.2f %%, speed %+.2f %%\n", 100.0 * (fitted.tau / p.tau - 1.0),
              100.0 * (steady_speed(fitted, 6.0) / steady_speed(p, 6.0) - 1.0));
  EXPECT_NEAR(fitted.tau, p.tau, kArduinoTau * p.tau);
  EXPECT_NEAR(steady_speed(fitted, 6.0), steady_speed(p, 6.0), kArduinoSpeed * steady_speed(p, 6.0));
  EXPECT_EQ(model["sampling"]["gaps"].get<std::size_t>(), 0u);
  EXPECT_GT(model["sampling"]["max_interval"].get<double>(), 7e-3);
  EXPECT_TRUE(model["identification"]["delay"].is_number());
  std::filesystem::remove_all(dir);
}

// The same motion logged at uniform 1 ms and at the Arduino's intervals: τ within a few % (it moved
// by 32 % under resampling before the sampling was taken as it is).
constexpr double kResamplingTau = 0.03;

TEST(IdentifySampling, NonUniformAndUniformLogsAgreeOnTau) {
  const PlantModel p = truth();
  const Experiment sparse = simulate_rows(p, staircase, 10.5, 1e-3, kArduinoQuantum, 2, arduino_interval, "arduino");
  const Experiment dense = simulate_rows(p, staircase, 10.5, 1e-3, kArduinoQuantum, 2, uniform_interval, "uniform");
  const IdentifyResult a = identify({sparse}, IdentifyOptions{});
  const IdentifyResult b = identify({dense}, IdentifyOptions{});
  std::printf("  tau: non-uniform %.5f, uniform %.5f (truth %.5f); K %.4f vs %.4f\n", a.plant.tau, b.plant.tau, p.tau,
              a.plant.K, b.plant.K);
  EXPECT_NEAR(a.plant.tau, b.plant.tau, kResamplingTau * b.plant.tau);
  EXPECT_NEAR(a.plant.tau, p.tau, kResamplingTau * p.tau);
  EXPECT_NEAR(a.plant.K, p.K, kResamplingTau * p.K);
}

TEST(IdentifySampling, OnlyRealGapsSplitSegments) {
  const PlantModel p = truth();
  Experiment e = simulate_rows(p, staircase, 6.5, 1e-3, 0.0, 3, uniform_interval, "gap");
  // Drop 0.5 s of rows in the middle: a logger that stalled (the input changed unseen at t = 3.5).
  Experiment cut = e;
  cut.time.clear(), cut.input.clear(), cut.output.clear();
  for (std::size_t k = 0; k < e.time.size(); ++k)
    if (e.time[k] < 3.2 || e.time[k] > 3.7)
      cut.time.push_back(e.time[k]), cut.input.push_back(e.input[k]), cut.output.push_back(e.output[k]);
  const IdentifyResult r = identify({cut}, IdentifyOptions{});
  EXPECT_EQ(r.sampling.gaps, 1u);
  EXPECT_GT(r.sampling.gap_threshold, 0.05);  // (2 τ of the initial guess, τ ≈ 0.08 s)
  EXPECT_LT(r.sampling.gap_threshold, 0.5);
  EXPECT_NEAR(r.plant.tau, p.tau, 0.02 * p.tau);
}

// A sensor refreshed every 20 ms, logged at 200 Hz, at a phase of its own (the refresh comes 2.3 ms
// after a row): each row shows the last refreshed value. Issue 15: K within 3 %, τ within 7 %.
constexpr double kHeldGain = 0.03;
constexpr double kHeldTau = 0.07;

Experiment held_log(std::uint32_t seed, double noise) {
  const PlantModel p = truth();
  // The truth at 1 ms (rows every 5th step), the sensor sampled at its refresh instants.
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const KarnoppMotor motor(p);
  MotorState x;
  Experiment e;
  e.source = "held";
  double held = 0.0;
  const double period = 0.02, phase = 0.0023;
  double next_refresh = phase;
  const double h = 1e-4;
  double u = 0.0;
  for (int i = 0; i * h < 20.5; ++i) {
    const double t = i * h;
    if (t + 1e-12 >= next_refresh) {
      held = x.position + noise * normal(rng);
      next_refresh += period;
    }
    if (i % 50 == 0) {  // a row every 5 ms: the input is applied there and held
      u = staircase(t);
      e.time.push_back(t);
      e.input.push_back(u);
      e.output.push_back(held);
    }
    x = motor.advance(x, u - p.offset, h);
  }
  return e;
}

TEST(IdentifySampling, HeldPositionRecoversKAndTau) {
  const PlantModel p = truth();
  const Experiment e = held_log(4, 1e-3);
  const IdentifyResult r = identify({e}, IdentifyOptions{});
  std::printf("  held: K %+.2f %%, tau %+.2f %%, delay %g s, %zu of %zu rows fitted, refresh %g s\n",
              100.0 * (r.plant.K / p.K - 1.0), 100.0 * (r.plant.tau / p.tau - 1.0), r.plant.delay,
              r.sampling.fitted_samples, r.sampling.rows, r.sampling.refresh_period);
  EXPECT_NEAR(r.plant.K, p.K, kHeldGain * p.K);
  EXPECT_NEAR(r.plant.tau, p.tau, kHeldTau * p.tau);
  EXPECT_NEAR(r.sampling.refresh_period, 0.02, 1e-9);
  EXPECT_TRUE(r.has_warning(WarningKind::kHeldSamples));
  // About one row in four is fresh.
  const auto rows = static_cast<double>(r.sampling.rows);
  EXPECT_NEAR(static_cast<double>(r.sampling.fitted_samples), rows / 4.0, 0.05 * rows);
}

// A coarse encoder (100 counts/rev) at 500 Hz repeats values at low speed too, in runs of every
// length: no refresh, every row fitted (the shared gkeiel logs were taken for held before the
// regularity test).
double rows_500hz(double, double, std::mt19937&) { return 2e-3; }
TEST(IdentifySampling, CoarseEncoderIsNotHeld) {
  const Experiment e = simulate_rows(truth(), staircase, 10.5, 0.0, 2.0 * kPi / 100.0, 7, rows_500hz, "coarse");
  const IdentifyResult r = identify({e}, IdentifyOptions{});
  EXPECT_FALSE(r.has_warning(WarningKind::kHeldSamples));
  EXPECT_TRUE(std::isnan(r.sampling.refresh_period));
  EXPECT_EQ(r.sampling.fitted_samples, r.sampling.rows);
}

// σ of the residuals is the sensor's on the fresh samples: the repeats would add their own copies
// (and the staircase in time its model error). Within 20 %: noise 2 mrad against quantization-free
// residuals of a model that is exact but for the refresh lag.
TEST(IdentifySampling, HeldSamplesSigmaFromFreshSamplesOnly) {
  constexpr double kNoise = 2e-3;
  const Experiment e = held_log(5, kNoise);
  const IdentifyResult r = identify({e}, IdentifyOptions{});
  std::printf("  held sigma %.3g (noise %.3g), %zu samples fitted\n", r.residual_stddev, kNoise, r.fit.samples);
  EXPECT_NEAR(r.residual_stddev, kNoise, 0.2 * kNoise);
  EXPECT_LT(r.fit.samples, r.sampling.rows / 3);
}

// A log whose time is in µs read as seconds: τ comes out near 8e4 s, and a typed hint names the scale.
TEST(IdentifySampling, TimeInMicrosecondsGetsAHint) {
  Experiment e = simulate_rows(truth(), staircase, 6.5, 1e-3, 0.0, 6, uniform_interval, "us");
  for (double& t : e.time) t *= 1e6;
  const IdentifyResult r = identify({e}, IdentifyOptions{});
  ASSERT_TRUE(r.has_warning(WarningKind::kImplausibleUnits, "tau")) << r.plant.tau;
  for (const Warning& w : r.warnings)
    if (w.kind == WarningKind::kImplausibleUnits) {
      EXPECT_EQ(w.parameters.at("time_scale"), 1e-6) << w.message;
      EXPECT_NE(w.message.find("--time-scale 1e-06"), std::string::npos) << w.message;
    }
  const IdentifyResult fine = identify({simulate_rows(truth(), staircase, 6.5, 1e-3, 0.0, 6, uniform_interval, "s")},
                                       IdentifyOptions{});
  EXPECT_FALSE(fine.has_warning(WarningKind::kImplausibleUnits));
}

// A delay of 2.5 rows (2.5 ms at 1 ms): the whole-step search lands next to it, the refinement on it
// (to 1/8 of a step), with K and τ as without delay.
TEST(IdentifySampling, FractionalDelayIsFoundInSeconds) {
  PlantModel p = truth();
  const double delay = 0.0025, row = 1e-3, h = 0.5e-3;  // (the delay is 5 fine steps exactly)
  const KarnoppMotor motor(p);
  MotorState x;
  Experiment e;
  e.source = "delayed";
  std::mt19937 rng(9);
  std::normal_distribution<double> normal(0.0, 1e-3);
  for (int i = 0; i * h < 6.5; ++i) {
    const double t = i * h;
    if (i % 2 == 0) {
      e.time.push_back(t);
      e.input.push_back(staircase(t));
      e.output.push_back(x.position + normal(rng));
    }
    const int applied = (i - static_cast<int>(std::lround(delay / h))) / 2;  // the row in force at t − delay
    const double u = applied >= 0 ? e.input[static_cast<std::size_t>(applied)] : 0.0;
    x = motor.advance(x, u - p.offset, h);
  }
  const IdentifyResult r = identify({e}, IdentifyOptions{});
  std::printf("  delay %.6g s (truth %.6g), K %+.2f %%, tau %+.2f %%\n", r.plant.delay, delay,
              100.0 * (r.plant.K / p.K - 1.0), 100.0 * (r.plant.tau / p.tau - 1.0));
  EXPECT_NEAR(r.plant.delay, delay, 0.125 * row + 1e-12);
  EXPECT_NEAR(r.plant.K, p.K, 0.01 * p.K);
  EXPECT_NEAR(r.plant.tau, p.tau, 0.01 * p.tau);
}

// The delayed input between rows: a delay of 2.5 intervals splits each interval into two pieces at
// the delayed input's changes, and a delay of whole intervals is one piece per interval.
TEST(IdentifySampling, DelayedInputSplitsIntervalsAtDelayedChanges) {
  identification::Series s;
  for (int k = 0; k < 6; ++k) s.ti.push_back(0.001 * k), s.ui.push_back(k);
  s.t = s.ti;
  s.tolerance = 1e-9;
  std::vector<std::pair<double, double>> pieces;
  identification::DelayedInput half(s, 0.0025, s.t[3]);
  half.over(s.t[3], s.t[4], [&](double u, double h) { pieces.push_back({u, h}); });
  ASSERT_EQ(pieces.size(), 2u);
  EXPECT_EQ(pieces[0].first, 0.0);  // u(t − 2.5 ms) on [3, 3.5) ms: row 0
  EXPECT_NEAR(pieces[0].second, 0.0005, 1e-15);
  EXPECT_EQ(pieces[1].first, 1.0);
  EXPECT_NEAR(pieces[1].second, 0.0005, 1e-15);
  pieces.clear();
  identification::DelayedInput whole(s, 0.002, s.t[3]);
  whole.over(s.t[3], s.t[4], [&](double u, double h) { pieces.push_back({u, h}); });
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0].first, 1.0);
  EXPECT_EQ(s.input(3, 0.0025), 0.0);
  EXPECT_EQ(s.input(3, 0.002), 1.0);
}

}  // namespace
}  // namespace motortune
