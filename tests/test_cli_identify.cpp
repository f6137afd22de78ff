// Tests of `motortune identify` as a user runs it (the executable at MOTORTUNE_CLI): a good log gives
// a model file with the documented keys; every bad input gives a message naming file/line/column, a
// non-zero exit code and no model file.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "motortune/io/csv.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/simulation.hpp"

namespace motortune {
namespace {

namespace fs = std::filesystem;

constexpr int kExitDataError = 1;  // cli_common.hpp
constexpr int kExitUsage = 2;

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

class CliIdentify : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("motortune_cli_identify_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  std::string write(const std::string& name, const std::string& content) const {
    std::ofstream(path(name), std::ios::binary) << content;
    return path(name);
  }

  static std::string slurp(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  CliRun run(const std::string& args) const {
    const std::string out = path("stdout.txt"), err = path("stderr.txt");
    const std::string command = std::string("\"") + MOTORTUNE_CLI + "\" identify " + args + " > \"" + out +
                                "\" 2> \"" + err + "\"";
    const int status = std::system(command.c_str());
    CliRun r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }

  // A good log: lab plant, open-loop staircase of both polarities, 3 s at 1 kHz, noise + encoder.
  std::string good_log(const std::string& name = "log.csv", std::uint64_t seed = 1) const {
    PlantModel truth;
    truth.coulomb = truth.static_friction = 0.4;
    truth.offset = 0.1;
    SimulationOptions options;
    options.duration = 3.0;
    options.measurement.noise_stddev = 1e-3;
    options.measurement.counts_per_unit = 8192.0 / (2.0 * 3.14159265358979323846);
    options.measurement.seed = seed;
    const Trajectory tr = simulate_open_loop(
        truth, make_staircase({2.0, -2.0, 4.0, -4.0, 6.0, -3.0}, 0.5), 0.001, options);
    return write(name, io::format_csv({"time", "input", "output"}, {&tr.time, &tr.input, &tr.output}));
  }

  // Runs a bad input and checks: exit code, message fragment, no model file.
  void expect_refused(const std::string& args, int exit_code, const std::string& fragment) const {
    const std::string model = path("model.json");
    const CliRun r = run(args + " -o \"" + model + "\"");
    EXPECT_EQ(r.exit_code, exit_code) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << "expected '" << fragment << "' in: " << r.err;
    EXPECT_FALSE(fs::exists(model)) << "a model file was written for: " << args;
  }

  fs::path dir_;
};

// Rows of a small valid CSV body (time,input,output) with a moving output.
std::string rows(int n, int first = 0) {
  std::string s;
  for (int i = first; i < first + n; ++i) {
    const double t = 0.001 * i;
    s += std::to_string(t) + "," + (i % 400 < 200 ? "2" : "-2") + "," + std::to_string(0.01 * (i % 400)) + "\n";
  }
  return s;
}

TEST_F(CliIdentify, GoodLogWritesModelWithUncertaintyAndFit) {
  const std::string log = good_log();
  const std::string model = path("model.json"), fit = path("fit.csv");
  const CliRun r = run("\"" + log + "\" -o \"" + model + "\" --fit-data \"" + fit + "\" --validate \"" +
                    good_log("other.csv", 2) + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("K = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" ± "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fit: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("validation: prediction rmse "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("whiteness: Ljung-Box Q "), std::string::npos) << r.out;
  const io::ModelDocument doc = io::read_model_file(model);
  EXPECT_NEAR(doc.plant.K, 4.9, 0.049);       // 1 %, the round-trip tolerance
  EXPECT_NEAR(doc.plant.tau, 0.085, 0.00085);
  for (const char* key : {"K", "tau", "coulomb", "offset"}) {
    EXPECT_TRUE(doc.document["stddev"][key].is_number()) << key;
    // Both σ sources, the reported one the larger, and which it is (issue 12 item 1; the halves of
    // this log agree, so nothing widens it further).
    const nlohmann::json& source = doc.document["stddev_source"][key];
    ASSERT_TRUE(source.is_string()) << key;
    EXPECT_TRUE(source == "empirical" || source == "linearized") << key << " " << source;
    const double reported = doc.document["stddev"][key].get<double>();
    const double linearized = doc.document["stddev_linearized"][key].get<double>();
    const double empirical = doc.document["stddev_empirical"][key].get<double>();
    EXPECT_DOUBLE_EQ(reported, std::max(linearized, empirical)) << key;
    EXPECT_EQ(source == "empirical", empirical > linearized) << key;
  }
  EXPECT_EQ(doc.document["correlation"]["names"].size(), 4u);
  for (const char* key : {"rmse", "nrmse_fit_percent", "samples", "iterations", "termination", "horizon"})
    EXPECT_TRUE(doc.document["fit"].contains(key)) << key;
  // The held-out log is the same plant's: predicted open loop over 1 s to about its noise (1 mrad and
  // the encoder's 0.77 mrad quantum: 1.03 mrad per sample), nothing refitted but the state.
  const nlohmann::json& v = doc.document["validation"];
  EXPECT_GT(v["prediction_nrmse_percent"].get<double>(), 99.0);
  EXPECT_LT(v["prediction_rmse"].get<double>(), 1.5e-3);
  EXPECT_GT(v["fit_nrmse_percent"].get<double>(), 99.0);
  EXPECT_EQ(v["horizon"].get<double>(), 1.0);
  EXPECT_EQ(v["lags"].get<int>(), 20);
  for (const char* key : {"ljung_box_q", "p_value", "outside_fraction", "state_window", "fit_rmse"})
    EXPECT_TRUE(v[key].is_number()) << key;
  EXPECT_TRUE(v["verdict"].is_string());
  // --friction auto, the default: three candidates, the log's Coulomb friction chosen by BIC, and why.
  EXPECT_NE(r.out.find("identified (coulomb friction chosen by validation,"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("friction auto (validation): coulomb predicts"), std::string::npos) << r.out;
  const nlohmann::json& choice = doc.document["model_choice"];
  ASSERT_EQ(choice["candidates"].size(), 3u);
  EXPECT_EQ(choice["chosen"], "coulomb");
  EXPECT_EQ(choice["criterion"], "validation");
  EXPECT_TRUE(choice["reason"].is_string());
  for (const auto& c : choice["candidates"])
    for (const char* key : {"rmse", "bic", "prediction_rmse", "parameters"}) EXPECT_TRUE(c[key].is_number()) << key;
  EXPECT_TRUE(doc.document["warnings"].is_array());
  const std::string csv = slurp(fit);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "experiment,time,measured,simulated,residual");
}

TEST_F(CliIdentify, FrictionAutoByBicWithoutValidationAndExplicitModelsWithoutChoice) {
  const std::string log = good_log();
  const std::string model = path("model.json");
  CliRun r = run("\"" + log + "\" -o \"" + model + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("identified (coulomb friction chosen by BIC,"), std::string::npos) << r.out;
  EXPECT_EQ(io::read_model_file(model).document["model_choice"]["criterion"], "bic");
  r = run("\"" + log + "\" --friction coulomb -o \"" + model + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("identified (coulomb friction, "), std::string::npos) << r.out;
  EXPECT_FALSE(io::read_model_file(model).document.contains("model_choice"));
}

TEST_F(CliIdentify, ColumnsByIndexScalesAndSegments) {
  // Two runs in one file told apart by a label column; output in degrees, input in % of 10 V.
  PlantModel truth;
  truth.coulomb = truth.static_friction = 0.4;
  truth.offset = 0.1;
  std::string csv = "# two runs\nrun;t;u_percent;angle_deg\n";
  for (int run_index = 0; run_index < 2; ++run_index) {
    SimulationOptions options;
    options.duration = 2.0;
    options.measurement.seed = 10 + static_cast<std::uint64_t>(run_index);
    options.measurement.noise_stddev = 1e-3;
    const Trajectory tr = simulate_open_loop(
        truth, make_staircase({3.0, -3.0, 5.0, -5.0}, 0.5), 0.001, options);
    for (std::size_t k = 0; k < tr.size(); ++k) {
      char line[160];
      std::snprintf(line, sizeof line, "r%d;%.17g;%.17g;%.17g\n", run_index, tr.time[k], tr.input[k] * 10.0,
                    tr.output[k] * 180.0 / 3.14159265358979323846);
      csv += line;
    }
  }
  const std::string log = write("runs.csv", csv);
  const std::string model = path("model.json");
  const CliRun r = run("\"" + log + "\" --segment run --time 2 --input u_percent --output 4 --input-scale 1/10 "
                    "--output-scale 0.017453292519943295 -o \"" + model + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::ModelDocument doc = io::read_model_file(model);
  EXPECT_NEAR(doc.plant.K, 4.9, 0.049);
  EXPECT_EQ(doc.document["identification"]["sources"].size(), 2u);
}

TEST_F(CliIdentify, CurrentInputUnitIsRecordedWithTheParametersUnits) {
  // The lab plant behind a current-controlled drive (issue #13 item 5): the logged command is the current,
  // 0.5 A per lab volt, so K = 4.9/0.5 = 9.8 rad/(A*s) and the Coulomb friction 0.4 V reads 0.2 A.
  PlantModel truth;
  truth.coulomb = truth.static_friction = 0.4;
  SimulationOptions options;
  options.duration = 3.0;
  options.measurement.noise_stddev = 1e-3;
  options.measurement.seed = 3;
  const Trajectory tr = simulate_open_loop(truth, make_staircase({2.0, -2.0, 4.0, -4.0, 6.0, -3.0}, 0.5), 0.001, options);
  std::vector<double> amps = tr.input;
  for (double& i : amps) i *= 0.5;
  const std::string log = write("current.csv", io::format_csv({"time", "iq", "output"}, {&tr.time, &amps, &tr.output}));
  const std::string model = path("model.json");
  const CliRun r = run("\"" + log + "\" --input iq --input-unit A -o \"" + model + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::ModelDocument doc = io::read_model_file(model);
  EXPECT_EQ(doc.units.input, "A");
  EXPECT_NEAR(doc.plant.K, 9.8, 0.098);  // 1 %, as the voltage log's round trip
  EXPECT_NEAR(doc.plant.coulomb, 0.2, 0.01);
  EXPECT_EQ(doc.document["parameter_units"]["K"], "rad/(A*s)");
  EXPECT_EQ(doc.document["parameter_units"]["coulomb"], "A");
}

TEST_F(CliIdentify, SampleTimeReplacesTheTimeColumn) {
  std::string csv = "u,y\n";
  PlantModel truth;
  SimulationOptions options;
  options.duration = 2.0;
  const Trajectory tr = simulate_open_loop(truth, make_staircase({3.0, -3.0, 5.0, -5.0}, 0.5), 0.002, options);
  for (std::size_t k = 0; k < tr.size(); ++k) csv += std::to_string(tr.input[k]) + "," + std::to_string(tr.output[k]) + "\n";
  const std::string model = path("model.json");
  const CliRun r = run("\"" + write("nt.csv", csv) + "\" --sample-time 0.002 --input u --output y --friction none -o \"" +
                    model + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(io::read_model_file(model).plant.K, 4.9, 0.049);
}

// ----- the bad-input matrix of issue 3 -----------------------------------------------------------------

TEST_F(CliIdentify, MissingFile) { expect_refused("\"" + path("nope.csv") + "\"", kExitDataError, "nope.csv"); }

TEST_F(CliIdentify, EmptyFile) {
  expect_refused("\"" + write("empty.csv", "") + "\"", kExitDataError, "empty.csv: file is empty");
}

TEST_F(CliIdentify, HeaderOnly) {
  expect_refused("\"" + write("header.csv", "time,input,output\n") + "\"", kExitDataError, "header.csv: no data rows");
}

TEST_F(CliIdentify, UnknownColumn) {
  expect_refused("\"" + write("cols.csv", "time,input,output\n" + rows(50)) + "\" --output angle", kExitDataError,
                 "unknown column 'angle'");
}

TEST_F(CliIdentify, NonNumericCellNamesLineAndColumn) {
  expect_refused("\"" + write("text.csv", "time,input,output\n" + rows(30) + "0.5,abc,1\n" + rows(30, 31)) + "\"",
                 kExitDataError, "text.csv:32:2:");
}

TEST_F(CliIdentify, NanAndInfAreRefused) {
  expect_refused("\"" + write("nan.csv", "time,input,output\n" + rows(30) + "0.5,1,nan\n" + rows(30, 31)) + "\"",
                 kExitDataError, "nan.csv:32:3:");
  expect_refused("\"" + write("inf.csv", "time,input,output\n" + rows(30) + "0.5,inf,1\n" + rows(30, 31)) + "\"",
                 kExitDataError, "inf.csv:32:2:");
}

TEST_F(CliIdentify, ShortRow) {
  expect_refused("\"" + write("short.csv", "time,input,output\n" + rows(30) + "0.5,1\n" + rows(30, 31)) + "\"",
                 kExitDataError, "short.csv:32");
}

TEST_F(CliIdentify, TimeNotStrictlyIncreasing) {
  expect_refused("\"" + write("time.csv", "time,input,output\n" + rows(30) + rows(30, 29)) + "\"", kExitDataError,
                 "time.csv:32:1: time");
}

TEST_F(CliIdentify, TooFewSamples) {
  expect_refused("\"" + write("few.csv", "time,input,output\n" + rows(5)) + "\"", kExitDataError,
                 "few.csv: too few samples (5)");
}

TEST_F(CliIdentify, OutputThatNeverMoves) {
  std::string csv = "time,input,output\n";
  for (int i = 0; i < 100; ++i) csv += std::to_string(0.001 * i) + "," + (i < 50 ? "1" : "-1") + ",0.5\n";
  expect_refused("\"" + write("still.csv", csv) + "\"", kExitDataError, "still.csv: the output (column 3) never changes");
}

TEST_F(CliIdentify, InputThatNeverChangesNamesWhatItCannotSeparate) {
  std::string csv = "time,input,output\n";
  for (int i = 0; i < 100; ++i) csv += std::to_string(0.001 * i) + ",3," + std::to_string(0.01 * i) + "\n";
  expect_refused("\"" + write("const.csv", csv) + "\"", kExitDataError,
                 "K cannot be separated from the friction and the offset");
  const CliRun r = run("\"" + path("const.csv") + "\"");
  EXPECT_NE(r.err.find("steps of both polarities and several amplitudes"), std::string::npos) << r.err;
}

TEST_F(CliIdentify, UsageErrorsExitWithTwo) {
  const std::string log = good_log();
  expect_refused("\"" + log + "\" --friction viscous", kExitUsage, "--friction");
  expect_refused("\"" + log + "\" --output-kind angle", kExitUsage, "--output-kind");
  expect_refused("\"" + log + "\" --input-scale abc", kExitUsage, "--input-scale");
  expect_refused("\"" + log + "\" --sample-time -1", kExitUsage, "--sample-time");
  expect_refused("", kExitUsage, "files");
}

TEST_F(CliIdentify, AFailingSecondFileWritesNothing) {
  expect_refused("\"" + good_log() + "\" \"" + path("missing2.csv") + "\"", kExitDataError, "missing2.csv");
}

}  // namespace
}  // namespace motortune

namespace motortune {
namespace {

// A header name made of digits is that column, as the reader resolves it, not the column with that
// index (found while writing the CSV fuzz target: the message named column 2 for the time column 1).
TEST_F(CliIdentify, DigitHeaderNameNamesItsOwnColumnInMessages) {
  const std::string csv = "2,input,output\n" + rows(30) + rows(30, 29);
  expect_refused("\"" + write("digits.csv", csv) + "\" --time 2", kExitDataError, "digits.csv:32:1: time");
}

// Issue 15: the fit window and the fixed parameters are recorded in model.json, and the report shades
// the window and marks the given parameters.
TEST_F(CliIdentify, WindowAndFixedParametersAreRecordedAndTheReportShowsThem) {
  const std::string log = good_log();
  const std::string model = path("model.json");
  const CliRun r = run("\"" + log + "\" --window 0.5,2.5 --delay 0 --u-max 12 -o \"" + model + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::ModelDocument doc = io::read_model_file(model);
  EXPECT_EQ(doc.document["fit_window"], nlohmann::json({{"start", 0.5}, {"end", 2.5}}));
  EXPECT_EQ(doc.fit_window_start, 0.5);
  EXPECT_EQ(doc.fit_window_end, 2.5);
  EXPECT_EQ(doc.given, (std::vector<std::string>{"u_max", "delay"}));
  EXPECT_EQ(doc.document["sampling"]["rows"].get<std::size_t>(), 2001u);  // 0.5..2.5 s at 1 kHz
  // The whole log, nothing fixed: no window, nothing given.
  const std::string whole = path("whole.json");
  ASSERT_EQ(run("\"" + log + "\" -o \"" + whole + "\"").exit_code, 0);
  const io::ModelDocument plain = io::read_model_file(whole);
  EXPECT_TRUE(plain.document["fit_window"].is_null());
  EXPECT_TRUE(plain.given.empty());

  const std::string html = path("report.html"), out = path("report.txt");
  const std::string gains = std::string(MOTORTUNE_SOURCE_DIR) + "/datasets/gains/pd_z06_wn15.json";
  const std::string command = std::string("\"") + MOTORTUNE_CLI + "\" report \"" + log + "\" --model \"" + model +
                              "\" --gains \"" + gains + "\" -o \"" + html + "\" > \"" + out + "\" 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << slurp(out);
  const std::string page = slurp(html);
  std::size_t shaded = 0;
  for (std::size_t at = page.find("class=\"xband\""); at != std::string::npos; at = page.find("class=\"xband\"", at + 1)) ++shaded;
  EXPECT_EQ(shaded, 2u) << "the measured-vs-model and the residual plot";
  EXPECT_NE(page.find("Fit window: 0.5 s to 2.5 s"), std::string::npos);
  EXPECT_NE(page.find("<td>input delay</td><td>0</td><td><b>given</b></td><td>—</td>"), std::string::npos);
  EXPECT_NE(page.find("<td>u_max (saturation)</td><td>12</td><td><b>given</b></td><td>—</td>"), std::string::npos);
  EXPECT_NE(page.find("<td>rows fitted (inside the fit window)</td><td>2001</td>"), std::string::npos);
  EXPECT_NE(page.find("<g class=\"bars\""), std::string::npos);
}

}  // namespace
}  // namespace motortune
