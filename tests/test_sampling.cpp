// Tests of the sampling description, the sanity hints and the onset detection (io/sampling).
#include "motortune/io/sampling.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "motortune/simulation.hpp"

namespace motortune::io {
namespace {

TEST(Sampling, DescribesUniformAndNonUniformLogsTruthfully) {
  std::vector<double> uniform;
  for (int k = 0; k < 1000; ++k) uniform.push_back(0.005 * k);
  const SamplingSummary u = describe_sampling(uniform);
  EXPECT_TRUE(u.uniform);
  EXPECT_NEAR(u.median, 0.005, 1e-12);
  EXPECT_EQ(u.intervals, 999u);
  ASSERT_EQ(u.counts.size(), 1u);  // min == max up to rounding? at least one bin, all counted
  EXPECT_EQ(u.counts[0], 999u);
  // Arduino-like: 0.23 ms at rest, 10 ms at speed.
  std::vector<double> mixed{0.0};
  for (int k = 0; k < 600; ++k) mixed.push_back(mixed.back() + (k < 400 ? 0.23e-3 : 10e-3));
  const SamplingSummary m = describe_sampling(mixed);
  EXPECT_FALSE(m.uniform);
  EXPECT_NEAR(m.min, 0.23e-3, 1e-9);
  EXPECT_NEAR(m.max, 10e-3, 1e-9);
  EXPECT_NEAR(m.median, 0.23e-3, 1e-9);
  std::size_t total = 0;
  for (std::size_t c : m.counts) total += c;
  EXPECT_EQ(total, 600u);
  EXPECT_EQ(m.counts.front(), 400u);
  EXPECT_EQ(m.counts.back(), 200u);
  EXPECT_NE(m.description.find("non-uniform"), std::string::npos) << m.description;
  EXPECT_NE(m.description.find("range 230 µs to 10 ms"), std::string::npos) << m.description;
}

TEST(Sampling, HintsAtTheTimeUnitWhenTauIsAbsurd) {
  FitSanityInput micro;  // the case: micros() read as seconds
  micro.tau = 6.2e5;
  micro.K = 1e-5;
  micro.duration = 6.3e6;
  micro.median_dt = 404.0;
  std::vector<std::string> hints = sanity_hints(micro);
  ASSERT_FALSE(hints.empty());
  EXPECT_NE(hints[0].find("is the time column in µs? --time-scale 1e-6"), std::string::npos) << hints[0];
  FitSanityInput milli;
  milli.tau = 85.0;
  milli.K = 4.9e-3;
  milli.duration = 6000.0;
  milli.median_dt = 1.0;
  hints = sanity_hints(milli);
  ASSERT_FALSE(hints.empty());
  EXPECT_NE(hints[0].find("--time-scale 1e-3"), std::string::npos) << hints[0];
  FitSanityInput fine;
  fine.tau = 0.085;
  fine.K = 4.9;
  fine.duration = 6.0;
  fine.median_dt = 0.001;
  EXPECT_TRUE(sanity_hints(fine).empty());
  FitSanityInput counts = fine;
  counts.K = 3.2e5;
  ASSERT_EQ(sanity_hints(counts).size(), 1u);
  EXPECT_NE(sanity_hints(counts)[0].find("--output-scale 2*pi/COUNTS_PER_REV"), std::string::npos);
}

TEST(Sampling, FindsTheOnsetOfAStepFromThePositionAlone) {
  PlantModel plant;
  plant.K = 20.0;
  plant.tau = 0.05;
  SimulationOptions options;
  options.duration = 2.0;
  const Trajectory run = simulate_open_loop(plant, make_step(6.0, 1.0), 1e-4, options);
  std::vector<double> counts;  // 400 counts per revolution
  for (double theta : run.position) counts.push_back(std::floor(theta * 400.0 / (2.0 * M_PI)));
  const double onset = detect_motion_onset(run.time, counts, true);
  EXPECT_NEAR(onset, 1.0, 2e-3);  // within 2 ms of the step (8 counts take ≈ 5 ms here)
  const double from_velocity = detect_motion_onset(run.time, run.velocity, false);
  EXPECT_NEAR(from_velocity, 1.0, 1e-3);
  EXPECT_TRUE(std::isnan(detect_motion_onset(run.time, std::vector<double>(run.size(), 2.0), true)));
}

}  // namespace
}  // namespace motortune::io
