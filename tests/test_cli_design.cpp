// `motortune design`: runs the built executable and checks its output against the library.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "motortune/design.hpp"
#include "motortune/io/json_files.hpp"
#include "support/cli_run.hpp"

namespace motortune {
namespace {

namespace fs = std::filesystem;

constexpr double kLabK = 4.9, kLabTau = 0.085;  // lab report plant
// The JSON carries 17 significant digits, so values round-trip exactly; 1e-12 relative allows for the
// decimal conversion only.
constexpr double kJsonTolerance = 1e-12;

using testing::CliRun;
using testing::run_cli;

fs::path scratch_dir() { return testing::scratch_dir("cli_design"); }

// The scratch folder goes when the test program ends.
const struct ScratchCleanup {
  ~ScratchCleanup() {
    std::error_code ignored;
    fs::remove_all(scratch_dir(), ignored);
  }
} scratch_cleanup;

double relative(double expected) { return kJsonTolerance * std::max(1.0, std::fabs(expected)); }

void expect_margins(const nlohmann::json& j, const LoopMargins& m) {
  const auto check = [&](const char* key, double expected) {
    if (std::isinf(expected)) {
      EXPECT_TRUE(j.at(key).is_null()) << key << ": " << j.at(key);
    } else {
      EXPECT_NEAR(j.at(key).get<double>(), expected, relative(expected)) << key;
    }
  };
  check("gain_margin", m.gain_margin);
  check("gain_margin_db", m.gain_margin_db);
  check("phase_crossover", m.phase_crossover);
  check("phase_margin", m.phase_margin);
  check("crossover", m.crossover);
  check("ms", m.ms);
  check("ms_frequency", m.ms_frequency);
}

TEST(CliDesign, PdJsonMatchesLibraryAndLabReport) {
  const CliRun r = run_cli("design pd --K 4.9 --tau 0.085 --zeta 0.6 --wn 15 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("format"), "motortune.gains/1");
  const nlohmann::json& c = j.at("controller");
  EXPECT_NEAR(c.at("kp").get<double>(), 3.903, 0.0005);  // lab report, printed digits
  EXPECT_NEAR(c.at("kd").get<double>(), 0.108, 0.0005);
  EXPECT_EQ(c.at("ki").get<double>(), 0.0);
  EXPECT_EQ(c.at("Ts").get<double>(), 0.001);
  EXPECT_EQ(c.at("Tf").get<double>(), 0.0);
  EXPECT_TRUE(c.at("u_max").is_null());
  EXPECT_EQ(c.at("anti_windup"), "clamping");
  EXPECT_EQ(c.at("derivative_on"), "measurement");
  EXPECT_EQ(c.at("setpoint_weight").get<double>(), 1.0);

  PlantModel plant;
  plant.K = kLabK;
  plant.tau = kLabTau;
  const LinearAnalysis a = analyze_linear(plant, design_pd(kLabK, kLabTau, 0.6, 15.0));
  const nlohmann::json& analysis = j.at("analysis");
  ASSERT_EQ(analysis.at("poles").size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(analysis.at("poles")[i][0].get<double>(), -9.0, 1e-9);
    EXPECT_NEAR(std::fabs(analysis.at("poles")[i][1].get<double>()), 12.0, 1e-9);
  }
  EXPECT_TRUE(analysis.at("zeros").empty());
  EXPECT_TRUE(analysis.at("stable").get<bool>());
  expect_margins(analysis.at("margins"), a.continuous);
  expect_margins(analysis.at("margins_sampled"), a.sampled);
}

TEST(CliDesign, PidTableShowsGainsPolesAndMargins) {
  const CliRun r = run_cli("design pid --zeta 0.6 --wn 15 --p0 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Lab report: kp 4.215, ki 3.903, kd 0.1255 (the table prints four significant digits).
  for (const char* text : {"kp 4.215", "ki 3.903", "kd 0.1255", "-9 +/- 12j", "-1\n", "-0.9259",
                           "stable: yes", "phase margin", "gain margin", "Ms"})
    EXPECT_NE(r.out.find(text), std::string::npos) << "missing '" << text << "' in\n" << r.out;
}

TEST(CliDesign, StandardFormDefaultsToNoIntegral) {
  const CliRun lab = run_cli("design standard --kp 2.9 --Ti 0.31 --Td 0.08 --json");
  ASSERT_EQ(lab.exit_code, 0) << lab.err;
  const nlohmann::json j = nlohmann::json::parse(lab.out);
  EXPECT_NEAR(j.at("controller").at("ki").get<double>(), 9.355, 0.0005);  // lab report
  EXPECT_NEAR(j.at("controller").at("kd").get<double>(), 0.232, 0.0005);
  const CliRun pd = run_cli("design standard --kp 2 --Td 0.05 --json");
  ASSERT_EQ(pd.exit_code, 0) << pd.err;
  const nlohmann::json k = nlohmann::json::parse(pd.out);
  EXPECT_EQ(k.at("controller").at("ki").get<double>(), 0.0);
  EXPECT_NEAR(k.at("controller").at("kd").get<double>(), 0.1, 1e-15);
}

TEST(CliDesign, CommonOptionsReachTheControllerAndTheSampledMargins) {
  const CliRun r = run_cli("design pd --zeta 0.6 --wn 15 --Ts 0.002 --u-max 12 --Tf 0.001 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("controller").at("Ts").get<double>(), 0.002);
  EXPECT_EQ(j.at("controller").at("u_max").get<double>(), 12.0);
  EXPECT_EQ(j.at("controller").at("Tf").get<double>(), 0.001);
  PidGains g = design_pd(kLabK, kLabTau, 0.6, 15.0);
  g.Ts = 0.002;
  g.u_max = 12.0;
  g.Tf = 0.001;
  const LinearAnalysis a = analyze_linear(PlantModel{}, g);
  expect_margins(j.at("analysis").at("margins_sampled"), a.sampled);
  EXPECT_EQ(j.at("analysis").at("poles").size(), 3u);  // the filter adds a pole
  EXPECT_EQ(j.at("analysis").at("zeros").size(), 1u);  // and its zero −1/Tf
}

TEST(CliDesign, MissingRequiredOptionIsAUsageError) {
  EXPECT_EQ(run_cli("design pd --zeta 0.6").exit_code, 2);
  EXPECT_EQ(run_cli("design pid --zeta 0.6 --wn 15").exit_code, 2);
  EXPECT_EQ(run_cli("design").exit_code, 2);
}

TEST(CliDesign, ModelFileSuppliesThePlant) {
  const fs::path model = scratch_dir() / "model.json";
  std::ofstream(model) << R"({"format": "motortune.model/1", "plant": {"K": 9.8, "tau": 0.17, "delay": 0.002}})";
  const CliRun r = run_cli("design pd --zeta 0.6 --wn 15 --json --model '" + model.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const PidGains expected = design_pd(9.8, 0.17, 0.6, 15.0);
  EXPECT_NEAR(j.at("controller").at("kp").get<double>(), expected.kp, relative(expected.kp));
  // The plant delay makes the continuous gain margin finite.
  EXPECT_FALSE(j.at("analysis").at("margins").at("gain_margin").is_null());
  // An explicit option overrides the file.
  const CliRun overridden = run_cli("design pd --zeta 0.6 --wn 15 --json --K 4.9 --model '" + model.string() + "'");
  ASSERT_EQ(overridden.exit_code, 0) << overridden.err;
  EXPECT_NEAR(nlohmann::json::parse(overridden.out).at("controller").at("kp").get<double>(),
              design_pd(4.9, 0.17, 0.6, 15.0).kp, relative(1.0));
  EXPECT_EQ(run_cli("design pd --zeta 0.6 --wn 15 --model /nonexistent/model.json").exit_code, 1);
}

}  // namespace
}  // namespace motortune
