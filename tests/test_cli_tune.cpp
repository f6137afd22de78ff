// `motortune tune`: the executable's outputs, exit codes (0 met, 3 infeasible, 1/2 errors) and exports.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "motortune/io/json_files.hpp"
#include "motortune/metrics.hpp"
#include "motortune/simulation.hpp"
#include "support/cli_run.hpp"

namespace motortune {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;

// The lab plant (lab report K, τ; 12 V; Coulomb friction; encoder quantization).
const std::string kLabPlant = std::string(MOTORTUNE_SOURCE_DIR) + "/datasets/lab_plant.model.json";
// The issue's spec the lab designs miss.
const std::string kLabSpec = "--max-overshoot 3 --max-settling-time 0.2 --max-steady-state-error 0.01";

struct TuneCli : ::testing::Test {
  fs::path dir = testing::scratch_dir("cli_tune");
  std::string path(const char* name) const { return (dir / name).string(); }
  static nlohmann::json read_json(const std::string& file) { return nlohmann::json::parse(testing::slurp(file)); }
};

TEST_F(TuneCli, MeetsTheLabSpecAndWritesGainsThatSimulateAsReported) {
  const auto r = run_cli("tune '" + kLabPlant + "' " + kLabSpec + " -o '" + path("gains.json") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("spec met"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lab root locus"), std::string::npos) << r.out;
  const nlohmann::json j = read_json(path("gains.json"));
  EXPECT_TRUE(j["satisfied"].get<bool>());
  EXPECT_EQ(j["history"].size(), j["evaluations"].get<std::size_t>());
  ASSERT_EQ(j["baselines"].size(), 6u);
  // The written controller, re-simulated by the library and judged by step_metrics.
  const io::GainsDocument gains = io::read_gains_file(path("gains.json"));
  SimulationOptions options;
  options.duration = 2.0;  // the default horizon, 10 × settling limit
  const Trajectory t = simulate_closed_loop(io::read_model_file(kLabPlant).plant, gains.controller,
                                            make_step(1.0), options);
  const StepMetrics m = step_metrics(t.time, t.reference, t.position, t.input);  // of the motor, as tune
  EXPECT_LE(m.overshoot_percent, 3.0);
  EXPECT_LE(m.settling_time, 0.2);
  EXPECT_LE(std::fabs(m.steady_state_error), 0.01);
  // Same samples, interpolation written differently: equal up to rounding.
  constexpr double kRoundingTolerance = 1e-12;  // [s]
  EXPECT_NEAR(j["metrics"]["settling_time"].get<double>(), m.settling_time, kRoundingTolerance);
}

TEST_F(TuneCli, InfeasibleSpecExitsWithThreeAndWritesTheCompromise) {
  const auto r = run_cli("tune '" + kLabPlant + "' --max-settling-time 0.02 --max-evaluations 300 -o '" +
                         path("best.json") + "'");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("settling_time misses by"), std::string::npos) << r.err;
  const nlohmann::json j = read_json(path("best.json"));
  EXPECT_FALSE(j["satisfied"].get<bool>());
  bool reported = false;
  for (const auto& q : j["requirements"])
    if (q["name"] == "settling_time") reported = !q["met"].get<bool>() && q["miss"].get<double>() > 0.0;
  EXPECT_TRUE(reported);
}

TEST_F(TuneCli, SpecFileIsReadAndFlagsOverrideIt) {
  testing::write_text(path("spec.json"), R"({"max_overshoot": 3, "max_settling_time": 0.5, "max_steady_state_error": 0.01})");
  const auto r = run_cli("tune '" + kLabPlant + "' --spec '" + path("spec.json") +
                         "' --max-settling-time 0.2 --max-evaluations 200 -q -o '" + path("g.json") + "'");
  ASSERT_NE(r.exit_code, 1) << r.err;
  const nlohmann::json j = read_json(path("g.json"));
  EXPECT_EQ(j["spec"]["max_settling_time"].get<double>(), 0.2);
  EXPECT_EQ(j["spec"]["max_overshoot"].get<double>(), 3.0);
  EXPECT_TRUE(r.out.empty()) << r.out;  // --quiet
}

TEST_F(TuneCli, BadSpecKeyIsADataErrorNamingFileAndKey) {
  testing::write_text(path("typo.json"), R"({"max_overshot": 3})");
  const auto r = run_cli("tune '" + kLabPlant + "' --spec '" + path("typo.json") + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("typo.json: max_overshot: unknown key"), std::string::npos) << r.err;
}

TEST_F(TuneCli, RobustWithoutUncertaintySaysSoAndIsAUsageError) {
  const auto r = run_cli("tune '" + kLabPlant + "' --robust 5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("has no \"stddev\""), std::string::npos) << r.err;
}

TEST_F(TuneCli, RobustUsesTheModelsStddevAndReportsTheFraction) {
  nlohmann::json model = nlohmann::json::parse(testing::slurp(kLabPlant));
  model["stddev"] = {{"K", 0.2}, {"tau", 0.004}, {"coulomb", 0.03}};
  testing::write_text(path("model.json"), io::dump_json(model));
  const auto r = run_cli("tune '" + path("model.json") + "' " + kLabSpec +
                         " --robust 4 --max-evaluations 300 -o '" + path("robust.json") + "'");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.err;
  EXPECT_NE(r.err.find("no \"correlation\""), std::string::npos) << r.err;  // said clearly
  const nlohmann::json j = read_json(path("robust.json"));
  EXPECT_EQ(j["robust"]["plants"].get<int>(), 4);
  const double fraction = j["robust"]["fraction_satisfied"].get<double>();
  EXPECT_GE(fraction, 0.0);
  EXPECT_LE(fraction, 1.0);
}

TEST_F(TuneCli, SameSeedWritesTheSameGains) {
  const std::string common = "tune '" + kLabPlant + "' " + kLabSpec + " --algorithm crs2 --max-evaluations 200 --seed 11 -q -o '";
  ASSERT_NE(run_cli(common + path("a.json") + "'").exit_code, 1);
  ASSERT_NE(run_cli(common + path("b.json") + "'").exit_code, 1);
  EXPECT_EQ(read_json(path("a.json"))["controller"], read_json(path("b.json"))["controller"]);
}

TEST_F(TuneCli, ExportsCHeaderToStdoutAndRos2YamlToAFile) {
  const auto header = run_cli("tune '" + kLabPlant + "' --max-evaluations 100 --export c-header");
  ASSERT_NE(header.exit_code, 1) << header.err;
  EXPECT_EQ(header.out.rfind("// PID gains tuned by motortune", 0), 0u) << header.out;
  EXPECT_NE(header.out.find("#define MOTORTUNE_KP "), std::string::npos);
  EXPECT_NE(header.err.find("tuned ("), std::string::npos);  // the summary moved to stderr
  const auto yaml = run_cli("tune '" + kLabPlant + "' --max-evaluations 100 --export ros2-yaml --export-file '" +
                            path("pid.yaml") + "'");
  ASSERT_NE(yaml.exit_code, 1) << yaml.err;
  const std::string text = testing::slurp(path("pid.yaml"));
  EXPECT_NE(text.find("antiwindup_strategy: conditional_integration"), std::string::npos) << text;
  EXPECT_NE(text.find("  p: "), std::string::npos) << text;
  EXPECT_EQ(run_cli("tune '" + kLabPlant + "' --export matlab").exit_code, 2);
}

}  // namespace
}  // namespace motortune

namespace motortune {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;

struct TuneCliMeasurement : ::testing::Test {
  fs::path dir = testing::scratch_dir("cli_tune_measurement");
  std::string path(const char* name) const { return (dir / name).string(); }
  // The lab plant as identify would write it from a 2 ms log, with its sensor.
  void write_model() const {
    testing::write_text(path("model.json"), R"({"format": "motortune.model/1",
      "plant": {"K": 4.9, "tau": 0.085, "coulomb": 0.3, "u_max": 12, "counts_per_unit": 651.9},
      "measurement": {"noise_stddev": 0.001, "counts_per_unit": 651.9},
      "identification": {"sample_time": 0.002}})");
  }
};

TEST_F(TuneCliMeasurement, TheModelsNoiseIsSimulatedAndAnOtherSampleTimeIsNoted) {
  write_model();
  const auto r = run_cli("tune '" + path("model.json") + "' --max-overshoot 3 --max-settling-time 0.3 -o '" +
                         path("g.json") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.err.find("differs from the log's sample time 0.002 s"), std::string::npos) << r.err;
  const nlohmann::json j = nlohmann::json::parse(testing::slurp(path("g.json")));
  EXPECT_DOUBLE_EQ(j["spec"]["noise_stddev"].get<double>(), 0.001);
  EXPECT_DOUBLE_EQ(j["spec"]["counts_per_unit"].get<double>(), 651.9);
  EXPECT_LE(j["metrics"]["standstill"]["input_noise_predicted"].get<double>(), 0.48);
  EXPECT_EQ(j["uncertainty_set"].size(), 5u);
  EXPECT_TRUE(j["notes"].is_array());
  // --noise overrides the model's (and is recorded); the tuner then needs a quieter controller.
  const auto loud = run_cli("tune '" + path("model.json") + "' --max-overshoot 3 --max-settling-time 0.5 --noise 0.004 "
                            "-q -o '" + path("loud.json") + "'");
  ASSERT_NE(loud.exit_code, 1) << loud.err;
  const nlohmann::json l = nlohmann::json::parse(testing::slurp(path("loud.json")));
  EXPECT_DOUBLE_EQ(l["spec"]["noise_stddev"].get<double>(), 0.004);
  EXPECT_LT(l["controller"]["kp"].get<double>(), j["controller"]["kp"].get<double>());
}

TEST_F(TuneCliMeasurement, AnInfeasibleNoiseLimitExitsThreeNamingTheTradeoff) {
  write_model();
  const auto r = run_cli("tune '" + path("model.json") + "' --max-overshoot 3 --max-settling-time 0.3 "
                         "--max-input-noise 0.02 --max-evaluations 400 -q -o '" + path("g.json") + "'");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("the step requirements need a controller-output noise sigma of"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("above the limit 0.02"), std::string::npos) << r.err;
  const nlohmann::json j = nlohmann::json::parse(testing::slurp(path("g.json")));
  EXPECT_EQ(j["diagnosis"]["binding"], "noise");
  EXPECT_GT(j["diagnosis"]["needed_input_noise"].get<double>(), 0.02);
}

TEST_F(TuneCliMeasurement, TradeoffWritesTheFrontWithTheChosenPoint) {
  write_model();
  const auto r = run_cli("tune '" + path("model.json") + "' --max-overshoot 3 --max-settling-time 0.3 --tradeoff 3 "
                         "--max-evaluations 300 -q -o '" + path("g.json") + "'");
  ASSERT_NE(r.exit_code, 1) << r.err;
  const nlohmann::json j = nlohmann::json::parse(testing::slurp(path("g.json")));
  ASSERT_EQ(j["tradeoff"].size(), 3u);
  int chosen = 0;
  for (const auto& p : j["tradeoff"]) chosen += p["chosen"].get<bool>() ? 1 : 0;
  EXPECT_EQ(chosen, 1);
  EXPECT_EQ(run_cli("tune '" + path("model.json") + "' --tradeoff 1 -q").exit_code, 2);
}

// Issue 13 item 4: a profile tune's report plots the tracking error with and without feedforward and
// quotes both largest errors as gains.json states them.
TEST_F(TuneCli, ProfileTuneReportPlotsTheTrackingErrorWithAndWithoutFeedforward) {
  const auto t = run_cli("tune '" + kLabPlant + "' --reference 'trapezoid:distance=2,velocity=20,acceleration=400' "
                         "--max-tracking-error 0.02 -o '" + path("gains.json") + "'");
  ASSERT_TRUE(t.exit_code == 0 || t.exit_code == 3) << t.err << t.out;
  const nlohmann::json j = read_json(path("gains.json"));
  const double with = j["tracking"]["max_error_feedforward"].get<double>();
  const double without = j["tracking"]["max_error_feedback_only"].get<double>();
  EXPECT_LE(with, 0.5 * without) << "the issue's acceptance: feedforward at least halves the error";
  const std::string log = std::string(MOTORTUNE_SOURCE_DIR) + "/datasets/open_loop_staircase.csv";
  const auto r = run_cli("report '" + log + "' --model '" + kLabPlant + "' --gains '" + path("gains.json") + "' -o '" +
                         path("report.html") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = testing::slurp(path("report.html"));
  const std::size_t begin = html.find("<h2 id=\"tracking\"");
  ASSERT_NE(begin, std::string::npos);
  const std::string section = html.substr(begin, html.find("<h2 ", begin + 1) - begin);
  EXPECT_NE(section.find("<title>with feedforward</title>"), std::string::npos);
  EXPECT_NE(section.find("<title>feedback only</title>"), std::string::npos);
  char cell[64];
  std::snprintf(cell, sizeof cell, "<td>with feedforward</td><td>%.4g</td>", with);
  EXPECT_NE(section.find(cell), std::string::npos) << cell;
  std::snprintf(cell, sizeof cell, "%.4g", without);
  EXPECT_NE(section.find(std::string("<td>feedback only</td><td><span class=\"miss\">") + cell + "</span></td>"), std::string::npos)
      << "over the 0.02 limit: " << cell;
}

}  // namespace
}  // namespace motortune
