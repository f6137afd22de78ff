// Step metrics against closed-form responses sampled finely.
#include "motortune/metrics.hpp"

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "motortune/error.hpp"

namespace motortune {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 1e-4;  // sample time of the synthetic responses [s]
// Linear interpolation of a crossing on a smooth curve errs by O(dt²·y''/y'): far below 1e-6 s at
// 10 kHz for the time constants used here; the final value differs from 1 by < 1e-8.
constexpr double kCrossingTolerance = 1e-6;  // [s]
// Peak and its time come from a sample, not an interpolation: within half a sample.
constexpr double kPeakTimeTolerance = 0.5 * kDt + 1e-12;  // [s]
// Sampled peak height errs by ≤ ½·|y''|·(dt/2)² ≈ ½·ωn²·(dt/2)² ≈ 1.3e-7 for ωn = 10 → in %:
constexpr double kOvershootTolerance = 1e-4;  // [percentage points]
// Trapezoidal rule on e^{−t/T}: error ≈ dt²/12·∫|e''| = dt²/(12 T) ≈ 1e-8.
constexpr double kIntegralTolerance = 1e-7;

struct Response {
  std::vector<double> time, reference, output, input;
};

// Samples y(t − t0) for t ≥ t0 (0 before) with the reference stepping from 0 to `amplitude` at t0.
Response sample(double duration, double t0, double amplitude, const std::function<double(double)>& y) {
  Response r;
  const auto n = static_cast<std::size_t>(std::llround(duration / kDt)) + 1;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * kDt;
    const bool after = t >= t0 - 1e-12;
    r.time.push_back(t);
    r.reference.push_back(after ? amplitude : 0.0);
    r.output.push_back(after ? amplitude * y(t - t0) : 0.0);
  }
  return r;
}

double first_order(double t, double T) { return 1.0 - std::exp(-t / T); }

double second_order(double t, double zeta, double wn) {
  const double root = std::sqrt(1.0 - zeta * zeta);
  const double wd = wn * root;
  return 1.0 - std::exp(-zeta * wn * t) * (std::cos(wd * t) + zeta / root * std::sin(wd * t));
}

bool has_note_containing(const StepMetrics& m, const std::string& text) {
  for (const auto& note : m.notes)
    if (note.find(text) != std::string::npos) return true;
  return false;
}

TEST(StepMetrics, FirstOrderRiseAndSettlingMatchClosedForm) {
  constexpr double T = 0.1;
  const Response r = sample(3.0, 0.0, 1.0, [](double t) { return first_order(t, T); });
  const StepMetrics m = step_metrics(r.time, r.reference, r.output);
  // Closed form: 1 − e^{−t/T} = level ⇒ t = −T ln(1 − level).
  EXPECT_NEAR(m.rise_time, T * std::log(9.0), kCrossingTolerance);
  EXPECT_NEAR(m.settling_time, T * std::log(50.0), kCrossingTolerance);
  EXPECT_NEAR(m.overshoot_percent, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(m.step_time, 0.0);
  EXPECT_DOUBLE_EQ(m.initial_value, 0.0);
  EXPECT_NEAR(m.final_value, 1.0, 1e-9);
  EXPECT_NEAR(m.steady_state_error, 0.0, 1e-9);
  EXPECT_TRUE(m.notes.empty());
}

TEST(StepMetrics, UnderdampedOvershootMatchesClosedFormForSeveralDampings) {
  constexpr double wn = 10.0;
  for (const double zeta : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    SCOPED_TRACE("zeta = " + std::to_string(zeta));
    const double duration = 25.0 / (zeta * wn);  // e^{−25}: settled far below the tolerances
    const Response r = sample(duration, 0.0, 1.0, [&](double t) { return second_order(t, zeta, wn); });
    const StepMetrics m = step_metrics(r.time, r.reference, r.output);
    const double root = std::sqrt(1.0 - zeta * zeta);
    // Golden closed form of the standard second-order step response.
    const double overshoot = 100.0 * std::exp(-kPi * zeta / root);
    const double peak_time = kPi / (wn * root);
    EXPECT_NEAR(m.overshoot_percent, overshoot, kOvershootTolerance);
    EXPECT_NEAR(m.peak, 1.0 + overshoot / 100.0, kOvershootTolerance / 100.0);
    EXPECT_NEAR(m.peak_time, peak_time, kPeakTimeTolerance);
    EXPECT_TRUE(std::isfinite(m.settling_time));
    EXPECT_TRUE(std::isfinite(m.rise_time));
    EXPECT_LT(m.rise_time, peak_time);
  }
}

TEST(StepMetrics, UnderdampedSettlingTimeIsTheLastBandExit) {
  constexpr double zeta = 0.3, wn = 10.0;
  const Response r = sample(10.0, 0.0, 1.0, [&](double t) { return second_order(t, zeta, wn); });
  const StepMetrics m = step_metrics(r.time, r.reference, r.output);
  // Independent check: after the reported settling time the response stays in the 2 % band, and just
  // before it (within a sample) it is outside.
  const double band = 0.02;
  for (double t = m.settling_time + kDt; t < 10.0; t += 0.001)
    ASSERT_LE(std::fabs(second_order(t, zeta, wn) - 1.0), band + 1e-9) << "t = " << t;
  EXPECT_GT(std::fabs(second_order(m.settling_time - kDt, zeta, wn) - 1.0), band);
  // The envelope estimate −ln(0.02·√(1−ζ²))/(ζωn) bounds it from above.
  EXPECT_LT(m.settling_time, -std::log(band * std::sqrt(1.0 - zeta * zeta)) / (zeta * wn));
}

TEST(StepMetrics, NegativeStepGivesTheSameTimesAndOvershoot) {
  constexpr double zeta = 0.5, wn = 10.0, amplitude = -2.5;
  const auto y = [&](double t) { return second_order(t, zeta, wn); };
  const Response up = sample(6.0, 0.0, 1.0, y);
  const Response down = sample(6.0, 0.0, amplitude, y);
  const StepMetrics mu = step_metrics(up.time, up.reference, up.output);
  const StepMetrics md = step_metrics(down.time, down.reference, down.output);
  EXPECT_NEAR(md.rise_time, mu.rise_time, 1e-9);
  EXPECT_NEAR(md.settling_time, mu.settling_time, 1e-9);
  EXPECT_NEAR(md.overshoot_percent, mu.overshoot_percent, 1e-9);
  EXPECT_NEAR(md.peak_time, mu.peak_time, 1e-12);
  EXPECT_NEAR(md.peak, amplitude * mu.peak, 1e-9);  // the extreme in the step's direction: a minimum
  EXPECT_LT(md.peak, amplitude);
  EXPECT_NEAR(md.final_value, amplitude, 1e-6);
  EXPECT_NEAR(md.iae, std::fabs(amplitude) * mu.iae, 1e-9);
}

TEST(StepMetrics, StepAfterStartIsMeasuredFromTheStepInstant) {
  constexpr double T = 0.05, t0 = 0.5;
  const Response r = sample(2.0, t0, 1.0, [](double t) { return first_order(t, T); });
  const StepMetrics m = step_metrics(r.time, r.reference, r.output);
  EXPECT_NEAR(m.step_time, t0, 1e-12);
  EXPECT_NEAR(m.rise_time, T * std::log(9.0), kCrossingTolerance);
  EXPECT_NEAR(m.settling_time, T * std::log(50.0), kCrossingTolerance);
  EXPECT_NEAR(m.peak_time, 2.0 - t0, kPeakTimeTolerance);  // monotone: the peak is the last sample
  // ∫ over [t0, end] of e^{−(t−t0)/T}: the zero error before the step does not count either way.
  EXPECT_NEAR(m.iae, T, kIntegralTolerance);
  EXPECT_NEAR(m.itae, T * T, kIntegralTolerance);
}

TEST(StepMetrics, ErrorIntegralsOfAKnownError) {
  constexpr double T = 0.1;
  const Response r = sample(4.0, 0.0, 1.0, [](double t) { return first_order(t, T); });
  const StepMetrics m = step_metrics(r.time, r.reference, r.output);
  // e(t) = e^{−t/T}: ∫|e| = T, ∫e² = T/2, ∫t|e| = T² (tails e^{−40} negligible).
  EXPECT_NEAR(m.iae, T, kIntegralTolerance);
  EXPECT_NEAR(m.ise, T / 2.0, kIntegralTolerance);
  EXPECT_NEAR(m.itae, T * T, kIntegralTolerance);
}

TEST(StepMetrics, ErrorIntegralsOfAPiecewiseConstantErrorAreExact) {
  // e = 1 on [0, 1), 0.5 on [1, 2] sampled at 1 s: trapezoids (1+0.5)/2 + 0.5 — hand computed.
  const std::vector<double> t = {0.0, 1.0, 2.0};
  const std::vector<double> r = {1.0, 1.0, 1.0};
  const std::vector<double> y = {0.0, 0.5, 0.5};
  const StepMetrics m = step_metrics(t, r, y);
  EXPECT_DOUBLE_EQ(m.iae, 0.75 + 0.5);
  EXPECT_DOUBLE_EQ(m.ise, 0.5 * (1.0 + 0.25) + 0.25);
  EXPECT_DOUBLE_EQ(m.itae, 0.5 * (0.0 + 0.5) + 0.5 * (0.5 + 1.0));
}

TEST(StepMetrics, SustainedOscillationNeverSettles) {
  // ζ = 0: y = 1 − cos(ωn t) keeps swinging between 0 and 2.
  constexpr double wn = 10.0;
  const Response r = sample(5.0, 0.0, 1.0, [&](double t) { return 1.0 - std::cos(wn * t); });
  const StepMetrics m = step_metrics(r.time, r.reference, r.output);
  EXPECT_TRUE(std::isnan(m.settling_time));
  EXPECT_TRUE(has_note_containing(m, "never settles"));
  EXPECT_TRUE(std::isfinite(m.rise_time));  // it does rise
}

TEST(StepMetrics, SlowResponseStillMovingInTheFinalWindowDoesNotSettle) {
  // A ramp that only ends at the last sample enters the band inside the averaging window.
  const Response r = sample(1.0, 0.0, 1.0, [](double t) { return t; });
  const StepMetrics m = step_metrics(r.time, r.reference, r.output);
  EXPECT_TRUE(std::isnan(m.settling_time));
  EXPECT_TRUE(has_note_containing(m, "never settles"));
}

TEST(StepMetrics, FlatOutputNeverRises) {
  const Response r = sample(1.0, 0.0, 1.0, [](double) { return 0.0; });
  const StepMetrics m = step_metrics(r.time, r.reference, r.output);
  EXPECT_TRUE(std::isnan(m.rise_time));
  EXPECT_TRUE(std::isnan(m.settling_time));
  EXPECT_TRUE(std::isnan(m.overshoot_percent));
  EXPECT_TRUE(std::isnan(m.peak));
  EXPECT_TRUE(std::isnan(m.peak_time));
  EXPECT_TRUE(has_note_containing(m, "never rises"));
  // Figures that do not depend on Δ are still reported.
  EXPECT_DOUBLE_EQ(m.steady_state_error, 1.0);
  EXPECT_NEAR(m.iae, 1.0, 1e-12);
}

TEST(StepMetrics, OutputThatNeverReachesNinetyPercentAfterTheStepHasNoRiseTime) {
  // The reference steps at the last sample; the final window (last 5 of 100 samples) holds values the
  // output had before the step, so after the step it never reaches 10 % or 90 % of Δ.
  std::vector<double> t(100), r(100, 0.0), y(100, 0.0);
  for (std::size_t i = 0; i < 100; ++i) t[i] = 0.01 * static_cast<double>(i);
  r[99] = 1.0;
  for (std::size_t i = 95; i < 99; ++i) y[i] = 1.0;
  const StepMetrics m = step_metrics(t, r, y);
  EXPECT_DOUBLE_EQ(m.final_value, 0.8);
  EXPECT_TRUE(std::isnan(m.rise_time));
  EXPECT_TRUE(has_note_containing(m, "never reaches"));
  EXPECT_TRUE(std::isnan(m.settling_time));
}

TEST(StepMetrics, FinalValueIsTheMeanOfTheLastFivePercent) {
  std::vector<double> t(200), r(200, 1.0), y(200, 0.0);
  for (std::size_t i = 0; i < 200; ++i) {
    t[i] = 0.01 * static_cast<double>(i);
    y[i] = i < 190 ? 0.5 : static_cast<double>(i - 189);  // last 10 samples (5 %): 1, 2, …, 10
  }
  const StepMetrics m = step_metrics(t, r, y);
  EXPECT_DOUBLE_EQ(m.final_value, 5.5);
  EXPECT_DOUBLE_EQ(m.steady_state_error, 1.0 - 5.5);
  // Three samples: 5 % is below one sample, so the last sample alone.
  const std::vector<double> t3 = {0.0, 1.0, 2.0}, r3 = {1.0, 1.0, 1.0}, y3 = {0.0, 0.7, 0.9};
  EXPECT_DOUBLE_EQ(step_metrics(t3, r3, y3).final_value, 0.9);
}

TEST(StepMetrics, SaturatedFractionAndMaxInput) {
  constexpr double T = 0.1;
  Response r = sample(1.0, 0.0, 1.0, [](double t) { return first_order(t, T); });
  r.input.assign(r.time.size(), 3.0);
  for (std::size_t i = 0; i < 100; ++i) r.input[i] = 12.0;           // at +limit
  for (std::size_t i = 100; i < 150; ++i) r.input[i] = -12.0;        // at −limit
  r.input[150] = 11.999;                                              // just inside: not saturated
  StepMetricsOptions options;
  options.u_max = 12.0;
  const StepMetrics m = step_metrics(r.time, r.reference, r.output, r.input, options);
  EXPECT_DOUBLE_EQ(m.max_abs_input, 12.0);
  EXPECT_DOUBLE_EQ(m.saturated_fraction, 150.0 / static_cast<double>(r.time.size()));
  // No limit given: the fraction is undefined, the maximum is not.
  const StepMetrics unlimited = step_metrics(r.time, r.reference, r.output, r.input);
  EXPECT_DOUBLE_EQ(unlimited.max_abs_input, 12.0);
  EXPECT_TRUE(std::isnan(unlimited.saturated_fraction));
  // No input at all.
  const StepMetrics no_input = step_metrics(r.time, r.reference, r.output);
  EXPECT_TRUE(std::isnan(no_input.max_abs_input));
  EXPECT_TRUE(std::isnan(no_input.saturated_fraction));
}

TEST(StepMetrics, RejectsMalformedInput) {
  const std::vector<double> t = {0.0, 0.1, 0.2, 0.3}, r = {1.0, 1.0, 1.0, 1.0};
  const std::vector<double> y = {0.0, 0.5, 0.8, 0.9};
  const std::vector<double> short_y = {0.0, 0.5, 0.8};
  EXPECT_THROW(step_metrics(t, r, short_y), InvalidArgument);
  EXPECT_THROW(step_metrics(t, r, y, short_y), InvalidArgument);  // input given but too short
  const std::vector<double> t2 = {0.0, 0.1}, r2 = {1.0, 1.0}, y2 = {0.0, 1.0};
  EXPECT_THROW(step_metrics(t2, r2, y2), InvalidArgument);
  const std::vector<double> repeated = {0.0, 0.1, 0.1, 0.3};
  EXPECT_THROW(step_metrics(repeated, r, y), InvalidArgument);
  const std::vector<double> backwards = {0.0, 0.2, 0.1, 0.3};
  EXPECT_THROW(step_metrics(backwards, r, y), InvalidArgument);
  std::vector<double> bad = y;
  bad[2] = std::nan("");
  EXPECT_THROW(step_metrics(t, r, bad), InvalidArgument);
  bad[2] = HUGE_VAL;
  EXPECT_THROW(step_metrics(t, bad, y), InvalidArgument);
  EXPECT_THROW(step_metrics(t, r, y, bad), InvalidArgument);
  StepMetricsOptions options;
  options.settling_band = 0.0;
  EXPECT_THROW(step_metrics(t, r, y, {}, options), InvalidArgument);
  EXPECT_NO_THROW(step_metrics(t, r, y));
}

TEST(StepMetrics, MessageNamesTheProblem) {
  const std::vector<double> t = {0.0, 0.1, 0.1}, r = {1.0, 1.0, 1.0}, y = {0.0, 0.5, 0.8};
  try {
    step_metrics(t, r, y);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("strictly increasing"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace motortune

namespace motortune {
namespace {

// A motor with friction stops for good at a value that is not a round number; averaging that constant
// tail must give the value itself, so an output that stops at its peak has exactly zero overshoot.
TEST(StepMetrics, OutputStuckAtItsPeakHasExactlyZeroOvershoot) {
  std::vector<double> t, r, y;
  const double stuck = 1.0124273489131;  // an arbitrary stopping point with no short binary form
  for (int i = 0; i <= 1000; ++i) {
    t.push_back(0.001 * i);
    r.push_back(1.0);
    y.push_back(std::min(stuck, stuck * 0.01 * i));
  }
  const StepMetrics m = step_metrics(t, r, y);
  EXPECT_EQ(m.final_value, stuck);
  EXPECT_EQ(m.overshoot_percent, 0.0);
}

}  // namespace
}  // namespace motortune

namespace motortune {
namespace {

// A square wave ±a in the hold has σ = a exactly and changes by 2a every sample: Σ|Δu|/duration
// = 2a·(m − 1)/((m − 1)·h) = 2a/h.
TEST(StepMetrics, HoldInputFiguresOfASquareWaveAreClosedForm) {
  constexpr std::size_t kSamples = 1000;
  constexpr double kStep = 0.001, kAmplitude = 0.25, kMean = 0.4;
  std::vector<double> t(kSamples), r(kSamples, 1.0), y(kSamples, 1.0), u(kSamples, 3.0);
  for (std::size_t i = 0; i < kSamples; ++i) {
    t[i] = static_cast<double>(i) * kStep;
    if (i >= kSamples / 2) u[i] = kMean + (i % 2 == 0 ? kAmplitude : -kAmplitude);
  }
  const StepMetrics m = step_metrics(t, r, y, u);
  constexpr double kRounding = 1e-12;  // sums of 500 terms
  EXPECT_NEAR(m.hold_input_stddev, kAmplitude, kRounding);
  EXPECT_NEAR(m.hold_input_total_variation, 2.0 * kAmplitude / kStep, 1e-9);
  const StepMetrics no_input = step_metrics(t, r, y);
  EXPECT_TRUE(std::isnan(no_input.hold_input_stddev));
}

}  // namespace
}  // namespace motortune
