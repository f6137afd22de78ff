// Tests of plant identification (identify.hpp, io/identify_json.hpp): round trips on simulated logs
// with known truth (seeded noise and encoder quantization), closed loop, velocity-only, irregular and
// delayed logs, bad data, uncertainty, and the real datasets in MOTORTUNE_SHARED_DATASETS.
#include "motortune/identify.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "motortune/error.hpp"
#include "motortune/io/identify_json.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/pid.hpp"
#include "motortune/simulation.hpp"
#include "support/dataset_logs.hpp"
#include "support/lab_truth.hpp"

namespace motortune {
namespace {

// Issue 3 acceptance tolerances.
constexpr double kGainTolerance = 0.01;     // K and τ within 1 %
constexpr double kCoulombTolerance = 0.05;  // Coulomb within 5 %
constexpr double kOffsetTolerance = 0.02;   // offset within 0.02 V
constexpr double kPi = 3.14159265358979323846;

// The lab's plant (lab report: K 4.9 rad/(V·s), τ 0.085 s) with the friction and offset of a small
using test_support::lab_truth;

// 2048-line quadrature encoder: 8192 counts/rev; noise 1 mrad.
constexpr double kCountsPerRad = 8192.0 / (2.0 * kPi);
constexpr double kNoise = 1e-3;  // [rad]

Experiment to_experiment(const Trajectory& tr, const std::string& name) {
  Experiment e;
  e.source = name;
  e.time = tr.time;
  e.input = tr.input;
  e.output = tr.output;
  return e;
}

SimulationOptions noisy(std::uint64_t seed, double duration) {
  SimulationOptions options;
  options.duration = duration;
  options.measurement.noise_stddev = kNoise;
  options.measurement.counts_per_unit = kCountsPerRad;
  options.measurement.seed = seed;
  return options;
}

// Both polarities, several amplitudes (what the friction terms need).
Signal staircase() {
  return make_staircase({2.0, -2.0, 4.0, -4.0, 6.0, -3.0, 1.5, -6.0, 3.0, -1.0, 5.0, -5.0}, 0.5);
}

Trajectory staircase_log(const PlantModel& truth, std::uint64_t seed, double duration = 6.0) {
  return simulate_open_loop(truth, staircase(), 0.001, noisy(seed, duration));
}

// PD designs of the lab report: kp = τωn²/K, kd = (2ζωnτ − 1)/K.
PidGains lab_pd(double kp, double kd) {
  PidGains gains;
  gains.kp = kp;
  gains.kd = kd;
  gains.Ts = 0.001;
  gains.Tf = 0.005;
  return gains;
}
const PidGains kPdSlow = lab_pd(1.735, 0.0735);  // ζ 0.8, ωn 10
const PidGains kPdFast = lab_pd(3.903, 0.108);   // ζ 0.6, ωn 15

Trajectory closed_loop_log(const PlantModel& truth, const PidGains& gains, std::uint64_t seed,
                           double duration = 8.0) {
  const Signal reference = make_staircase({1.0, -1.0, 2.0, 0.0, -2.0, 0.5, 3.0, -0.5}, 1.0);
  return simulate_closed_loop(truth, gains, reference, noisy(seed, duration));
}

void expect_round_trip(const IdentifyResult& r, const PlantModel& truth) {
  EXPECT_EQ(r.status, IdentifyStatus::kConverged) << r.termination;
  EXPECT_NEAR(r.plant.K, truth.K, kGainTolerance * truth.K);
  EXPECT_NEAR(r.plant.tau, truth.tau, kGainTolerance * truth.tau);
  EXPECT_NEAR(r.plant.coulomb, truth.coulomb, kCoulombTolerance * truth.coulomb);
  EXPECT_NEAR(r.plant.offset, truth.offset, kOffsetTolerance);
  EXPECT_NEAR(r.plant.delay, truth.delay, 1e-9);
  std::printf("  K %+.3f %%  tau %+.3f %%  Vc %+.3f %%  offset %+.4f V  delay %d  fit %.2f %%  it %d\n",
              100.0 * (r.plant.K / truth.K - 1.0), 100.0 * (r.plant.tau / truth.tau - 1.0),
              100.0 * (r.plant.coulomb / truth.coulomb - 1.0), r.plant.offset - truth.offset,
              r.delay_samples, r.fit.nrmse_fit_percent, r.iterations);
}

TEST(Identify, OpenLoopStaircaseRoundTrip) {
  const PlantModel truth = lab_truth();
  for (std::uint64_t seed : {11u, 12u}) {
    const IdentifyResult r = identify({to_experiment(staircase_log(truth, seed), "staircase")}, {});
    expect_round_trip(r, truth);
    EXPECT_GT(r.fit.nrmse_fit_percent, 99.0);
    EXPECT_TRUE(r.warnings.empty()) << r.warnings.front().message;
  }
}

TEST(Identify, ClosedLoopPdRoundTrip) {
  const PlantModel truth = lab_truth();
  for (const PidGains& gains : {kPdSlow, kPdFast}) {
    const IdentifyResult r = identify({to_experiment(closed_loop_log(truth, gains, 21), "pd")}, {});
    expect_round_trip(r, truth);
    EXPECT_GT(r.fit.nrmse_fit_percent, 99.0);
  }
}

TEST(Identify, FindsWholeSampleDelay) {
  PlantModel truth = lab_truth();
  truth.delay = 0.003;  // 3 samples at 1 kHz
  const IdentifyResult r = identify({to_experiment(staircase_log(truth, 5), "delayed")}, {});
  expect_round_trip(r, truth);
  EXPECT_EQ(r.delay_samples, 3);
}

TEST(Identify, VelocityOnlyLogRoundTrip) {
  const PlantModel truth = lab_truth();
  const Trajectory tr = staircase_log(truth, 3);
  Experiment e = to_experiment(tr, "velocity");
  NormalNoise noise(99);
  constexpr double kVelocityNoise = 0.05;  // [rad/s], a tachometer's ripple
  for (std::size_t k = 0; k < tr.size(); ++k) e.output[k] = tr.velocity[k] + kVelocityNoise * noise.next();
  IdentifyOptions options;
  options.output_kind = OutputKind::kVelocity;
  const IdentifyResult r = identify({e}, options);
  expect_round_trip(r, truth);
}

TEST(Identify, IrregularSamplingUsesRealIntervals) {
  // Keep a random half of the samples, always the first of each input level: the input is still
  // exactly held between the remaining samples, at irregular intervals.
  const PlantModel truth = lab_truth();
  const Trajectory tr = staircase_log(truth, 8);
  Experiment e;
  e.source = "irregular";
  NormalNoise pick(5);
  for (std::size_t k = 0; k < tr.size(); ++k) {
    const bool switching = k == 0 || tr.input[k] != tr.input[k - 1];
    if (switching || pick.uniform() < 0.5) {
      e.time.push_back(tr.time[k]);
      e.input.push_back(tr.input[k]);
      e.output.push_back(tr.output[k]);
    }
  }
  ASSERT_LT(e.time.size(), tr.size() * 6 / 10);
  IdentifyOptions options;
  options.delay_samples = 0;  // a whole-sample delay is not meaningful at irregular intervals
  const IdentifyResult r = identify({e}, options);
  expect_round_trip(r, truth);
}

TEST(Identify, SeveralExperimentsFitJointly) {
  const PlantModel truth = lab_truth();
  const IdentifyResult r = identify({to_experiment(staircase_log(truth, 31, 3.0), "first"),
                                     to_experiment(closed_loop_log(truth, kPdSlow, 32, 4.0), "second")},
                                    {});
  expect_round_trip(r, truth);
  ASSERT_EQ(r.traces.size(), 2u);
  EXPECT_EQ(r.traces[1].source, "second");
}

TEST(Identify, FrictionNoneOnLinearPlant) {
  PlantModel truth = lab_truth();
  truth.coulomb = truth.static_friction = 0.0;
  IdentifyOptions options;
  options.friction = FrictionModel::kNone;
  const IdentifyResult r = identify({to_experiment(staircase_log(truth, 4), "linear")}, options);
  EXPECT_NEAR(r.plant.K, truth.K, kGainTolerance * truth.K);
  EXPECT_NEAR(r.plant.tau, truth.tau, kGainTolerance * truth.tau);
  EXPECT_NEAR(r.plant.offset, truth.offset, kOffsetTolerance);
  EXPECT_EQ(r.names, (std::vector<std::string>{"K", "tau", "offset"}));
}

TEST(Identify, StictionModelSeesBreakAwayAboveCoulomb) {
  // The smooth model reproduces break-away only approximately (plant.hpp), and this closed-loop log does
  // not show it at all: the PD drive jumps past Vs at every set-point step (measured: Vs 0.94 for a
  // true 0.6; the exact model fits the log as well anywhere from 0.46 to beyond 1.48). So K, τ, Vc are
  // held to the round-trip tolerances, and Vs must come with a warning and a stddev that covers that.
  PlantModel truth = lab_truth();
  truth.static_friction = 0.6;
  IdentifyOptions options;
  options.friction = FrictionModel::kStiction;
  const IdentifyResult r = identify({to_experiment(closed_loop_log(truth, kPdSlow, 22), "stiction")}, options);
  ASSERT_EQ(r.names, (std::vector<std::string>{"K", "tau", "coulomb", "static", "offset"}));
  std::printf("  stiction: K %.4g tau %.4g Vc %.4g Vs %.4g offset %.4g fit %.2f %%\n", r.plant.K, r.plant.tau,
              r.plant.coulomb, r.plant.static_friction, r.plant.offset, r.fit.nrmse_fit_percent);
  EXPECT_NEAR(r.plant.K, truth.K, kGainTolerance * truth.K);
  EXPECT_NEAR(r.plant.tau, truth.tau, kGainTolerance * truth.tau);
  EXPECT_NEAR(r.plant.coulomb, truth.coulomb, kCoulombTolerance * truth.coulomb);
  EXPECT_NEAR(r.plant.offset, truth.offset, kOffsetTolerance);
  // (Whether Vs comes out above Vc depends on which fits this log better, the smooth stiction model or
  // the exact Coulomb model it contains: stiction never fits worse than Coulomb, issue 12. Either way
  // the log does not determine Vs, and the result must say so.)
  EXPECT_GE(r.plant.static_friction, r.plant.coulomb);
  EXPECT_TRUE(r.has_warning(WarningKind::kStaticUndetermined, "static"));
  EXPECT_LE(std::fabs(r.plant.static_friction - truth.static_friction), 2.0 * r.stddev[3]);  // honest: within 2σ
}

TEST(Identify, AsymmetricCoulombIsEquivalentCoulombAndOffset) {
  // Vc+ = Vc + offset, Vc− = Vc − offset (header): 0.5 and 0.3 for the lab truth.
  const PlantModel truth = lab_truth();
  IdentifyOptions options;
  options.friction = FrictionModel::kAsymmetric;
  const IdentifyResult r = identify({to_experiment(staircase_log(truth, 6), "asym")}, options);
  EXPECT_NEAR(r.coulomb_positive, 0.5, kCoulombTolerance * 0.5);
  EXPECT_NEAR(r.coulomb_negative, 0.3, kCoulombTolerance * 0.3);
  EXPECT_NEAR(r.plant.offset, truth.offset, kOffsetTolerance);
}

TEST(Identify, HuberLossResistsOutliers) {
  const PlantModel truth = lab_truth();
  Experiment e = to_experiment(staircase_log(truth, 9), "outliers");
  for (std::size_t k = 100; k < e.output.size(); k += 250) e.output[k] += (k % 500 == 100 ? 0.5 : -0.5);
  IdentifyOptions options;
  options.huber_scale = 3.0 * kNoise;
  const IdentifyResult robust = identify({e}, options);
  expect_round_trip(robust, truth);
}

TEST(Identify, WindowRestrictsTheFit) {
  const PlantModel truth = lab_truth();
  IdentifyOptions options;
  options.window_start = 1.0;
  options.window_end = 4.0;
  const IdentifyResult r = identify({to_experiment(staircase_log(truth, 13), "window")}, options);
  EXPECT_EQ(r.fit.samples, 3001u);  // t = 1.000 … 4.000 at 1 kHz
  EXPECT_NEAR(r.plant.K, truth.K, kGainTolerance * truth.K);
}

TEST(Identify, UncertaintyIsConsistent) {
  const PlantModel truth = lab_truth();
  const IdentifyResult r = identify({to_experiment(staircase_log(truth, 14), "cov")}, {});
  ASSERT_EQ(r.names, (std::vector<std::string>{"K", "tau", "coulomb", "offset"}));
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    EXPECT_TRUE(std::isfinite(r.stddev[i]) && r.stddev[i] > 0.0) << r.names[i];
    EXPECT_NEAR(r.correlation[i][i], 1.0, 1e-12);
    for (std::size_t j = 0; j < r.names.size(); ++j) {
      EXPECT_NEAR(r.correlation[i][j], r.correlation[j][i], 1e-12);
      EXPECT_LE(std::fabs(r.correlation[i][j]), 1.0 + 1e-12);
    }
  }
  // The errors are a few σ at most (σ from the residual variance; 6σ leaves no flaky seed).
  EXPECT_LT(std::fabs(r.plant.K - truth.K), 6.0 * r.stddev[0]);
  EXPECT_LT(std::fabs(r.plant.tau - truth.tau), 6.0 * r.stddev[1]);
  // Residual σ ≈ noise ⊕ quantization (1 mrad and 1/√12 count = 0.22 mrad).
  const double expected = std::hypot(kNoise, 1.0 / (kCountsPerRad * std::sqrt(12.0)));
  EXPECT_NEAR(r.residual_stddev, expected, 0.1 * expected);
}

TEST(Identify, OneDirectionWarnsAboutFrictionExcitation) {
  const PlantModel truth = lab_truth();
  const Trajectory tr =
      simulate_open_loop(truth, make_staircase({2.0, 4.0, 1.0, 6.0, 3.0}, 0.5), 0.001, noisy(15, 2.5));
  const IdentifyResult r = identify({to_experiment(tr, "forward")}, {});
  EXPECT_TRUE(r.has_warning(WarningKind::kNoReversal));
  EXPECT_TRUE(r.has_warning(WarningKind::kUnresolvedParameters, "coulomb"));
  EXPECT_TRUE(r.has_warning(WarningKind::kUnresolvedParameters, "offset"));
  // Only their sum is determined (the drive while moving is u − Vc − offset): it is fitted, and K and
  // τ, which the staircase resolves, keep their stddev; the pair's are null.
  ASSERT_EQ(r.names.size(), 4u);
  EXPECT_NEAR(r.values[2] + r.values[3], truth.coulomb + truth.offset, kOffsetTolerance);
  EXPECT_NEAR(r.values[0], truth.K, kGainTolerance * truth.K);
  EXPECT_TRUE(std::isfinite(r.stddev[0]) && std::isfinite(r.stddev[1]));
  EXPECT_TRUE(std::isnan(r.stddev[2]) && std::isnan(r.stddev[3]));
  EXPECT_TRUE(std::isnan(r.correlation[2][3]));
}

TEST(Identify, ValidationOnHeldOutLog) {
  const PlantModel truth = lab_truth();
  const IdentifyResult r = identify({to_experiment(staircase_log(truth, 16), "train")}, {});
  IdentifyOptions options;
  options.horizon = r.fit.horizon;
  const FitFigures held_out =
      evaluate_fit(r.plant, {to_experiment(closed_loop_log(truth, kPdSlow, 17), "test")}, options);
  EXPECT_GT(held_out.nrmse_fit_percent, 99.0);
  PlantModel wrong = r.plant;
  wrong.K *= 1.3;
  const FitFigures worse =
      evaluate_fit(wrong, {to_experiment(closed_loop_log(truth, kPdSlow, 17), "test")}, options);
  EXPECT_LT(worse.nrmse_fit_percent, held_out.nrmse_fit_percent);
}

// ----- bad data --------------------------------------------------------------------------------------

Experiment small_log() {
  Experiment e = to_experiment(staircase_log(lab_truth(), 1, 1.0), "log.csv");
  for (std::size_t k = 0; k < e.time.size(); ++k) e.line.push_back(k + 2);  // header on line 1
  e.time_column = 1;
  e.input_column = 2;
  e.output_column = 3;
  return e;
}

std::string data_error(const Experiment& e, IdentifyOptions options = {}) {
  try {
    (void)identify({e}, options);
  } catch (const DataError& error) {
    return error.what();
  }
  return "(no DataError)";
}

TEST(Identify, RefusesConstantInputNamingTheInseparableParameters) {
  Experiment e = small_log();
  for (double& u : e.input) u = 3.0;
  const std::string message = data_error(e);
  EXPECT_NE(message.find("log.csv"), std::string::npos) << message;
  EXPECT_NE(message.find("never changes"), std::string::npos) << message;
  EXPECT_NE(message.find("cannot be separated from the friction and the offset"), std::string::npos) << message;
  EXPECT_NE(message.find("both polarities and several amplitudes"), std::string::npos) << message;
}

TEST(Identify, RefusesAnOutputThatNeverMoves) {
  Experiment e = small_log();
  for (double& y : e.output) y = 0.25;
  const std::string message = data_error(e);
  EXPECT_NE(message.find("log.csv: the output (column 3) never changes"), std::string::npos) << message;
}

TEST(Identify, RefusesTimeNotIncreasingWithLineAndColumn) {
  Experiment e = small_log();
  e.time[10] = e.time[9];
  const std::string message = data_error(e);
  EXPECT_NE(message.find("log.csv:12:1: time"), std::string::npos) << message;
  EXPECT_NE(message.find("strictly increasing"), std::string::npos) << message;
}

TEST(Identify, RefusesTooFewSamples) {
  Experiment e = small_log();
  e.time.resize(5);
  e.input.resize(5);
  e.output.resize(5);
  e.line.resize(5);
  EXPECT_NE(data_error(e).find("too few samples (5)"), std::string::npos) << data_error(e);
}

TEST(Identify, RefusesNonFiniteValues) {
  Experiment e = small_log();
  e.output[7] = std::nan("");
  EXPECT_NE(data_error(e).find("log.csv:9:3: output is not a finite number"), std::string::npos)
      << data_error(e);
}

TEST(Identify, RejectsOptionsOutOfDomain) {
  IdentifyOptions options;
  options.huber_scale = -1.0;
  EXPECT_THROW((void)identify({small_log()}, options), InvalidArgument);
  options = {};
  options.window_start = 2.0;
  options.window_end = 1.0;
  EXPECT_THROW((void)identify({small_log()}, options), InvalidArgument);
  EXPECT_THROW((void)identify({}, {}), InvalidArgument);
}

// ----- model.json ------------------------------------------------------------------------------------

TEST(IdentifyJson, ModelFileCarriesUncertaintyAndFitAndReadsBack) {
  const IdentifyResult r = identify({to_experiment(staircase_log(lab_truth(), 18, 3.0), "a.csv")}, {});
  const nlohmann::json doc = io::identify_result_to_json(r, {}, {"a.csv"});
  const io::ModelDocument back = io::parse_model_json(io::dump_json(doc), "model.json");
  EXPECT_DOUBLE_EQ(back.plant.K, r.plant.K);
  EXPECT_DOUBLE_EQ(back.plant.tau, r.plant.tau);
  EXPECT_DOUBLE_EQ(back.plant.coulomb, r.plant.coulomb);
  EXPECT_DOUBLE_EQ(back.plant.offset, r.plant.offset);
  EXPECT_DOUBLE_EQ(back.document["stddev"]["K"].get<double>(), r.stddev[0]);
  EXPECT_EQ(back.document["correlation"]["names"].size(), 4u);
  EXPECT_EQ(back.document["correlation"]["matrix"][1].size(), 4u);
  EXPECT_DOUBLE_EQ(back.document["fit"]["nrmse_fit_percent"].get<double>(), r.fit.nrmse_fit_percent);
  EXPECT_EQ(back.document["fit"]["samples"].get<std::size_t>(), r.fit.samples);
  EXPECT_TRUE(back.document["fit"]["termination"].is_string());
  EXPECT_TRUE(back.document["warnings"].is_array());
  const std::string csv = io::fit_traces_to_csv(r.traces);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "experiment,time,measured,simulated,residual");
}

// ----- real datasets -----------------------------------------------------------------------------------

const std::string kDatasets = MOTORTUNE_SHARED_DATASETS;

bool have(const std::string& path) { return std::filesystem::exists(kDatasets + "/" + path); }

TEST(IdentifyDatasets, FrcDynamicStepsFitAbove95Percent) {
  if (!have("frc-sysidopt-simple/sysid_data.csv")) GTEST_SKIP() << "shared dataset frc-sysidopt-simple absent";
  // Fitted on all four runs (the ramps separate K from the Coulomb friction; the ±7 V steps alone
  // have one amplitude per direction), judged on the dynamic steps simulated open loop from their
  // start, one segment per run (no re-initialization).
  const IdentifyResult r = identify(
      test_support::frc_log(kDatasets, {"slow-forward", "slow-backward", "fast-forward", "fast-backward"}), {});
  IdentifyOptions whole_run;
  whole_run.horizon = 100.0;  // [s], longer than any run
  const FitFigures steps =
      evaluate_fit(r.plant, test_support::frc_log(kDatasets, {"fast-forward", "fast-backward"}), whole_run);
  std::printf("  FRC: K %.4g ± %.2g  tau %.4g ± %.2g  Vc %.4g ± %.2g  offset %.4g ± %.2g  delay %d  fit %.2f %%; "
              "dynamic steps open loop: %.2f %% (%zu segments)\n", r.values[0], r.stddev[0], r.values[1],
              r.stddev[1], r.values[2], r.stddev[2], r.values[3], r.stddev[3], r.delay_samples,
              r.fit.nrmse_fit_percent, steps.nrmse_fit_percent, steps.segments);
  EXPECT_EQ(steps.segments, 2u);
  EXPECT_GE(steps.nrmse_fit_percent, 95.0);
  EXPECT_GT(r.plant.coulomb, 5.0 * r.stddev[2]);
}

TEST(IdentifyDatasets, Rob421MotorsShowADeadBand) {
  if (!have("rob421-drive-pwm-steps/steps.csv")) GTEST_SKIP() << "shared dataset rob421-drive-pwm-steps absent";
  for (const char* column : {"vel1_in_per_s", "vel2_in_per_s", "vel3_in_per_s"}) {
    // PWM → V (12 V supply, 8-bit PWM); the first minute: plateaus up to |pwm| 60, before the speed
    // curve saturates (a soft limit the linear model does not have).
    IdentifyOptions options;
    options.output_kind = OutputKind::kVelocity;
    options.window_end = 60.0;
    const IdentifyResult r = identify(test_support::rob421_log(kDatasets, column), options);
    std::printf("  rob421 %s: K %.4g ± %.2g  tau %.4g ± %.2g  Vc %.4g ± %.2g V  offset %.4g  delay %d  "
                "fit %.2f %%\n", column, r.values[0], r.stddev[0], r.values[1], r.stddev[1], r.values[2],
                r.stddev[2], r.values[3], r.delay_samples, r.fit.nrmse_fit_percent);
    EXPECT_GT(r.plant.coulomb, 5.0 * r.stddev[2]) << column;  // a dead band, well resolved
    EXPECT_GT(r.fit.nrmse_fit_percent, 90.0) << column;
  }
}

Experiment gkeiel_pid_step() {  // 500 Hz, no time column; % PWM; degrees → rad
  return test_support::gkeiel_log(kDatasets, "pid_step_data.csv").front();
}

TEST(IdentifyDatasets, GkeielClosedLoopPidFitAbove90Percent) {
  if (!have("gkeiel-dc-motor-position/pid_step_data.csv"))
    GTEST_SKIP() << "shared dataset gkeiel-dc-motor-position absent";
  const Experiment e = gkeiel_pid_step();
  const IdentifyResult r = identify({e}, {});
  std::printf("  gkeiel PID: K %.4g ± %.2g rad/(%%·s)  tau %.4g ± %.2g  Vc %.4g ± %.2g %%  offset %.4g  delay %d  "
              "fit %.2f %%\n", r.values[0], r.stddev[0], r.values[1], r.stddev[1], r.values[2], r.stddev[2],
              r.values[3], r.delay_samples, r.fit.nrmse_fit_percent);
  EXPECT_GE(r.fit.nrmse_fit_percent, 90.0);
}

// ----- bundled datasets (datasets/, made by `motortune simulate` on datasets/lab_plant.model.json) ---

// datasets/README.md: K 4.9, τ 0.085, Vc = Vs = 0.3 V, 12 V limit, 162.97 counts/rad, no delay.
constexpr double kBundledK = 4.9;
constexpr double kBundledTau = 0.085;

Experiment bundled(const std::string& name) {
  return test_support::bundled_log(std::string(MOTORTUNE_SOURCE_DIR) + "/datasets", name).front();
}

// A result that says the log does not determine K and τ (the acceptable outcome when it cannot).
// (Typed: a warning of one of these kinds that concerns K, whatever its sentence says.)
bool flags_gain_and_time_constant(const IdentifyResult& r) {
  for (const Warning& w : r.warnings) {
    if (w.kind == WarningKind::kCovarianceUnavailable) return true;
    if (w.kind == WarningKind::kHalvesDisagree && (w.concerns("K") || w.concerns("tau"))) return true;
    if (w.kind == WarningKind::kTauBeyondHorizon) return true;
    if (w.kind == WarningKind::kHighCorrelation && w.concerns("K") && w.concerns("tau")) return true;
  }
  return false;
}

// Issue 12 item 3: the default horizon is the initial guess's 5 τ, refitted on the fitted τ's where the
// two differ by more than 1.5×. On the gkeiel PID log the guess's horizon was 0.2 s, and --friction
// auto reported τ 0.253 s with the tool's own warning τ > horizon; refitted, the horizon asks for
// itself again (within 1.5×) and nothing warns.
constexpr double kHorizonRefit = 1.5;  // identify.cpp's factor

TEST(IdentifyDatasets, DefaultHorizonFollowsTheFittedTimeConstant) {
  if (!have("gkeiel-dc-motor-position/pid_step_data.csv"))
    GTEST_SKIP() << "shared dataset gkeiel-dc-motor-position absent";
  IdentifyOptions options;
  options.friction = FrictionModel::kAuto;
  const IdentifyResult r = identify({gkeiel_pid_step()}, options);
  const double asked = std::clamp(5.0 * r.plant.tau, 0.2, 1.0);
  std::printf("  gkeiel PID, auto: tau %.4g, horizon %.3g s\n", r.plant.tau, r.fit.horizon);
  EXPECT_FALSE(r.has_warning(WarningKind::kTauBeyondHorizon));
  EXPECT_LE(r.fit.horizon, kHorizonRefit * asked);
  EXPECT_GE(r.fit.horizon * kHorizonRefit, asked);
}

// A refit whose τ runs on with the horizon is not kept: on the bundled disturbance_pid.csv (an unlogged
// load step) τ went 0.86 -> 0.44 s at 0.5 s, asking for 2.2 s; the first fit stands, and so do its
// warnings, which are true there (an unkept refit once reported K 8.87 ± 0.7 against the truth's 4.9
// with no warning at all).
TEST(IdentifyDatasets, RefitThatRunsAwayKeepsTheFirstFitAndItsWarnings) {
  const IdentifyResult r = identify({bundled("disturbance_pid.csv")}, {});
  std::printf("  disturbance_pid: K %.4g, tau %.4g, horizon %.3g s\n", r.plant.K, r.plant.tau, r.fit.horizon);
  EXPECT_TRUE(r.has_warning(WarningKind::kTauBeyondHorizon));
  EXPECT_TRUE(r.has_warning(WarningKind::kHalvesDisagree));
  EXPECT_LE(std::fabs(r.values[0] - kBundledK), 3.0 * r.stddev[0]);
}

TEST(IdentifyDatasets, BundledLogsFitOrSayWhyNot) {
  struct Case {
    const char* file;
    double gain_tolerance;  // relative, on K
    double tau_tolerance;   // relative, on τ
    bool must_fit;          // false: a warning that K, τ are not determined is acceptable instead
  };
  // Open loop, both polarities, 0.002 rad noise: σ(K)/K ≈ 5e-5, so the issue 3 acceptance tolerance.
  // Closed loop, one 1 rad step and no noise, through a 6 mrad encoder: ~150 count changes in 3 s, the
  // rest stuck by friction; the quantization error is not white and the input delay trades off against
  // K and τ along a flat valley (root_locus.csv: a spurious 5-sample delay lowers the cost by ~12 % and
  // costs 4 % of K, measured). 5 % on K and 2 % on τ cover that and still catch the former misses
  // (K 4.16 at a spurious 9-sample delay on pd_z06_wn15, K 3.80 on pid_p0_1 with ε 100× too small).
  // The disturbance logs hold an unlogged −1.5 V load step at 3 s that the model cannot express: a fit
  // within tolerance, or a warning that says K and τ are not determined.
  const Case cases[] = {
      {"open_loop_staircase.csv", kGainTolerance, kGainTolerance, true},
      {"pd_z08_wn10.csv", 0.05, 0.02, true},
      {"pd_z06_wn15.csv", 0.05, 0.02, true},
      {"pid_p0_1.csv", 0.05, 0.02, true},
      {"pid_p0_2.csv", 0.05, 0.02, true},
      {"root_locus.csv", 0.05, 0.02, true},
      {"disturbance_pd.csv", 0.05, 0.02, false},
      {"disturbance_pid.csv", 0.05, 0.02, false},
  };
  for (const Case& c : cases) {
    const Experiment e = bundled(c.file);
    // The library never prints (formerly SuiteSparse's "CHOLMOD error: invalid xtype" on pd_z06_wn15).
    testing::internal::CaptureStdout();
    testing::internal::CaptureStderr();
    IdentifyResult r;
    bool threw = false;
    try {
      r = identify({e}, {});
    } catch (const std::exception&) {
      threw = true;
    }
    const std::string printed = testing::internal::GetCapturedStdout() + testing::internal::GetCapturedStderr();
    ASSERT_FALSE(threw) << c.file;
    EXPECT_EQ(printed, "") << c.file;
    EXPECT_NE(r.status, IdentifyStatus::kFailed) << c.file << ": " << r.termination;
    const double gain_error = std::fabs(r.plant.K / kBundledK - 1.0);
    const double tau_error = std::fabs(r.plant.tau / kBundledTau - 1.0);
    const bool fits = gain_error <= c.gain_tolerance && tau_error <= c.tau_tolerance;
    const bool flagged = flags_gain_and_time_constant(r);
    std::printf("  %s: K %.4g ± %.2g  tau %.4g ± %.2g  delay %d  fit %.2f %%  %s%s\n", c.file, r.values[0],
                r.stddev[0], r.values[1], r.stddev[1], r.delay_samples, r.fit.nrmse_fit_percent,
                to_string(r.status), flagged ? "  (flagged: K, tau not determined)" : "");
    if (c.must_fit) {
      EXPECT_TRUE(fits) << c.file << ": K " << r.plant.K << ", tau " << r.plant.tau;
    } else {
      // (Formerly any of four warning sentences let K 2.4× the truth pass on disturbance_pid.csv. Now:
      // a typed warning that concerns K or τ, σ that covers the truth below, and the fit the warning
      // advises — a window where the model holds, before the unlogged load step at 3 s — must fit.)
      EXPECT_TRUE(fits || flagged) << c.file << ": K " << r.plant.K << ", tau " << r.plant.tau << " without a warning";
      IdentifyOptions before_load;
      before_load.window_end = 2.9;  // [s]
      const IdentifyResult w = identify({e}, before_load);
      EXPECT_NEAR(w.plant.K, kBundledK, c.gain_tolerance * kBundledK) << c.file << " before the load step";
      EXPECT_NEAR(w.plant.tau, kBundledTau, c.tau_tolerance * kBundledTau) << c.file << " before the load step";
    }
    // Where the answer is off, the reported uncertainty must not claim otherwise: the truth within
    // 3 stddev, or no stddev at all.
    if (!fits) {
      for (const auto& [index, truth] : {std::pair<int, double>{0, kBundledK}, {1, kBundledTau}}) {
        const double sd = r.stddev[static_cast<std::size_t>(index)];
        // (No escape through a null σ: only where the covariance itself is unavailable.)
        if (!r.has_warning(WarningKind::kCovarianceUnavailable)) {
          EXPECT_TRUE(std::isfinite(sd)) << c.file;
        }
        if (std::isfinite(sd)) {
          EXPECT_LE(std::fabs(r.values[static_cast<std::size_t>(index)] - truth), 3.0 * sd) << c.file;
        }
      }
    }
  }
}

}  // namespace
}  // namespace motortune

namespace motortune {
namespace {

// A long closed-loop log (issue 3's benchmark: 25,000 samples, resting most of the time between the
// steps): the coarse stage runs on a stratified subset of the segments, the stuck segment starts carry
// the state prior there and start exactly at rest in the exact final fit, and the fit must still meet
// the round-trip tolerances without creeping.
TEST(Identify, LongClosedLoopLogFitsWithoutCreeping) {
  const PlantModel truth = lab_truth();
  std::vector<double> levels;
  for (int i = 0; i < 25; ++i) levels.push_back((i % 2 ? -1.0 : 1.0) * (0.5 + 0.25 * (i % 7)));
  const Trajectory tr = simulate_closed_loop(truth, kPdSlow, make_staircase(levels, 1.0), noisy(7, 24.999));
  const IdentifyResult r = identify({to_experiment(tr, "long")}, {});
  expect_round_trip(r, truth);
  EXPECT_GT(r.fit.nrmse_fit_percent, 99.0);
  // Before the stuck-state prior and the inner iterations the final fit alone took ~40 iterations
  // (59 in all) to creep through the nuisance states; the whole fit now takes ~20.
  constexpr int kIterationBudget = 40;
  EXPECT_LE(r.iterations, kIterationBudget);
}

// Without noise the final fit must find the truth itself: it simulates the exact Karnopp model that
// made the log. (The smooth model it replaced crept at rest, ω = ε·atanh(v/Vc), where a PD loop
// leaves the motor with |v| just below Vc: τ came out 0.05 % low, K 0.004 % high on this log.)
TEST(Identify, NoiseFreeClosedLoopLogIsRecoveredExactly) {
  constexpr double kExactTolerance = 1e-5;  // relative: the optimizer's stopping rule, not model error
  const PlantModel truth = lab_truth();
  SimulationOptions options;
  options.duration = 8.0;  // (no noise, no quantization)
  const Trajectory tr = simulate_closed_loop(truth, kPdSlow, make_staircase({1.0, -1.0, 2.0, 0.0, -2.0, 0.5, 3.0, -0.5}, 1.0), options);
  const IdentifyResult r = identify({to_experiment(tr, "exact")}, {});
  EXPECT_EQ(r.status, IdentifyStatus::kConverged) << r.termination;
  EXPECT_NEAR(r.plant.K, truth.K, kExactTolerance * truth.K);
  EXPECT_NEAR(r.plant.tau, truth.tau, kExactTolerance * truth.tau);
  EXPECT_NEAR(r.plant.coulomb, truth.coulomb, kExactTolerance * truth.coulomb);
  EXPECT_NEAR(r.plant.offset, truth.offset, kExactTolerance * truth.coulomb);
  EXPECT_EQ(r.delay_samples, 0);
  EXPECT_LT(r.fit.rmse, 1e-5);  // [rad]: the smooth model left 1e-3 (its creep at rest)
}

}  // namespace
}  // namespace motortune
