// Quantum detection on synthetic logs: quantized (encoders, ADC potentiometers, calipers, counts),
// written to text and read back the way a CSV log is, and unquantized (never a false positive).
#include "motortune/measurement.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "motortune/measurement_model.hpp"
#include "motortune/simulation.hpp"

namespace motortune {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
// The requirement on the estimated quantum: ±0.5 % of the truth.
constexpr double kQuantumRelTolerance = 5e-3;
// The origin is pinned by hundreds of levels at once, far inside the print half-step (at worst 5e-5 rad
// for %.4f, 0.04 q for q = 2π/4096); 5 % of q still catches an origin off by a lattice fraction such
// as the 0.37 q calibration offset of the potentiometer test.
constexpr double kOriginRelTolerance = 5e-2;
constexpr std::size_t kSamples = 4000;  // 4 s at 1 kHz
constexpr double kDt = 1e-3;            // [s]
constexpr unsigned kSeeds[] = {1u, 7u, 42u, 2024u, 31337u};

// A simulated motor angle [rad]: a step-like transient with a slow oscillation on top, so that the log
// both rests and moves (everything a staircase identification run does).
double motor_angle(double t) {
  return 0.8 * (1.0 - std::exp(-t / 0.3)) + 1.5 * std::sin(2.0 * kPi * 0.5 * t) * (t > 1.0 ? 1.0 : 0.0);
}

std::vector<double> continuous_log(unsigned seed, double noise_sigma, double gain = 1.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_sigma);
  std::vector<double> y(kSamples);
  for (std::size_t i = 0; i < kSamples; ++i)
    y[i] = gain * motor_angle(static_cast<double>(i) * kDt) + (noise_sigma > 0.0 ? noise(rng) : 0.0);
  return y;
}

// The same log read by a sensor with spacing q and origin c: c + q·round((y − c)/q).
std::vector<double> quantize(const std::vector<double>& y, double q, double c = 0.0) {
  std::vector<double> out(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) out[i] = c + q * std::nearbyint((y[i] - c) / q);
  return out;
}

// Written to CSV with `format` and read back, as the identify command would see the column.
std::vector<double> through_text(const std::vector<double>& y, const char* format) {
  std::vector<double> out(y.size());
  char buffer[64];
  for (std::size_t i = 0; i < y.size(); ++i) {
    std::snprintf(buffer, sizeof buffer, format, y[i]);
    out[i] = std::strtod(buffer, nullptr);
  }
  return out;
}

double lattice_distance(double origin, double truth, double q) {
  return std::fabs(std::remainder(origin - truth, q));
}

void expect_quantum(const QuantumEstimate& e, double q, double origin = 0.0) {
  ASSERT_TRUE(e.found) << e.method;
  EXPECT_NEAR(e.quantum, q, kQuantumRelTolerance * q) << e.method;
  EXPECT_DOUBLE_EQ(e.counts_per_unit, 1.0 / e.quantum);
  EXPECT_LE(lattice_distance(e.origin, origin, q), kOriginRelTolerance * q) << "origin " << e.origin;
  EXPECT_LE(std::fabs(e.origin), 0.5 * e.quantum * (1.0 + 1e-12));  // the lattice point nearest 0
  EXPECT_FALSE(e.method.empty());
}

void expect_not_found(const QuantumEstimate& e) {
  EXPECT_FALSE(e.found) << "q = " << e.quantum << ": " << e.method;
  EXPECT_EQ(e.quantum, 0.0);
  EXPECT_EQ(e.counts_per_unit, 0.0);
  EXPECT_FALSE(e.method.empty());
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(DetectQuantum, EncoderCountsInRadiansAtFullPrecisionAreFound) {
  for (const double counts : {4096.0, 1024.0, 400.0}) {
    SCOPED_TRACE("counts/rev = " + std::to_string(counts));
    const double q = 2.0 * kPi / counts;
    const auto log = through_text(quantize(continuous_log(3u, 0.3 * q), q), "%.17g");
    const QuantumEstimate e = detect_quantum(log);
    expect_quantum(e, q);
    EXPECT_EQ(e.text_resolution, 0.0);  // %.17g round-trips: full binary precision
    EXPECT_GT(e.levels, 100u);
  }
}

TEST(DetectQuantum, EncodersThroughGearsAreFoundWithSixAndFourDecimals) {
  // 2π·k/N: a 2000-count encoder geared 3:1 up to the measured shaft (2π·3/2000), a 64-count motor
  // encoder behind a 30:1 gearbox read at the output (2π/1920), and a plain 4096-count encoder.
  for (const double q : {2.0 * kPi * 3.0 / 2000.0, 2.0 * kPi / (64.0 * 30.0), 2.0 * kPi / 4096.0}) {
    for (const char* format : {"%.6f", "%.4f"}) {
      for (const unsigned seed : kSeeds) {
        SCOPED_TRACE(std::string(format) + " q = " + std::to_string(q) + " seed " + std::to_string(seed));
        const auto log = through_text(quantize(continuous_log(seed, 0.3 * q), q), format);
        const QuantumEstimate e = detect_quantum(log);
        expect_quantum(e, q);
        EXPECT_DOUBLE_EQ(e.text_resolution, std::string(format) == "%.6f" ? 1e-6 : 1e-4);
      }
    }
  }
}

TEST(DetectQuantum, NineSignificantDigitsAreFound) {
  // %.9g writes 0.00153398079 with 11 decimals and 12.3488366 with 7: the tolerance follows the digits.
  const double q = 2.0 * kPi / 4096.0;
  const auto log = through_text(quantize(continuous_log(5u, 0.3 * q, 6.0), q), "%.9g");
  expect_quantum(detect_quantum(log), q);
}

TEST(DetectQuantum, PotentiometerWithOffsetOriginGivesQuantumAndOrigin) {
  // 270° over 1024 and 4096 ADC codes, with a calibration offset that is not a multiple of q.
  for (const double codes : {1024.0, 4096.0}) {
    const double q = 270.0 * kDeg / codes;
    const double origin = 0.37 * q;
    for (const char* format : {"%.17g", "%.6f"}) {
      SCOPED_TRACE(std::string(format) + " codes = " + std::to_string(codes));
      const auto log = through_text(quantize(continuous_log(9u, 0.4 * q, 1.3), q, origin), format);
      expect_quantum(detect_quantum(log), q, origin);
    }
  }
}

TEST(DetectQuantum, CoarseThreePointFiveDegreeStepsAreFound) {
  const double q = 3.5 * kDeg;
  const double origin = -0.2 * q;
  const auto log = through_text(quantize(continuous_log(13u, 0.5 * q, 1.5), q, origin), "%.6f");
  expect_quantum(detect_quantum(log), q, origin);
}

TEST(DetectQuantum, MillimetresWithACalibrationOffsetAreFound) {
  // 0.01 mm with a 0.0025 mm zero offset: the values need 4 decimals, the lattice is 100× coarser.
  constexpr double q = 0.01, origin = 0.0025;
  const auto log = through_text(quantize(continuous_log(17u, 0.4 * q, 20.0), q, origin), "%.6f");
  const QuantumEstimate e = detect_quantum(log);
  expect_quantum(e, q, origin);
  EXPECT_DOUBLE_EQ(e.text_resolution, 1e-4);
}

TEST(DetectQuantum, MillimetresOnTheDecimalGridAreOnlyPrintRounding) {
  // The documented limit of the print rule: 0.01 mm steps at origin 0 are exactly what a continuous
  // value printed with %.2f looks like, so they are not claimed as a sensor quantum.
  const auto log = through_text(quantize(continuous_log(17u, 0.004, 20.0), 0.01), "%.6f");
  const QuantumEstimate e = detect_quantum(log);
  expect_not_found(e);
  EXPECT_DOUBLE_EQ(e.text_resolution, 1e-2);
  EXPECT_TRUE(contains(e.method, "only rounded to their printed decimals (1e-2)")) << e.method;
}

TEST(DetectQuantum, PlainCountsHaveQuantumOne) {
  // Encoder counts as logged by firmware, negative ones included; integers are read as exact counts.
  const auto counts = quantize(continuous_log(19u, 0.3, 2000.0), 1.0);
  const QuantumEstimate e = detect_quantum(through_text(counts, "%.0f"));
  expect_quantum(e, 1.0);
  EXPECT_DOUBLE_EQ(e.counts_per_unit, 1.0);
  EXPECT_DOUBLE_EQ(e.text_resolution, 1.0);
}

TEST(DetectQuantum, IntegersWiderThanTheirDigitsAreASignificantDigitPrintNotCounts) {
  // Counts up to ~4000 written with %.3g: 1234 becomes 1230, so every value of four digits ends in 0
  // — a print with 3 significant digits (steps of 10 there), not counts of 1.
  const auto counts = quantize(continuous_log(19u, 0.3, 2000.0), 1.0);
  const QuantumEstimate e = detect_quantum(through_text(counts, "%.3g"));
  expect_not_found(e);
  EXPECT_TRUE(contains(e.method, "3 significant")) << e.method;
}

TEST(DetectQuantum, QuantumThatIsNeverAnAdjacentGapIsTheirCommonDivisor) {
  // Only indices ≡ 0 or 2 (mod 5) occur: sorted gaps are 2q and 3q, never q itself.
  const double q = 2.0 * kPi / 1024.0;
  std::mt19937 rng(23u);
  std::uniform_int_distribution<int> block(-60, 60);
  std::bernoulli_distribution pick(0.5);
  std::vector<double> log;
  for (int i = 0; i < 2000; ++i) log.push_back(q * (5.0 * block(rng) + (pick(rng) ? 2.0 : 0.0)));
  const QuantumEstimate e = detect_quantum(through_text(log, "%.6f"));
  expect_quantum(e, q);
  EXPECT_TRUE(contains(e.method, "the smallest gap / 2")) << e.method;
}

TEST(DetectQuantum, LatticeFarCoarserThanThePrintStepIsFoundButNotOneJustAboveIt) {
  // q = 5 print steps (0.05 mm written with %.2f) passes the ≥ 3× rule …
  const auto coarse = through_text(quantize(continuous_log(29u, 0.02, 20.0), 0.05), "%.2f");
  const QuantumEstimate found = detect_quantum(coarse);
  expect_quantum(found, 0.05);
  EXPECT_DOUBLE_EQ(found.text_resolution, 1e-2);
  // … q = 2 print steps does not: a miss by design, rounding could have made it.
  const auto fine = through_text(quantize(continuous_log(29u, 0.008, 20.0), 0.02), "%.2f");
  const QuantumEstimate missed = detect_quantum(fine);
  expect_not_found(missed);
  EXPECT_TRUE(contains(missed.method, "under 3x")) << missed.method;
}

TEST(DetectQuantum, TextResolutionIsTheLargestDecimalStepOfAllValues) {
  const auto y = continuous_log(31u, 1e-3);
  EXPECT_DOUBLE_EQ(detect_quantum(through_text(y, "%.6f")).text_resolution, 1e-6);
  EXPECT_DOUBLE_EQ(detect_quantum(through_text(y, "%.4f")).text_resolution, 1e-4);
  EXPECT_DOUBLE_EQ(detect_quantum(through_text(y, "%.3f")).text_resolution, 1e-3);
  EXPECT_EQ(detect_quantum(through_text(y, "%.17g")).text_resolution, 0.0);
  EXPECT_EQ(detect_quantum(y).text_resolution, 0.0);
}

TEST(DetectQuantum, NoisyUnquantizedMotorAngleIsNeverAQuantum) {
  for (const unsigned seed : kSeeds) {
    const auto y = continuous_log(seed, 1e-3);  // 1 mrad Gaussian noise
    for (const char* format : {"%.6f", "%.6g", "%.4f", "%.9g", "%.17g"}) {
      SCOPED_TRACE(std::string(format) + " seed " + std::to_string(seed));
      expect_not_found(detect_quantum(through_text(y, format)));
    }
    expect_not_found(detect_quantum(y));
  }
}

TEST(DetectQuantum, ContinuousValuesPrintedWithThreeDecimalsAreOnlyRounded) {
  for (const unsigned seed : kSeeds) {
    const QuantumEstimate e = detect_quantum(through_text(continuous_log(seed, 1e-3), "%.3f"));
    expect_not_found(e);
    EXPECT_TRUE(contains(e.method, "the values are only rounded to their printed decimals (1e-3)"))
        << e.method;
  }
}

TEST(DetectQuantum, LongRestsWithContinuousMotionBetweenAreNotAQuantum) {
  // A noise-free simulation with stiction: the angle sticks exactly for long stretches (few distinct
  // values, most samples) and moves continuously in between.
  for (const unsigned seed : kSeeds) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> target(-2.0, 2.0);
    std::vector<double> y;
    double angle = 0.0;
    for (int move = 0; move < 8; ++move) {
      for (int i = 0; i < 900; ++i) y.push_back(angle);  // at rest
      const double from = angle, to = target(rng);
      for (int i = 1; i <= 100; ++i) {  // smooth (cosine) motion to the next rest
        angle = from + (to - from) * 0.5 * (1.0 - std::cos(kPi * i / 100.0));
        y.push_back(angle);
      }
    }
    for (const char* format : {"%.6f", "%.17g"}) {
      SCOPED_TRACE(std::string(format) + " seed " + std::to_string(seed));
      expect_not_found(detect_quantum(through_text(y, format)));
    }
  }
}

TEST(DetectQuantum, SlowRampIsNotAQuantum) {
  for (const unsigned seed : kSeeds) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 1e-4);
    std::vector<double> exact, noisy;
    for (std::size_t i = 0; i < kSamples; ++i) {
      const double t = static_cast<double>(i) * kDt;
      exact.push_back(0.0123 * t);  // 1.23e-5 per sample: an arithmetic progression, a "lattice"
      noisy.push_back(0.0123 * t + noise(rng));
    }
    for (const char* format : {"%.6f", "%.9g", "%.17g"}) {
      SCOPED_TRACE(std::string(format) + " seed " + std::to_string(seed));
      expect_not_found(detect_quantum(through_text(exact, format)));
      expect_not_found(detect_quantum(through_text(noisy, format)));
    }
  }
  // Hold, exact ramp, hold: the index step changes only at the two kinks.
  std::vector<double> y(1000, 0.5);
  for (int i = 1; i <= 1000; ++i) y.push_back(0.5 + 3.7e-4 * i);
  y.insert(y.end(), 1000, y.back());
  const QuantumEstimate e = detect_quantum(y);
  expect_not_found(e);
  EXPECT_TRUE(contains(e.method, "exact ramp")) << e.method;
}

TEST(DetectQuantum, ConstantTooShortAndTwoLevelLogsAreNotFoundWithAReason) {
  const QuantumEstimate constant = detect_quantum(std::vector<double>(500, 1.25));
  expect_not_found(constant);
  EXPECT_EQ(constant.levels, 1u);
  EXPECT_TRUE(contains(constant.method, "constant")) << constant.method;

  const double q = 2.0 * kPi / 4096.0;
  std::vector<double> short_log;
  for (int i = 0; i < 19; ++i) short_log.push_back(q * i);
  const QuantumEstimate too_short = detect_quantum(short_log);
  expect_not_found(too_short);
  EXPECT_TRUE(contains(too_short.method, "too few finite values (19;")) << too_short.method;
  expect_not_found(detect_quantum({}));

  std::vector<double> two(100, 0.0);
  for (std::size_t i = 50; i < two.size(); ++i) two[i] = q;
  expect_not_found(detect_quantum(two));
}

TEST(DetectQuantum, NonFiniteValuesAreSkippedAndCounted) {
  const double q = 2.0 * kPi / 1024.0;
  auto log = through_text(quantize(continuous_log(37u, 0.3 * q), q), "%.6f");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  log[10] = nan;
  log[500] = inf;
  log[501] = -inf;
  const QuantumEstimate e = detect_quantum(log);
  expect_quantum(e, q);
  EXPECT_TRUE(contains(e.method, "3 non-finite values skipped")) << e.method;

  std::vector<double> all_nan(1000, nan);
  all_nan[3] = 1.0;
  const QuantumEstimate none = detect_quantum(all_nan);
  expect_not_found(none);
  EXPECT_TRUE(contains(none.method, "too few finite values (1;")) << none.method;
}

TEST(DetectQuantum, OneValueOffTheLatticeMeansNotFound) {
  // The strict policy: every finite value on the lattice (a false positive is worse than a miss).
  const double q = 2.0 * kPi / 400.0;
  auto log = through_text(quantize(continuous_log(41u, 0.3 * q), q), "%.6f");
  ASSERT_TRUE(detect_quantum(log).found);
  log[1234] += 0.37 * q;
  expect_not_found(detect_quantum(log));
}

TEST(DetectQuantum, AStrayValueOnAFinerGridDoesNotMakeTheQuantumFiner) {
  // Half a count off: on the lattice q/2, but one level cannot tell q/2 from q with a stray value.
  const double q = 2.0 * kPi / 1024.0;
  auto exact = quantize(continuous_log(53u, 0.3 * q), q);
  exact[2000] += 0.5 * q;
  const QuantumEstimate e = detect_quantum(through_text(exact, "%.6f"));
  expect_not_found(e);
  EXPECT_TRUE(contains(e.method, "2x coarser")) << e.method;
}

TEST(DetectQuantum, MillionSampleLogIsFoundAndAMillionNoisyValuesAreNot) {
  const double q = 2.0 * kPi / 4096.0;
  std::mt19937 rng(43u);
  std::normal_distribution<double> noise(0.0, 0.5 * q);
  std::vector<double> quantized(1000000), noisy(1000000);
  for (std::size_t i = 0; i < quantized.size(); ++i) {
    const double t = static_cast<double>(i) * 1e-4;
    const double angle = 3.0 * std::sin(0.7 * t) + noise(rng);
    noisy[i] = angle;
    quantized[i] = q * std::nearbyint(angle / q);
  }
  expect_quantum(detect_quantum(quantized), q);
  expect_not_found(detect_quantum(noisy));
  expect_not_found(detect_quantum(through_text(noisy, "%.6f")));
}

TEST(NoiseBeforeQuantization, SubtractsTheUniformQuantizationVariance) {
  constexpr double kClosedForm = 1e-15;  // a handful of rounding errors on O(1) numbers
  const double q = 0.01;
  const double s = 0.005;
  EXPECT_NEAR(noise_before_quantization(s, q), std::sqrt(s * s - q * q / 12.0), kClosedForm);
  EXPECT_DOUBLE_EQ(noise_before_quantization(s, 0.0), s);
  EXPECT_DOUBLE_EQ(noise_before_quantization(q / std::sqrt(12.0), q), 0.0);  // all of it quantization
  EXPECT_DOUBLE_EQ(noise_before_quantization(0.001, q), 0.0);                 // below q/√12: clamped
  EXPECT_NEAR(noise_before_quantization(s, -q), noise_before_quantization(s, q), kClosedForm);
  EXPECT_TRUE(std::isnan(noise_before_quantization(-1.0, q)));
  EXPECT_TRUE(std::isnan(noise_before_quantization(std::numeric_limits<double>::quiet_NaN(), q)));
  EXPECT_TRUE(std::isnan(noise_before_quantization(s, std::numeric_limits<double>::infinity())));
}

TEST(NoiseBeforeQuantization, RecoversTheNoiseOfASimulatedQuantizedSignal) {
  // Noise σ = q (well above the q/√12 where dithering stops working): quantization error is then nearly
  // uniform and independent, so the subtraction returns σ up to the Monte-Carlo error of 10^5 samples
  // (σ of a σ estimate ≈ 1/√(2n) ≈ 0.2 %; 1 % is 4.5 of those).
  constexpr double kMonteCarlo = 1e-2;  // relative
  const double q = 0.01, sigma = 0.01;
  std::mt19937 rng(47u);
  std::normal_distribution<double> noise(0.0, sigma);
  double sum_sq = 0.0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double e = q * std::nearbyint(noise(rng) / q);
    sum_sq += e * e;
  }
  EXPECT_NEAR(noise_before_quantization(std::sqrt(sum_sq / n), q), sigma, kMonteCarlo * sigma);
}

}  // namespace
}  // namespace motortune

// --- the measurement section of an identification (measurement_model.hpp) ---

namespace motortune {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// An open-loop staircase of the lab plant through a sensor of σ noise, then q-quantization.
std::vector<double> staircase_log(double sigma, double counts_per_unit, std::uint64_t seed) {
  PlantModel plant;
  plant.coulomb = plant.static_friction = 0.3;
  plant.u_max = 12.0;
  SimulationOptions options;
  options.duration = 6.0;
  options.measurement.noise_stddev = sigma;
  options.measurement.counts_per_unit = counts_per_unit;
  options.measurement.seed = seed;
  const Trajectory t = simulate_open_loop(
      plant, make_staircase({1.0, -1.0, 2.0, -2.0, 4.0, -4.0, 0.2, 0.0}, 0.6), 0.001, options);
  return t.output;
}

TEST(EstimateMeasurement, FindsTheQuantumAndTheNoiseOfAQuantizedNoisyLog) {
  struct Case {
    double sigma, counts;
  };
  // The hardware-like ADC (1 mrad before 4096 counts/rev) and the bundled encoder (2 mrad before 1024).
  for (const Case c : {Case{1e-3, 4096.0 / kTwoPi}, Case{2e-3, 1024.0 / kTwoPi}}) {
    const std::vector<double> y = staircase_log(c.sigma, c.counts, 7);
    const MeasurementModel m = estimate_measurement({&y}, 1.0);  // a residual far above: no cap
    constexpr double kQuantum = 0.005;  // the detector's ±0.5 %
    EXPECT_NEAR(m.counts_per_unit / c.counts, 1.0, kQuantum) << m.quantum_method;
    EXPECT_NEAR(m.quantum * m.counts_per_unit, 1.0, 1e-12);
    // The trimmed-mean third difference estimates the whole measurement error where the noise
    // dithers the quantization: between σ and √(σ² + q²/12), 10 % either side for the sampling.
    constexpr double kSampling = 0.10;
    const double q = 1.0 / c.counts;
    EXPECT_GE(m.noise_stddev, (1.0 - kSampling) * c.sigma) << m.noise_method;
    EXPECT_LE(m.noise_stddev, (1.0 + kSampling) * std::sqrt(c.sigma * c.sigma + q * q / 12.0)) << m.noise_method;
    EXPECT_NE(m.noise_method.find("third differences"), std::string::npos);
    EXPECT_TRUE(std::isnan(m.refresh_period));
  }
}

TEST(EstimateMeasurement, AnUnquantizedLogHasNoQuantumAndItsNoise) {
  const std::vector<double> y = staircase_log(1e-3, 0.0, 3);
  const MeasurementModel m = estimate_measurement({&y}, 1.0);
  EXPECT_EQ(m.counts_per_unit, 0.0) << m.quantum_method;
  EXPECT_EQ(m.quantum, 0.0);
  EXPECT_NEAR(m.noise_stddev / 1e-3, 1.0, 0.10);
}

TEST(EstimateMeasurement, TheResidualCapsTheNoiseAndOverridesWin) {
  const std::vector<double> y = staircase_log(2e-3, 0.0, 5);
  // A fit whose residual is below the differences' estimate: the residual wins (and says so).
  const MeasurementModel capped = estimate_measurement({&y}, 1e-3);
  EXPECT_DOUBLE_EQ(capped.noise_stddev, 1e-3);
  EXPECT_NE(capped.noise_method.find("residual"), std::string::npos);
  MeasurementOverrides given;
  given.counts_per_unit = 500.0;
  given.noise_stddev = 3e-4;
  const MeasurementModel m = estimate_measurement({&y}, 1e-3, given);
  EXPECT_EQ(m.counts_per_unit, 500.0);
  EXPECT_DOUBLE_EQ(m.quantum, 1.0 / 500.0);
  EXPECT_EQ(m.noise_stddev, 3e-4);
  EXPECT_NE(m.quantum_method.find("given"), std::string::npos);
  given.counts_per_unit = 0.0;  // "no quantization", said by the user
  EXPECT_EQ(estimate_measurement({&y}, 1e-3, given).quantum, 0.0);
}

}  // namespace
}  // namespace motortune

namespace motortune {
namespace {

// A position logged every 5 ms from a sensor read every 20 ms (a motor controller's encoder), as in
// the shared FRC log: runs of 4 identical values ended by jumps of many quanta.
TEST(DetectRefreshPeriod, FindsHeldSamplesAndNotAQuantizedSlowMotion) {
  constexpr double kRow = 0.005, kRefresh = 0.02, kQuantum = 1.0 / 2048.0;
  std::vector<double> t, held, slow;
  for (int k = 0; k < 800; ++k) {
    t.push_back(k * kRow);
    const double fresh_time = std::floor(k * kRow / kRefresh + 1e-9) * kRefresh;
    held.push_back(std::round(5.0 * fresh_time / kQuantum) * kQuantum);  // 5 rad/s, held
    slow.push_back(std::round(0.02 * k * kRow / kQuantum) * kQuantum);   // 0.02 rad/s: a count every 10 rows
  }
  const double found = detect_refresh_period({&held}, {&t}, kQuantum);
  EXPECT_NEAR(found, kRefresh, 1e-12);
  EXPECT_TRUE(std::isnan(detect_refresh_period({&slow}, {&t}, kQuantum)));  // 1-count steps are no refresh
  EXPECT_TRUE(std::isnan(detect_refresh_period({&held}, {}, kQuantum)));    // no time stamps: not decided
  // In the measurement: recorded, and the noise comes from the fresh samples only (a staircase in
  // time has third differences of 5 rad/s × 20 ms, not of a sensor).
  const MeasurementModel m = estimate_measurement({&held}, 1.0, {}, {&t});
  EXPECT_NEAR(m.refresh_period, kRefresh, 1e-12);
  EXPECT_LT(m.noise_stddev, 10.0 * kQuantum) << m.noise_method;
  EXPECT_NE(m.noise_method.find("fresh samples"), std::string::npos) << m.noise_method;
}

}  // namespace
}  // namespace motortune
