// `motortune metrics`: runs the built executable on small CSV logs written to a temporary folder.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "motortune/io/json_files.hpp"
#include "motortune/metrics.hpp"
#include "motortune/simulation.hpp"
#include "support/cli_run.hpp"

namespace motortune {
namespace {

namespace fs = std::filesystem;

// 17 significant digits in the CSV and in the JSON: the CLI reproduces the library to rounding.
constexpr double kRoundTripTolerance = 1e-12;
constexpr double kDt = 1e-3;  // sample time of the synthetic logs [s]

using testing::CliRun;
using testing::run_cli;

fs::path scratch_dir() { return testing::scratch_dir("cli_metrics"); }

// The scratch folder goes when the test program ends.
const struct ScratchCleanup {
  ~ScratchCleanup() {
    std::error_code ignored;
    fs::remove_all(scratch_dir(), ignored);
  }
} scratch_cleanup;

fs::path write_file(const std::string& name, const std::string& content) {
  const fs::path path = scratch_dir() / name;
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

struct Log {
  std::vector<double> time, reference, input, output, velocity;
};

// First-order response 1 − e^{−t/T} with an input that saturates at +12 for the first 100 samples.
Log first_order_log(double T, double duration) {
  Log log;
  const auto samples = static_cast<int>(std::lround(duration / kDt)) + 1;
  for (int k = 0; k < samples; ++k) {
    const double t = k * kDt;
    log.time.push_back(t);
    log.reference.push_back(1.0);
    log.output.push_back(1.0 - std::exp(-t / T));
    log.input.push_back(k < 100 ? 12.0 : 2.0 * std::exp(-t / T));
    log.velocity.push_back(std::exp(-t / T) / T);
  }
  return log;
}

std::string to_csv(const Log& log, const std::vector<std::string>& header) {
  std::ostringstream out;
  out.precision(17);
  for (std::size_t j = 0; j < header.size(); ++j) out << (j ? "," : "") << header[j];
  out << "\n";
  for (std::size_t i = 0; i < log.time.size(); ++i)
    out << log.time[i] << "," << log.reference[i] << "," << log.input[i] << "," << log.output[i] << ","
        << log.velocity[i] << "\n";
  return out.str();
}

void expect_number(const nlohmann::json& j, const char* key, double expected) {
  if (std::isnan(expected)) {
    EXPECT_TRUE(j.at(key).is_null()) << key << ": " << j.at(key);
  } else {
    ASSERT_TRUE(j.at(key).is_number()) << key << ": " << j.at(key);
    EXPECT_NEAR(j.at(key).get<double>(), expected, kRoundTripTolerance * std::max(1.0, std::fabs(expected)))
        << key;
  }
}

TEST(CliMetrics, JsonOfASimulateStyleLogMatchesTheLibrary) {
  constexpr double T = 0.05;
  const Log log = first_order_log(T, 1.0);
  const fs::path csv = write_file("first_order.csv", to_csv(log, {"time", "reference", "input", "output", "velocity"}));
  const CliRun r = run_cli("metrics '" + csv.string() + "' --u-max 12 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);

  const std::set<std::string> expected_keys = {
      "rise_time", "settling_time", "overshoot_percent", "peak", "peak_time", "steady_state_error", "iae", "ise",
      "itae", "max_abs_input", "saturated_fraction", "hold_input_stddev", "hold_input_total_variation",
      "step_time", "initial_value", "final_value", "notes"};
  std::set<std::string> keys;
  for (const auto& item : j.items()) keys.insert(item.key());
  EXPECT_EQ(keys, expected_keys);

  StepMetricsOptions options;
  options.u_max = 12.0;
  const StepMetrics m = step_metrics(log.time, log.reference, log.output, log.input, options);
  expect_number(j, "rise_time", m.rise_time);
  expect_number(j, "settling_time", m.settling_time);
  expect_number(j, "overshoot_percent", m.overshoot_percent);
  expect_number(j, "peak", m.peak);
  expect_number(j, "peak_time", m.peak_time);
  expect_number(j, "steady_state_error", m.steady_state_error);
  expect_number(j, "iae", m.iae);
  expect_number(j, "ise", m.ise);
  expect_number(j, "itae", m.itae);
  expect_number(j, "hold_input_stddev", m.hold_input_stddev);
  expect_number(j, "hold_input_total_variation", m.hold_input_total_variation);
  expect_number(j, "max_abs_input", 12.0);
  expect_number(j, "saturated_fraction", 100.0 / static_cast<double>(log.time.size()));  // 100 samples at 12
  expect_number(j, "step_time", 0.0);
  expect_number(j, "initial_value", 0.0);
  expect_number(j, "final_value", m.final_value);
  EXPECT_TRUE(j.at("notes").is_array() && j.at("notes").empty());
  // Closed form, within what 1 kHz linear interpolation allows (curvature error ≈ dt²/(8T) ≈ 3e-6 s).
  EXPECT_NEAR(j.at("rise_time").get<double>(), T * std::log(9.0), 1e-5);
}

TEST(CliMetrics, NamedColumnsWithoutInput) {
  const Log log = first_order_log(0.05, 1.0);
  std::ostringstream csv;
  csv.precision(17);
  csv << "# a hand-made log\nt;r;y\n";
  for (std::size_t i = 0; i < log.time.size(); ++i)
    csv << log.time[i] << ";" << log.reference[i] << ";" << log.output[i] << "\n";
  const fs::path path = write_file("named.csv", csv.str());
  const CliRun r = run_cli("metrics '" + path.string() + "' --time t --reference r --output y --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j.at("max_abs_input").is_null());
  EXPECT_TRUE(j.at("saturated_fraction").is_null());
  expect_number(j, "rise_time", step_metrics(log.time, log.reference, log.output).rise_time);
  // By 1-based index works as well.
  const CliRun by_index = run_cli("metrics '" + path.string() + "' --time 1 --reference 2 --output 3 --json");
  ASSERT_EQ(by_index.exit_code, 0) << by_index.err;
  EXPECT_EQ(nlohmann::json::parse(by_index.out), j);
}

TEST(CliMetrics, FlatOutputGivesNullsAndANote) {
  const fs::path path = write_file("flat.csv", "time,reference,output\n0,1,0\n0.1,1,0\n0.2,1,0\n0.3,1,0\n");
  const CliRun r = run_cli("metrics '" + path.string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key : {"rise_time", "settling_time", "overshoot_percent", "peak", "peak_time"})
    EXPECT_TRUE(j.at(key).is_null()) << key;
  ASSERT_FALSE(j.at("notes").empty());
  EXPECT_NE(j.at("notes")[0].get<std::string>().find("never rises"), std::string::npos);
  expect_number(j, "steady_state_error", 1.0);
  // The table prints n/a and the note.
  const CliRun table = run_cli("metrics '" + path.string() + "'");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("n/a"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("note: never rises"), std::string::npos) << table.out;
}

TEST(CliMetrics, TableHasUnits) {
  const Log log = first_order_log(0.05, 1.0);
  const fs::path csv = write_file("table.csv", to_csv(log, {"time", "reference", "input", "output", "velocity"}));
  const CliRun r = run_cli("metrics '" + csv.string() + "' --u-max 12");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* text : {"rise time (10-90 %)", "settling time (2 %)", " s\n", "rad*s", "rad^2*s", "rad*s^2",
                           "12 V", "% of samples"})
    EXPECT_NE(r.out.find(text), std::string::npos) << "missing '" << text << "' in\n" << r.out;
}

TEST(CliMetrics, BadCsvExitsWithDataErrorAndTheReadersMessage) {
  const fs::path bad = write_file("bad.csv", "time,reference,output\n0,1,0\n0.1,1,abc\n0.2,1,0.5\n");
  const CliRun r = run_cli("metrics '" + bad.string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(bad.string() + ":3:3:"), std::string::npos) << r.err;  // FILE:LINE:COLUMN
  EXPECT_NE(r.err.find("abc"), std::string::npos) << r.err;

  const CliRun missing = run_cli("metrics '" + (scratch_dir() / "does_not_exist.csv").string() + "'");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("does_not_exist.csv"), std::string::npos) << missing.err;

  const CliRun no_column = run_cli("metrics '" + bad.string() + "' --input u");
  EXPECT_EQ(no_column.exit_code, 1);
  EXPECT_NE(no_column.err.find("'u'"), std::string::npos) << no_column.err;
}

TEST(CliMetrics, BadOptionsAreUsageErrors) {
  const fs::path path = write_file("ok.csv", "time,reference,output\n0,1,0\n0.1,1,0.5\n0.2,1,0.9\n0.3,1,1\n");
  EXPECT_EQ(run_cli("metrics '" + path.string() + "'").exit_code, 0);
  EXPECT_EQ(run_cli("metrics '" + path.string() + "' --u-max -1").exit_code, 2);
  EXPECT_EQ(run_cli("metrics '" + path.string() + "' --settling-band 2").exit_code, 2);
  EXPECT_EQ(run_cli("metrics").exit_code, 2);
}

TEST(CliMetrics, DesignSimulateMetricsPipelineMatchesTheLibrary) {
  // The lab's PD (ζ 0.6, ωn 15) on the lab motor with friction, 12 V limit and encoder quantization.
  const std::string model = std::string(MOTORTUNE_SOURCE_DIR) + "/datasets/lab_plant.model.json";
  if (!fs::exists(model)) GTEST_SKIP() << "lab plant model not found: " << model;
  const fs::path gains = scratch_dir() / "pd.gains.json";
  const fs::path log = scratch_dir() / "pd.csv";
  ASSERT_EQ(run_cli("design pd --zeta 0.6 --wn 15 --u-max 12 -o '" + gains.string() + "'").exit_code, 0);
  const CliRun sim = run_cli("simulate --model '" + model + "' --gains '" + gains.string() +
                             "' --step 1 --duration 2 -o '" + log.string() + "'");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const CliRun r = run_cli("metrics '" + log.string() + "' --u-max 12 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);

  const io::ModelDocument plant = io::read_model_file(model);
  const PidGains controller = io::read_gains_file(gains.string()).controller;
  SimulationOptions options;
  options.duration = 2.0;
  const Trajectory run = simulate_closed_loop(plant.plant, controller, make_step(1.0), options);
  StepMetricsOptions metric_options;
  metric_options.u_max = 12.0;
  const StepMetrics m = step_metrics(run.time, run.reference, run.output, run.input, metric_options);
  expect_number(j, "rise_time", m.rise_time);
  expect_number(j, "overshoot_percent", m.overshoot_percent);
  expect_number(j, "steady_state_error", m.steady_state_error);
  expect_number(j, "iae", m.iae);
  expect_number(j, "saturated_fraction", m.saturated_fraction);
  // Lab report: PD leaves a steady-state error (here the motor sticks on the way back from the
  // overshoot), bounded by the stiction band |kp·e| ≤ Vs plus one encoder count of quantization.
  const double bound = plant.plant.static_friction / controller.kp + 1.0 / plant.plant.counts_per_unit;
  const double error = std::fabs(j.at("steady_state_error").get<double>());
  EXPECT_GT(error, 0.0);
  EXPECT_LE(error, bound);
}

}  // namespace
}  // namespace motortune
