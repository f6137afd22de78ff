// `motortune simulate`: the executable's closed- and open-loop runs, its CSV, and its errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "motortune/io/csv.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/simulation.hpp"
#include "support/cli_run.hpp"

namespace motortune {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;

const std::string kLabPlant = std::string(MOTORTUNE_SOURCE_DIR) + "/datasets/lab_plant.model.json";

struct SimulateCli : ::testing::Test {
  fs::path dir = testing::scratch_dir("cli_simulate");
  std::string gains_file() {
    PidGains g;
    g.kp = 3.903;  // lab report PD ζ 0.6, ωn 15
    g.kd = 0.108;
    g.Ts = 0.001;
    g.u_max = 12.0;
    const fs::path p = dir / "gains.json";
    testing::write_text(p, io::dump_json(io::gains_to_json(g)));
    return p.string();
  }
};

TEST_F(SimulateCli, OpenLoopNeedsASampleTime) {
  const fs::path out = dir / "open.csv";
  const auto r = run_cli("simulate --model '" + kLabPlant + "' --input 'step:amplitude=1' -o '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--sample-time"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(SimulateCli, OpenLoopStaircaseWritesEverySample) {
  const fs::path out = dir / "stairs.csv";
  const auto r = run_cli("simulate --model '" + kLabPlant +
                         "' --sample-time 0.002 --duration 1 --input 'staircase:levels=1/-1,hold=0.5' -o '" +
                         out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::CsvData csv = io::read_csv(out.string(), {{"time", "input"}, ""});
  EXPECT_EQ(csv.rows(), 501u);
  EXPECT_EQ(csv.numeric[1].front(), 1.0);
  EXPECT_EQ(csv.numeric[1].back(), -1.0);
}

TEST_F(SimulateCli, MissingModelIsADataErrorAndWritesNothing) {
  const fs::path out = dir / "none.csv";
  const auto r = run_cli("simulate --model '" + (dir / "nope.json").string() + "' --gains '" + gains_file() +
                         "' -o '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("nope.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(SimulateCli, BadOptionValuesAreUsageErrors) {
  const fs::path out = dir / "none.csv";
  const std::string base = "simulate --model '" + kLabPlant + "' --gains '" + gains_file() + "' -o '" + out.string() + "' ";
  EXPECT_EQ(run_cli(base + "--duration -1").exit_code, 2);
  EXPECT_EQ(run_cli(base + "--duration abc").exit_code, 2);
  EXPECT_EQ(run_cli(base + "--disturbance 1").exit_code, 2);
  EXPECT_EQ(run_cli(base + "--noise -0.1").exit_code, 2);
  EXPECT_EQ(run_cli(base + "--reference 'ramp:x=1'").exit_code, 2);
  EXPECT_EQ(run_cli(base + "--frobnicate").exit_code, 2);
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(SimulateCli, UnwritableOutputIsADataError) {
  const auto r = run_cli("simulate --model '" + kLabPlant + "' --gains '" + gains_file() + "' -o '" +
                         (dir / "no_such_dir" / "x.csv").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("x.csv"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace motortune
