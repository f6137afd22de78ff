// Tests of the legacy SysId JSON reader (io/sysid_json): the tests become runs, a drivetrain side is
// chosen, bad files are refused naming the JSON pointer; and the shared FRC dataset's JSON fits as its
// CSV flattening does (issue 15: K, τ and Coulomb within 3 %).
#include "motortune/io/sysid_json.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "motortune/error.hpp"
#include "support/cli_run.hpp"

namespace motortune::io {
namespace {

namespace fs = std::filesystem;
const std::string kDatasets = MOTORTUNE_SHARED_DATASETS;
constexpr double kSameDataTolerance = 0.03;  // issue 15's acceptance: the same data read two ways

std::string error_of(const std::string& text) {
  try {
    (void)parse_sysid_json(text, "sysid.json");
  } catch (const DataError& e) {
    return e.what();
  }
  return "";
}

TEST(SysIdJson, TestsBecomeRunsInSysIdOrder) {
  const std::string text = R"({"sysid": true, "test": "Simple", "units": "Rotations", "unitsPerRotation": 1.0,
    "fast-backward": [[5, -7, 2, -1], [5.01, -7, 1.9, -9]],
    "slow-forward": [[0, 0.1, 0, 0], [0.005, 0.2, 0.01, 0.5], [0.01, 0.3, 0.02, 1.5]],
    "unrelated": 3})";
  const SysIdData data = parse_sysid_json(text, "s.json");
  EXPECT_EQ(data.mechanism, "Simple");
  EXPECT_EQ(data.units, "Rotations");
  EXPECT_EQ(data.units_per_rotation, 1.0);
  ASSERT_EQ(data.runs.size(), 2u);
  EXPECT_EQ(data.runs[0].test, "slow-forward");
  EXPECT_EQ(data.runs[1].test, "fast-backward");
  EXPECT_EQ(data.runs[0].time, (std::vector<double>{0.0, 0.005, 0.01}));
  EXPECT_EQ(data.runs[0].voltage, (std::vector<double>{0.1, 0.2, 0.3}));
  EXPECT_EQ(data.runs[0].position, (std::vector<double>{0.0, 0.01, 0.02}));
  EXPECT_EQ(data.runs[1].velocity, (std::vector<double>{-1.0, -9.0}));
  EXPECT_TRUE(looks_like_sysid_json(text));
  EXPECT_FALSE(looks_like_sysid_json("time,input,output\n"));
  EXPECT_FALSE(looks_like_sysid_json(R"({"format": "motortune.model/1"})"));
}

TEST(SysIdJson, ReadsTheChosenSideOfADrivetrain) {
  const std::string text = R"({"sysid": true, "test": "Drivetrain",
    "slow-forward": [[0, 1, 2, 10, 20, 100, 200, 0, 0], [1, 3, 4, 30, 40, 300, 400, 0, 0]]})";
  const SysIdData left = parse_sysid_json(text, "d.json", "left");
  const SysIdData right = parse_sysid_json(text, "d.json", "right");
  EXPECT_EQ(left.runs[0].voltage, (std::vector<double>{1.0, 3.0}));
  EXPECT_EQ(left.runs[0].position, (std::vector<double>{10.0, 30.0}));
  EXPECT_EQ(right.runs[0].voltage, (std::vector<double>{2.0, 4.0}));
  EXPECT_EQ(right.runs[0].velocity, (std::vector<double>{200.0, 400.0}));
  EXPECT_THROW(parse_sysid_json(text, "d.json", "middle"), InvalidArgument);
}

TEST(SysIdJson, RefusesBadFilesNamingTheJsonPointer) {
  EXPECT_EQ(error_of(R"({"sysid": true, "slow-forward": [[0, 1, 2]]})"),
            "sysid.json: /slow-forward/0: a row must be an array of 4 numbers (t, V, position, velocity), found 3");
  EXPECT_EQ(error_of(R"({"sysid": true, "slow-forward": [[0, 1, null, 0]]})"),
            "sysid.json: /slow-forward/0/2: must be a finite number, found null");
  EXPECT_EQ(error_of(R"({"sysid": true, "fast-forward": {"t": 1}})"),
            "sysid.json: /fast-forward: must be an array of rows [t, V, position, velocity]");
  EXPECT_NE(error_of(R"({"sysid": true, "slow-forward": [[1, 0, 0, 0], [1, 0, 0, 0]]})")
                .find("/slow-forward/1/0: time 1.000000 is not after the previous row's 1.000000"),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"sysid": true, "slow-forward": []})"),
            "sysid.json: no SysId test data: none of slow-forward, slow-backward, fast-forward, fast-backward holds a row");
  EXPECT_EQ(error_of("[1, 2]"), "sysid.json: a SysId JSON must be an object at the top level");
  EXPECT_NE(error_of(R"({"sysid": true, "slow-forward": [[0, 1e999, 0, 0]]})").find("sysid.json:1:"),
            std::string::npos);
}

double plant_value(const fs::path& model, const char* key) {
  return nlohmann::json::parse(testing::slurp(model))["plant"][key].get<double>();
}

TEST(SysIdJsonDatasets, FrcSysIdJsonFitsAsItsCsvDoes) {
  const std::string json = kDatasets + "/frc-sysidopt-simple/sysid_data.json";
  const std::string csv = kDatasets + "/frc-sysidopt-simple/sysid_data.csv";
  if (!fs::exists(json) || !fs::exists(csv))
    GTEST_SKIP() << "shared dataset frc-sysidopt-simple absent (" << json << ")";
  const SysIdData data = read_sysid_json(json);
  ASSERT_EQ(data.runs.size(), 4u);
  EXPECT_EQ(data.runs[0].time.size(), 4211u);  // SOURCE.txt: 4211/3027/1287/1167 samples
  EXPECT_EQ(data.runs[1].time.size(), 3027u);
  EXPECT_EQ(data.runs[2].time.size(), 1287u);
  EXPECT_EQ(data.runs[3].time.size(), 1167u);
  const fs::path dir = testing::scratch_dir("sysid_json");
  const testing::CliRun from_json = testing::run_cli("identify '" + json + "' -o '" + (dir / "json.json").string() + "'");
  ASSERT_EQ(from_json.exit_code, 0) << from_json.err;
  const testing::CliRun from_csv =
      testing::run_cli("identify '" + csv + "' --segment test --time t_s --input voltage_V --output position_rad -o '" +
                       (dir / "csv.json").string() + "'");
  ASSERT_EQ(from_csv.exit_code, 0) << from_csv.err;
  for (const char* key : {"K", "tau", "coulomb"}) {
    const double a = plant_value(dir / "json.json", key), b = plant_value(dir / "csv.json", key);
    std::printf("  FRC SysId %s: JSON %.6g, CSV %.6g (%+.3f %%)\n", key, a, b, 100.0 * (a / b - 1.0));
    EXPECT_NEAR(a, b, kSameDataTolerance * b) << key;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace motortune::io
