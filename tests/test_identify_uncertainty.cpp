// Tests of identify's uncertainty (identify.hpp; the empirical σ: src/identify/empirical_covariance.hpp,
// model.json's keys: io/identify_json.hpp): the time-block sandwich covers the Monte-Carlo spread under
// coloured (AR(1)) residual noise where the linearized σ does not, stays tight with white noise and the
// right model, its groups are contiguous time blocks, and model.json round-trips both σ sets.
#include "motortune/identify.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../src/identify/empirical_covariance.hpp"
#include "motortune/error.hpp"
#include "motortune/io/identify_json.hpp"
#include "motortune/io/tune_json.hpp"
#include "motortune/tune.hpp"
#include "motortune/simulation.hpp"
#include "support/lab_truth.hpp"

namespace motortune {
namespace {

constexpr double kPi = 3.14159265358979323846;

using test_support::lab_truth;

// The open-loop staircase of both polarities (identify_montecarlo's), repeated to fill `duration`.
Signal staircase(double duration) {
  const std::vector<double> levels = {2.0, -2.0, 4.0, -4.0, 6.0, -3.0, 1.5, -6.0, 3.0, -1.0, 5.0, -5.0};
  std::vector<double> all;
  while (0.5 * static_cast<double>(all.size()) < duration) all.insert(all.end(), levels.begin(), levels.end());
  return make_staircase(all, 0.5);
}

// N(0, 1) by Box–Muller from std::mt19937_64 (whose output the standard fixes): the same on every platform.
struct Gaussian {
  std::mt19937_64 engine;
  explicit Gaussian(std::uint64_t seed) : engine(seed) {}
  double operator()() {
    const double u1 = (static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = (static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
};

// The lab plant open loop at 1 kHz, noise-free, then AR(1) output noise e_k = φ e_{k−1} + w_k of
// marginal σ `noise` (φ = 0: white).
Experiment open_loop_log(std::uint64_t seed, double duration, double phi, double noise) {
  SimulationOptions simulation;
  simulation.duration = duration;
  const Trajectory tr = simulate_open_loop(lab_truth(), staircase(duration), 0.001, simulation);
  Experiment e;
  e.source = "seed " + std::to_string(seed);
  e.time = tr.time;
  e.input = tr.input;
  e.output = tr.output;
  Gaussian gauss(seed);
  const double innovation = noise * std::sqrt(1.0 - phi * phi);
  double colour = noise * gauss();  // (stationary from the start)
  for (double& y : e.output) {
    y += colour;
    colour = phi * colour + innovation * gauss();
  }
  return e;
}

struct MonteCarlo {
  double spread[2] = {0.0, 0.0};       // K, τ: standard deviation of the estimates over the seeds
  double linearized[2] = {0.0, 0.0};   // mean reported linearized σ
  double empirical[2] = {0.0, 0.0};    // mean empirical σ
  double reported[2] = {0.0, 0.0};     // mean reported σ (the larger)
  std::size_t groups = 0;
};

// `search_delay`: identify's default delay search (the empirical σ then carries the delay's spread);
// else the delay fixed at its true 0.
MonteCarlo monte_carlo(int seeds, double duration, double phi, double noise, bool search_delay) {
  IdentifyOptions options;
  if (!search_delay) options.delay_samples = 0;
  std::vector<double> values[2];
  MonteCarlo mc;
  for (int s = 1; s <= seeds; ++s) {
    const IdentifyResult r = identify({open_loop_log(static_cast<std::uint64_t>(s), duration, phi, noise)}, options);
    mc.groups = r.stddev_groups;
    for (int i = 0; i < 2; ++i) {
      values[i].push_back(r.values[static_cast<std::size_t>(i)]);
      mc.linearized[i] += r.stddev_linearized[static_cast<std::size_t>(i)] / seeds;
      mc.empirical[i] += r.stddev_empirical[static_cast<std::size_t>(i)] / seeds;
      mc.reported[i] += r.stddev[static_cast<std::size_t>(i)] / seeds;
    }
  }
  for (int i = 0; i < 2; ++i) {
    double mean = 0.0, square = 0.0;
    for (double v : values[i]) mean += v / seeds;
    for (double v : values[i]) square += (v - mean) * (v - mean);
    mc.spread[i] = std::sqrt(square / (seeds - 1));
  }
  return mc;
}

// The acceptance: the empirical σ covers the Monte-Carlo spread (reported/spread ≥ 0.7: 30
// seeds estimate a spread to ±13 %, and the sandwich's own mean is ~5 % low with 16 blocks) where the
// linearized one does not (< 0.5: white-noise theory, which AR(1) at φ 0.98 makes ~8× too small).
constexpr int kSeeds = 30;
constexpr double kCovers = 0.7;
constexpr double kDoesNotCover = 0.5;

void expect_empirical_covers(const MonteCarlo& mc, const char* label, int parameters = 2) {
  const char* names[2] = {"K", "tau"};
  for (int i = 0; i < parameters; ++i) {
    std::printf("  %s, AR(1) 0.98, %d seeds, %zu groups: %s spread %.3g, linearized/spread %.3f, "
                "empirical/spread %.3f, reported/spread %.3f\n", label, kSeeds, mc.groups, names[i], mc.spread[i],
                mc.linearized[i] / mc.spread[i], mc.empirical[i] / mc.spread[i], mc.reported[i] / mc.spread[i]);
    EXPECT_GE(mc.empirical[i] / mc.spread[i], kCovers) << label << " " << names[i];
    EXPECT_GE(mc.reported[i] / mc.spread[i], kCovers) << label << " " << names[i];
    EXPECT_LT(mc.linearized[i] / mc.spread[i], kDoesNotCover) << label << " " << names[i];
  }
  EXPECT_EQ(mc.groups, identification::kMaxGroups) << label;  // (28 segments of 0.425 s)
}

TEST(IdentifyUncertainty, EmpiricalStddevCoversSpreadUnderColouredNoise) {
  expect_empirical_covers(monte_carlo(kSeeds, 12.0, 0.98, 1e-3, false), "delay fixed");
}

// With the delay searched (the default) K is covered as well. τ is not (empirical/spread 0.41): its
// spread triples (4.7e-5 against 1.7e-5) although every seed finds delay 0, because the horizon is
// chosen from the initial guess's τ, which the delay range changes (0.4216 s here, 0.4289 s with the
// delay fixed), and 2 of the 30 seeds move τ by 1.5e-4 at that horizon: a spread across tuning
// choices, which no resampling of one fit sees (issue 12 item 3 chooses the horizon from the fitted τ).
// A delay column in the score covered it (0.84) only by doubling τ's σ on every log, also with white
// noise where the grid delay does not move; it was not kept (docs/identify.md).
TEST(IdentifyUncertainty, EmpiricalStddevOfGainCoversSpreadWithTheDelaySearched) {
  expect_empirical_covers(monte_carlo(kSeeds, 12.0, 0.98, 1e-3, true), "delay searched", 1);
}

// White noise and the right model: the empirical σ is no blanket inflation. The standard lab log
// (identify_montecarlo's: 3 s staircase, 1 mrad noise, 2048-line encoder), seeds 1–10.
constexpr double kWhiteSigmas = 3.0;             // truth within 3 σ
constexpr double kWhiteRelativeGain = 5e-4;      // σ(K)/K ≤ 0.05 % (issue 12's acceptance; CRB ≈ 0.0053 %)
constexpr double kWhiteEmpiricalRatio = 2.0;     // the sandwich within 2× the linearized σ (6 groups: ±30 %)

TEST(IdentifyUncertainty, WhiteNoiseStaysTight) {
  const PlantModel truth = lab_truth();
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    SimulationOptions simulation;
    simulation.duration = 3.0;
    simulation.measurement.noise_stddev = 1e-3;
    simulation.measurement.counts_per_unit = 8192.0 / (2.0 * kPi);
    simulation.measurement.seed = seed;
    const Trajectory tr = simulate_open_loop(truth, staircase(6.0), 0.001, simulation);
    Experiment e;
    e.source = "lab";
    e.time = tr.time;
    e.input = tr.input;
    e.output = tr.output;
    const IdentifyResult r = identify({e}, IdentifyOptions{});
    ASSERT_EQ(r.names[0], "K");
    ASSERT_EQ(r.names[1], "tau");
    ASSERT_EQ(r.stddev_source.size(), r.names.size());
    EXPECT_GT(r.stddev_groups, 0u) << "seed " << seed;
    const double truths[2] = {truth.K, truth.tau};
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_LE(std::fabs(r.values[i] - truths[i]), kWhiteSigmas * r.stddev[i]) << r.names[i] << " seed " << seed;
      EXPECT_GE(r.stddev[i], r.stddev_linearized[i]) << r.names[i];
      EXPECT_GE(r.stddev[i], r.stddev_empirical[i]) << r.names[i];
      EXPECT_LE(r.stddev_empirical[i], kWhiteEmpiricalRatio * r.stddev_linearized[i]) << r.names[i] << " seed " << seed;
    }
    EXPECT_LE(r.stddev[0] / r.values[0], kWhiteRelativeGain) << "seed " << seed;
  }
}

TEST(IdentifyUncertainty, GroupsAreContiguousTimeBlocksOfAboutEqualSize) {
  using namespace identification;
  FitData data;
  data.series.resize(2);
  ShootingProblem problem;
  problem.data = &data;
  // 40 segments over two series, the second series' segments half as long.
  for (std::size_t j = 0; j < 40; ++j) {
    const std::size_t size = j < 20 ? 400 : 200;
    const std::size_t begin = (j % 20) * size;
    problem.segments.push_back(Segment{j < 20 ? 0u : 1u, begin, begin + size});
  }
  std::size_t groups = 0;
  const std::vector<std::size_t> group = segment_groups(problem, groups);
  EXPECT_EQ(groups, kMaxGroups);
  ASSERT_EQ(group.size(), problem.segments.size());
  std::vector<std::size_t> residuals(groups, 0);
  for (std::size_t j = 0; j < group.size(); ++j) {
    if (j > 0) {
      EXPECT_TRUE(group[j] == group[j - 1] || group[j] == group[j - 1] + 1) << j;  // contiguous
    }
    residuals[group[j]] += problem.segments[j].size();
  }
  EXPECT_EQ(group.front(), 0u);
  EXPECT_EQ(group.back(), groups - 1);
  const double mean = static_cast<double>(problem.residuals()) / static_cast<double>(groups);
  for (std::size_t g = 0; g < groups; ++g)  // (whole segments: within one segment of the mean)
    EXPECT_NEAR(static_cast<double>(residuals[g]), mean, 400.0) << g;
  problem.segments.resize(kMinGroups - 1);
  segment_groups(problem, groups);
  EXPECT_EQ(groups, 0u);  // too few segments: no empirical σ
}

TEST(IdentifyUncertainty, ModelJsonRoundTripsBothStddevSets) {
  const IdentifyResult r = identify({open_loop_log(3, 12.0, 0.98, 1e-3)}, IdentifyOptions{});
  ASSERT_EQ(r.stddev_source.size(), r.names.size());
  const nlohmann::json doc = io::identify_result_to_json(r, io::Units{}, {"log.csv"});
  // (Through text, as a file.)
  const nlohmann::json back = nlohmann::json::parse(doc.dump());
  io::StddevSets sets;
  ASSERT_TRUE(io::stddev_sets_from_json(back, "model.json", sets));
  bool any_empirical = false;
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    const std::string& name = r.names[i];
    ASSERT_EQ(sets.source.count(name), 1u) << name;
    EXPECT_EQ(sets.source[name], r.stddev_source[i]) << name;
    EXPECT_DOUBLE_EQ(sets.linearized[name], r.stddev_linearized[i]) << name;
    EXPECT_DOUBLE_EQ(sets.empirical[name], r.stddev_empirical[i]) << name;
    EXPECT_DOUBLE_EQ(back["stddev"][name].get<double>(), r.stddev[i]) << name;
    any_empirical = any_empirical || r.stddev_source[i] == StddevSource::kEmpirical;
  }
  EXPECT_TRUE(any_empirical);  // (AR(1) at 0.98: the empirical σ is the larger for K and τ)
  EXPECT_EQ(back["identification"]["stddev_groups"].get<std::size_t>(), r.stddev_groups);
  // tune --robust draws from the chosen σ and its correlation (read_plant_uncertainty reads "stddev").
  PlantUncertainty drawn;
  bool correlated = false;
  ASSERT_TRUE(io::read_plant_uncertainty(back, "model.json", drawn, correlated));
  EXPECT_TRUE(correlated);
  ASSERT_EQ(drawn.names.size(), r.names.size());
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    std::size_t at = 0;  // (the reader's order is the JSON object's)
    while (at < drawn.names.size() && drawn.names[at] != r.names[i]) ++at;
    ASSERT_LT(at, drawn.names.size()) << r.names[i];
    EXPECT_DOUBLE_EQ(drawn.stddev[at], r.stddev[i]) << r.names[i];
    EXPECT_GE(drawn.stddev[at], r.stddev_linearized[i]) << r.names[i];
  }
  // A file from before the empirical σ has none of the keys: still read, nothing found.
  nlohmann::json old = back;
  old.erase("stddev_source");
  old.erase("stddev_linearized");
  old.erase("stddev_empirical");
  EXPECT_FALSE(io::stddev_sets_from_json(old, "old.json", sets));
  EXPECT_TRUE(sets.source.empty());
  // A malformed one names the key.
  nlohmann::json bad = back;
  bad["stddev_source"]["K"] = "guessed";
  try {
    io::stddev_sets_from_json(bad, "bad.json", sets);
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: stddev_source.K"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace motortune
