// Tests of identification stage by stage (the private headers of src/identify): parameters and layout,
// fit data, initial guess, delay search, covariance, consistency check, final fit.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <utility>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../src/identify/covariance.hpp"
#include "../src/identify/delay_search.hpp"
#include "../src/identify/diagnostics.hpp"
#include "../src/identify/final_fit.hpp"
#include "../src/identify/fit_data.hpp"
#include "../src/identify/initial_guess.hpp"
#include "../src/identify/model_choice.hpp"
#include "../src/identify/parameters.hpp"
#include "motortune/error.hpp"
#include "motortune/identify.hpp"
#include "motortune/simulation.hpp"
#include "support/dataset_logs.hpp"
#include "support/lab_truth.hpp"

namespace motortune::identification {
namespace {

constexpr double kPi = 3.14159265358979323846;

using test_support::lab_truth;

Experiment staircase_log(const PlantModel& truth, std::uint64_t seed, double duration = 6.0) {
  SimulationOptions options;
  options.duration = duration;
  options.measurement.noise_stddev = 1e-3;                         // [rad]
  options.measurement.counts_per_unit = 8192.0 / (2.0 * kPi);     // 2048-line encoder
  options.measurement.seed = seed;
  const Signal input = make_staircase({2.0, -2.0, 4.0, -4.0, 6.0, -3.0, 1.5, -6.0, 3.0, -1.0, 5.0, -5.0}, 0.5);
  const Trajectory tr = simulate_open_loop(truth, input, 0.001, options);
  Experiment e;
  e.source = "staircase";
  e.time = tr.time;
  e.input = tr.input;
  e.output = tr.output;
  return e;
}

// ----- parameters and layout ---------------------------------------------------------------------

TEST(IdentifyParameters, LayoutRoundTripsEveryModelAndLeavesUnusedSlotsZero) {
  for (FrictionModel model : {FrictionModel::kNone, FrictionModel::kCoulomb, FrictionModel::kStiction,
                              FrictionModel::kAsymmetric}) {
    const ParameterLayout layout = layout_of(model);
    PlantParameters p{4.9, 0.085, 0.4, 0.2, 0.5, 0.3, 0.1};
    double block[5] = {0, 0, 0, 0, 0};
    to_block(p, layout, block);
    const PlantParameters back = from_block(block, layout);
    for (Slot slot : {Slot::kGain, Slot::kTimeConstant, Slot::kCoulomb, Slot::kStaticExcess, Slot::kCoulombPositive,
                      Slot::kCoulombNegative, Slot::kOffset}) {
      const double expected = layout.index_of(slot) >= 0 ? field(p, slot) : 0.0;
      EXPECT_EQ(field(back, slot), expected) << to_string(model) << " slot " << static_cast<int>(slot);
    }
    EXPECT_EQ(layout.index_of(Slot::kGain), 0);
    EXPECT_EQ(layout.index_of(Slot::kTimeConstant), 1);
    // One reported parameter per block entry (fit_offset: the offset is reported where it is fitted).
    EXPECT_EQ(static_cast<int>(reported_parameters(model, true).size()), layout.size) << to_string(model);
  }
}

TEST(IdentifyParameters, AsymmetricFrictionIsCoulombWithOffset) {
  PlantParameters p;
  p.K = 4.9;
  p.tau = 0.085;
  p.coulomb_positive = 0.5;
  p.coulomb_negative = 0.3;
  const PlantModel m = exact_plant(p, FrictionModel::kAsymmetric);
  EXPECT_DOUBLE_EQ(m.coulomb, 0.4);
  EXPECT_DOUBLE_EQ(m.static_friction, 0.4);
  EXPECT_DOUBLE_EQ(m.offset, 0.1);
  const PlantParameters back = parameters_of(m, FrictionModel::kAsymmetric);
  EXPECT_NEAR(back.coulomb_positive, 0.5, 1e-15);
  EXPECT_NEAR(back.coulomb_negative, 0.3, 1e-15);
}

// ----- fit data ----------------------------------------------------------------------------------

TEST(IdentifyFitData, DelayedInputHoldsTheFirstSample) {
  Series s;  // rows 1 s apart; the delay is in seconds
  s.t = s.ti = {0.0, 1.0, 2.0, 3.0};
  s.u = s.ui = {1.0, 2.0, 3.0, 4.0};
  EXPECT_EQ(s.input(0, 0), 1.0);
  EXPECT_EQ(s.input(3, 0), 4.0);
  EXPECT_EQ(s.input(0, 2), 1.0);
  EXPECT_EQ(s.input(1, 2), 1.0);
  EXPECT_EQ(s.input(3, 2), 2.0);
}

TEST(IdentifyFitData, SegmentsSplitAtGapsAndHorizonsWithoutShortRemnants) {
  Experiment e;
  e.source = "gap";
  for (int k = 0; k < 200; ++k) {
    e.time.push_back(0.01 * k + (k >= 100 ? 1.0 : 0.0));  // a 1 s gap after sample 99
    e.input.push_back(k % 50 < 25 ? 1.0 : -1.0);
    e.output.push_back(0.001 * k);
  }
  const std::vector<Experiment> experiments = {e};  // (outlives data: Series::source points into it)
  FitData data = prepare(experiments, {});
  EXPECT_NEAR(data.sample_time, 0.01, 1e-15);  // (the median of rounded differences)
  set_segments(data, 0.3, 0.2 * 0.3);
  ASSERT_FALSE(data.segments.empty());
  std::size_t covered = 0;
  for (const Segment& seg : data.segments) {
    EXPECT_FALSE(seg.begin < 100 && seg.end > 100) << "a segment crosses the gap";
    EXPECT_GE(seg.size(), kMinSegmentSamples);
    // At most one horizon plus the half-horizon remnant that joins the last segment of a stretch.
    EXPECT_LE(data.series[0].t[seg.end - 1] - data.series[0].t[seg.begin], 1.5 * 0.3 + 1e-9);
    covered += seg.size();
  }
  EXPECT_EQ(covered, 200u);  // every sample in exactly one segment
}

TEST(IdentifyFitData, SnapsANearlyUniformTimeColumnToItsGrid) {
  std::vector<double> exact, printed, jitter, irregular;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> small(-1e-4, 1e-4), large(-0.05, 0.05);
  for (int k = 0; k < 1000; ++k) {
    exact.push_back(0.002 * k);
    char text[32];
    std::snprintf(text, sizeof text, "%.3f", 0.002 * k);
    printed.push_back(std::strtod(text, nullptr));
    jitter.push_back(0.002 * (k + small(rng)));     // 1e-4 of an interval: within kGridTolerance
    irregular.push_back(0.002 * (k + large(rng)));  // 5 % of an interval: a real, irregular clock
  }
  ASSERT_NE(exact, printed);  // (the decimals differ from the products in the last bits)
  std::vector<double> a = exact, b = printed;
  EXPECT_TRUE(snap_to_grid(a));
  EXPECT_TRUE(snap_to_grid(b));
  EXPECT_EQ(a, b);  // bit for bit: the formatting is gone
  EXPECT_DOUBLE_EQ(a[999] - a[0], 0.002 * 999);
  std::vector<double> c = jitter;
  EXPECT_TRUE(snap_to_grid(c));
  std::vector<double> d = irregular;
  EXPECT_FALSE(snap_to_grid(d));
  EXPECT_EQ(d, irregular);  // untouched
}

// Issue 12: the same 2 ms data with its time stamps written as %.3f decimals gives the same result.
TEST(IdentifyFitData, TimeStampFormattingCannotMoveTheResult) {
  constexpr double kDeterminism = 1e-9;  // relative; snapped grids are equal, so in fact bit for bit
  PlantModel truth = lab_truth();
  SimulationOptions options;
  options.duration = 4.0;
  options.measurement.noise_stddev = 2e-3;
  options.measurement.seed = 41;
  const Signal input = make_staircase({3.0, -3.0, 6.0, -2.0, 1.5, -6.0, 4.0, -4.0}, 0.5);
  const Trajectory tr = simulate_open_loop(truth, input, 0.002, options);
  Experiment exact;
  exact.source = "exact";
  exact.time = tr.time;
  exact.input = tr.input;
  exact.output = tr.output;
  Experiment printed = exact;
  for (double& t : printed.time) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3f", t);
    t = std::strtod(text, nullptr);
  }
  ASSERT_NE(exact.time, printed.time);
  const IdentifyResult a = identify({exact}, {});
  const IdentifyResult b = identify({printed}, {});
  for (std::size_t i = 0; i < a.values.size(); ++i)
    EXPECT_NEAR(a.values[i], b.values[i], kDeterminism * std::fabs(a.values[i])) << a.names[i];
  EXPECT_EQ(a.delay_samples, b.delay_samples);
  EXPECT_NEAR(a.fit.rmse, b.fit.rmse, kDeterminism * a.fit.rmse);
}

// ----- initial guess -----------------------------------------------------------------------------

// The guess only has to start the fits in the basin of the optimum: the regression on filtered
// differences is biased by the filter (measured on this log: K −1.4 %, τ −0.5 %, Vc −9 %).
constexpr double kGuessGainTolerance = 0.05;  // relative
constexpr double kGuessTauTolerance = 0.2;    // relative
constexpr double kGuessFrictionTolerance = 0.1;  // [V]

TEST(IdentifyInitialGuess, LandsNearTheTruthOnAnOpenLoopLog) {
  const PlantModel truth = lab_truth();
  const std::vector<Experiment> experiments = {staircase_log(truth, 11)};
  const IdentifyOptions options;
  FitData data = prepare(experiments, options);
  set_segments(data, guess_horizon(options, data.sample_time), 0.2 * guess_horizon(options, data.sample_time));
  const InitialGuess guess = initial_guess(data, options, delay_range(options));
  std::printf("  guess: K %.4g tau %.4g Vc %.4g offset %.4g delay %d span %zu\n", guess.p.K, guess.p.tau,
              guess.p.coulomb, guess.p.offset, guess.delay_index, guess.span);
  EXPECT_NEAR(guess.p.K, truth.K, kGuessGainTolerance * truth.K);
  EXPECT_NEAR(guess.p.tau, truth.tau, kGuessTauTolerance * truth.tau);
  EXPECT_NEAR(guess.p.coulomb, truth.coulomb, kGuessFrictionTolerance);
  EXPECT_NEAR(guess.p.offset, truth.offset, kGuessFrictionTolerance);
  EXPECT_LE(guess.delay_index, 2);  // (measured 1 on this delay-free log: only a start, the delay search refines it)
  EXPECT_TRUE(std::isfinite(guess.cost));
}

TEST(IdentifyInitialGuess, RefusesAnOutputThatMovesAgainstTheInput) {
  Experiment e = staircase_log(lab_truth(), 12, 2.0);
  for (double& y : e.output) y = -y;
  const std::vector<Experiment> experiments = {e};  // (outlives data: the message names its source)
  FitData data = prepare(experiments, {});
  set_segments(data, 0.5, 0.2 * 0.5);
  EXPECT_THROW((void)initial_guess(data, {}, {0, 10}), DataError);
}

// ----- delay search ------------------------------------------------------------------------------

TEST(IdentifyDelaySearch, FindsAKnownDelayStartingFromNone) {
  PlantModel truth = lab_truth();
  truth.delay = 0.004;  // 4 samples at 1 kHz
  const std::vector<Experiment> experiments = {staircase_log(truth, 5)};
  const IdentifyOptions options;
  FitData data = prepare(experiments, options);
  set_segments(data, guess_horizon(options, data.sample_time), 0.2 * guess_horizon(options, data.sample_time));
  // The guess at delay 0 only: the search has to climb to 4 on its own.
  const InitialGuess guess = initial_guess(data, options, {0, 0});
  ASSERT_EQ(guess.delay_index, 0);
  for (std::size_t i = 0; i < data.series.size(); ++i) data.series[i].omega = guess.derivatives.omega[i];
  set_segments(data, fit_horizon(options, guess.p.tau, data.sample_time), guess.p.tau);
  const ShootingProblem problem = shooting_problem(data, options, guess);
  const CoarseFit coarse = search_delay(problem, guess, {0, 10}, options.max_iterations);
  EXPECT_EQ(coarse.delay_index, 4);
  EXPECT_NEAR(coarse.delay, 0.004, 0.001 / 8);  // (whole steps, then 1/8 of a step)
  EXPECT_NE(coarse.fit.termination, FitTermination::kFailure);
  // The final fit keeps it and lands on the truth (round-trip tolerance of test_identify.cpp).
  const FinalFit final = final_fit(problem, coarse, options.max_iterations);
  EXPECT_FALSE(final.failed);
  EXPECT_NEAR(final.fit.p.K, truth.K, 0.01 * truth.K);
  EXPECT_NEAR(final.fit.p.tau, truth.tau, 0.01 * truth.tau);
}

TEST(IdentifyDelaySearch, CoarseSubsetKeepsBothDirectionsOnALongLog) {
  const std::vector<Experiment> experiments = {staircase_log(lab_truth(), 6, 20.0)};
  FitData data = prepare(experiments, {});
  set_segments(data, 0.5, 0.2 * 0.5);
  const InitialGuess guess = initial_guess(data, {}, {0, 0});
  for (std::size_t i = 0; i < data.series.size(); ++i) data.series[i].omega = guess.derivatives.omega[i];
  const std::vector<std::size_t> subset = coarse_subset(data, data.segments);
  std::size_t samples = 0;
  bool forward = false, backward = false;
  for (std::size_t j : subset) {
    const Segment& seg = data.segments[j];
    samples += seg.size();
    double mean = 0.0;
    for (std::size_t k = seg.begin; k < seg.end; ++k) mean += data.series[0].omega[k];
    forward = forward || mean > 0.0;
    backward = backward || mean < 0.0;
  }
  EXPECT_LT(subset.size(), data.segments.size());
  EXPECT_NEAR(static_cast<double>(samples), 6000.0, 1500.0);  // about kCoarseSamples
  EXPECT_TRUE(forward && backward);
}

// ----- covariance --------------------------------------------------------------------------------

// A Jacobian of a linear least-squares problem with segment states, in evaluate_jacobian's layout:
// `plant` columns first, then one state column per segment.
SparseJacobian linear_jacobian(int segments, int rows_per_segment, int plant, std::uint64_t seed,
                               Eigen::MatrixXd& dense, bool collinear = false) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  const int rows = segments * rows_per_segment;
  dense = Eigen::MatrixXd::Zero(rows, plant + segments);
  SparseJacobian j;
  j.num_rows = rows;
  j.num_cols = plant + segments;
  j.rows.push_back(0);
  for (int r = 0; r < rows; ++r) {
    const int segment = r / rows_per_segment;
    for (int c = 0; c < plant; ++c) dense(r, c) = (c + 1) * normal(rng);  // columns of different scales
    if (collinear) dense(r, plant - 1) = 2.0 * dense(r, plant - 2);
    dense(r, plant + segment) = normal(rng);
    for (int c = 0; c < plant; ++c) j.cols.push_back(c), j.values.push_back(dense(r, c));
    j.cols.push_back(plant + segment);
    j.values.push_back(dense(r, plant + segment));
    j.rows.push_back(static_cast<int>(j.cols.size()));
    j.residuals.push_back(normal(rng));
  }
  return j;
}

ShootingProblem problem_of_segments(int segments, int rows_per_segment) {
  ShootingProblem problem;
  problem.friction = FrictionModel::kCoulomb;
  for (int s = 0; s < segments; ++s)
    problem.segments.push_back(Segment{0, static_cast<std::size_t>(s * rows_per_segment),
                                       static_cast<std::size_t>((s + 1) * rows_per_segment)});
  return problem;
}

TEST(IdentifyCovariance, LinearProblemMatchesTheClosedForm) {
  constexpr int kSegments = 5, kRows = 40, kPlant = 4;  // coulomb layout: K, τ, Vc, offset
  constexpr double kSigma2 = 0.7;
  Eigen::MatrixXd J;
  const SparseJacobian jacobian = linear_jacobian(kSegments, kRows, kPlant, 3, J);
  Linearization lin;
  ASSERT_TRUE(linearize_jacobian(jacobian, kSegments, layout_of(FrictionModel::kCoulomb), true, lin));
  const ShootingProblem problem = problem_of_segments(kSegments, kRows);
  const auto names = reported_parameters(FrictionModel::kCoulomb, true);
  std::vector<double> stddev;
  std::vector<std::vector<double>> correlation;
  std::vector<std::size_t> unresolved;
  ASSERT_TRUE(covariance_from(lin, problem, PlantParameters{}, names, kSigma2, stddev, correlation, &unresolved));
  EXPECT_TRUE(unresolved.empty());
  // Closed form: the plant block of σ² (JᵀJ)⁻¹ over plant and states together (marginal over the states).
  const Eigen::MatrixXd C = kSigma2 * (J.transpose() * J).inverse();
  constexpr double kTolerance = 1e-10;  // relative: QR + SVD against a direct inverse, well conditioned
  for (int i = 0; i < kPlant; ++i) {
    EXPECT_NEAR(stddev[static_cast<std::size_t>(i)], std::sqrt(C(i, i)), kTolerance * std::sqrt(C(i, i))) << names[static_cast<std::size_t>(i)].name;
    for (int k = 0; k < kPlant; ++k)
      EXPECT_NEAR(correlation[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)], C(i, k) / std::sqrt(C(i, i) * C(k, k)),
                  kTolerance);
  }
  // The one-step refit of all segments is the least-squares solution: p + δ, δ = −(JᵀJ)⁻¹ Jᵀ r.
  const Eigen::Map<const Eigen::VectorXd> r(jacobian.residuals.data(), static_cast<Eigen::Index>(jacobian.residuals.size()));
  const Eigen::VectorXd step = -(J.transpose() * J).ldlt().solve(J.transpose() * r);
  const GroupEstimate g = estimate_group(lin, problem, 0, kSegments, PlantParameters{}, names, kSigma2, 1);
  for (int i = 0; i < kPlant; ++i) EXPECT_NEAR(g.values[static_cast<std::size_t>(i)], step(i), 1e-9 * (1.0 + std::fabs(step(i))));
}

TEST(IdentifyCovariance, CollinearParametersAreUnresolvedAndTheOthersKeepTheirs) {
  constexpr int kSegments = 4, kRows = 30, kPlant = 4;
  Eigen::MatrixXd J;
  const SparseJacobian jacobian = linear_jacobian(kSegments, kRows, kPlant, 4, J, true);  // offset = 2·Vc column
  Linearization lin;
  ASSERT_TRUE(linearize_jacobian(jacobian, kSegments, layout_of(FrictionModel::kCoulomb), true, lin));
  const auto names = reported_parameters(FrictionModel::kCoulomb, true);
  std::vector<double> stddev;
  std::vector<std::vector<double>> correlation;
  std::vector<std::size_t> unresolved;
  ASSERT_TRUE(covariance_from(lin, problem_of_segments(kSegments, kRows), PlantParameters{}, names, 1.0, stddev,
                              correlation, &unresolved));
  EXPECT_EQ(unresolved, (std::vector<std::size_t>{2, 3}));
  EXPECT_TRUE(std::isnan(stddev[2]) && std::isnan(stddev[3]));
  EXPECT_TRUE(std::isfinite(stddev[0]) && std::isfinite(stddev[1]));
}

// ----- final fit ---------------------------------------------------------------------------------

// Issue 12: a failed final fit is a status and a warning, never "converged" with the coarse fit.
TEST(IdentifyFinalFit, AFailedFinalFitIsAStatusAndAWarning) {
  const std::vector<Experiment> experiments = {staircase_log(lab_truth(), 31, 2.0)};
  const IdentifyOptions options;
  FitData data = prepare(experiments, options);
  set_segments(data, guess_horizon(options, data.sample_time), 0.2 * guess_horizon(options, data.sample_time));
  const InitialGuess guess = initial_guess(data, options, {0, 0});
  for (std::size_t i = 0; i < data.series.size(); ++i) data.series[i].omega = guess.derivatives.omega[i];
  set_segments(data, fit_horizon(options, guess.p.tau, data.sample_time), guess.p.tau);
  const ShootingProblem problem = shooting_problem(data, options, guess);
  CoarseFit coarse = search_delay(problem, guess, {0, 0}, options.max_iterations);
  ASSERT_EQ(coarse.fit.termination, FitTermination::kConvergence);
  // A start the exact model cannot evaluate (a non-finite segment state): Ceres fails at once.
  coarse.fit.omega0.assign(coarse.fit.omega0.size(), std::numeric_limits<double>::quiet_NaN());
  const FinalFit final = final_fit(problem, coarse, options.max_iterations);
  ASSERT_TRUE(final.failed);
  EXPECT_FALSE(final.failure.empty());
  EXPECT_EQ(fit_status(final), IdentifyStatus::kFailed);
  IdentifyResult result;
  result.status = fit_status(final);
  result.plant = exact_plant(final.fit.p, options.friction);
  fit_warnings(final, {}, input_range(data), {0, 0}, guess.derivatives.velocity_scale, result);
  EXPECT_TRUE(result.has_warning(WarningKind::kFinalFitFailed));
  EXPECT_FALSE(result.has_warning(WarningKind::kNoConvergence));
}

// ----- consistency check -------------------------------------------------------------------------

TEST(IdentifyConsistency, FlagsALogWhoseHalvesDiffer) {
  // The same staircase twice, the second time with K 30 % higher (a plant that changed mid-log).
  PlantModel first = lab_truth(), second = lab_truth();
  second.K = 1.3 * first.K;
  Experiment e = staircase_log(first, 21);
  const Experiment b = staircase_log(second, 22);
  const double shift = e.time.back() + 0.001, offset = e.output.back() - b.output.front();
  for (std::size_t k = 0; k < b.time.size(); ++k) {
    e.time.push_back(b.time[k] + shift);
    e.input.push_back(b.input[k]);
    e.output.push_back(b.output[k] + offset);
  }
  const IdentifyResult r = identify({e}, {});
  ASSERT_TRUE(r.has_warning(WarningKind::kHalvesDisagree, "K"));
  for (const Warning& w : r.warnings) {
    if (w.kind != WarningKind::kHalvesDisagree) continue;
    const double a = w.parameters.at("K_first"), c = w.parameters.at("K_second");
    EXPECT_NEAR(a, first.K, 0.05 * first.K);
    EXPECT_NEAR(c, second.K, 0.05 * second.K);
    // The reported σ of K reaches both halves' values.
    EXPECT_GE(r.stddev[0], std::max(std::fabs(r.values[0] - a), std::fabs(r.values[0] - c)));
  }
}

TEST(IdentifyConsistency, AgreeingHalvesRaiseNothing) {
  const IdentifyResult r = identify({staircase_log(lab_truth(), 23)}, {});
  EXPECT_FALSE(r.has_warning(WarningKind::kHalvesDisagree));
}

}  // namespace
}  // namespace motortune::identification

namespace motortune::identification {
namespace {

// Issue 12: `--horizon 11` on a 15 s log aborted inside a Ceres CHECK (exit 134, a glog stack): one
// segment, and the coarse stage's stratified subset of it was empty (a parameter block no residual
// used). The segment length itself is no limit.
TEST(IdentifyShootingFit, AHorizonOfElevenSecondsOnAFifteenSecondLogGivesAModel) {
  const PlantModel truth = lab_truth();
  const std::vector<Experiment> experiments = {staircase_log(truth, 51, 15.0)};  // 15,001 samples at 1 kHz
  IdentifyOptions options;
  options.horizon = 11.0;  // [s]: one segment of 15,001 samples (no remnant shorter than half a horizon)
  const IdentifyResult r = identify(experiments, options);
  EXPECT_EQ(r.fit.segments, 1u);
  EXPECT_EQ(r.fit.samples, 15001u);
  EXPECT_NE(r.status, IdentifyStatus::kFailed) << r.termination;
  // One long segment integrates the whole staircase open loop: still the truth within 1 %.
  EXPECT_NEAR(r.plant.K, truth.K, 0.01 * truth.K);
  EXPECT_NEAR(r.plant.tau, truth.tau, 0.01 * truth.tau);
}

}  // namespace
}  // namespace motortune::identification

namespace motortune::identification {
namespace {

// ----- model choice ------------------------------------------------------------------------------

std::vector<Experiment> bundled(const std::string& file) {
  return test_support::bundled_log(std::string(MOTORTUNE_SOURCE_DIR) + "/datasets", file);
}

std::vector<Experiment> gkeiel_pid() {
  return test_support::gkeiel_log(MOTORTUNE_SHARED_DATASETS, "pid_step_data.csv");
}

// Issue 12: a superset never fits worse than the model it contains (stiction ⊃ Coulomb), on the bundled
// logs and on the shared Arduino log (formerly 35.9 vs 0.61 rad).
TEST(IdentifyModelChoice, StictionNeverFitsWorseThanCoulomb) {
  std::vector<std::pair<std::string, std::vector<Experiment>>> logs = {
      {"open_loop_staircase", bundled("open_loop_staircase.csv")}, {"pd_z06_wn15", bundled("pd_z06_wn15.csv")}};
  if (std::filesystem::exists(std::string(MOTORTUNE_SHARED_DATASETS) + "/gkeiel-dc-motor-position/pid_step_data.csv"))
    logs.push_back({"gkeiel pid step", gkeiel_pid()});
  else
    std::printf("  (shared dataset gkeiel-dc-motor-position absent: bundled logs only)\n");
  for (const auto& [name, experiments] : logs) {
    IdentifyOptions coulomb, stiction;
    stiction.friction = FrictionModel::kStiction;
    const IdentifyResult c = identify(experiments, coulomb);
    const IdentifyResult s = identify(experiments, stiction);
    std::printf("  %s: rmse coulomb %.6g, stiction %.6g%s\n", name.c_str(), c.fit.rmse, s.fit.rmse,
                s.has_warning(WarningKind::kSubsetFitsBetter) ? " (the Coulomb fit reported)" : "");
    EXPECT_LE(s.fit.rmse, c.fit.rmse * (1.0 + kNestedTolerance)) << name;
    EXPECT_EQ(s.names, (std::vector<std::string>{"K", "tau", "coulomb", "static", "offset"})) << name;
    EXPECT_GE(s.plant.static_friction, s.plant.coulomb) << name;
  }
}

TEST(IdentifyModelChoice, CoulombInStictionTermsHasStaticEqualCoulomb) {
  IdentifyResult c;
  c.friction = FrictionModel::kCoulomb;
  c.plant.coulomb = c.plant.static_friction = 0.3;
  c.names = {"K", "tau", "coulomb", "offset"};
  c.values = {4.9, 0.085, 0.3, 0.1};
  c.stddev = {0.01, 0.001, 0.02, 0.03};
  c.correlation = {{1, 0.1, 0.2, 0.3}, {0.1, 1, 0.4, 0.5}, {0.2, 0.4, 1, 0.6}, {0.3, 0.5, 0.6, 1}};
  const IdentifyResult s = coulomb_as_stiction(c);
  EXPECT_EQ(s.friction, FrictionModel::kStiction);
  EXPECT_EQ(s.names, (std::vector<std::string>{"K", "tau", "coulomb", "static", "offset"}));
  EXPECT_EQ(s.values, (std::vector<double>{4.9, 0.085, 0.3, 0.3, 0.1}));
  EXPECT_EQ(s.stddev[3], 0.02);
  EXPECT_EQ(s.correlation[3][4], 0.6);
  EXPECT_EQ(s.correlation[1][3], 0.4);
  EXPECT_EQ(s.correlation[4][4], 1.0);
}

}  // namespace
}  // namespace motortune::identification
