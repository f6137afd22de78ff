#include "motortune/presets.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "motortune/tune.hpp"
#include "support/cli_run.hpp"

namespace motortune {
namespace {

TEST(Presets, EveryTargetHasItsPresetUnderItsName) {
  const Target targets[] = {Target::kWpilib, Target::kCtrePhoenix6, Target::kRevSparkMax, Target::kOdrive,
                            Target::kSimpleFoc, Target::kMoteus, Target::kRos2, Target::kArduino};
  for (const Target t : targets) {
    const TargetPreset& preset = target_preset(t);
    EXPECT_EQ(preset.target, t);
    ASSERT_NE(find_target(preset.name), nullptr) << preset.name;
    EXPECT_EQ(find_target(preset.name)->target, t);
    EXPECT_NE(target_names().find(preset.name), std::string::npos);
    EXPECT_GT(preset.sample_time, 0.0);
    EXPECT_GT(std::string(preset.unrepresented).size(), 10u) << preset.name;  // says what it does not model
  }
  EXPECT_EQ(find_target("vesc"), nullptr);
  EXPECT_EQ(find_target(""), nullptr);
}

TEST(Presets, SysIdFiguresForTheFrcTargets) {
  // SysId's FeedbackControllerPreset (gain-targets.md): WPILib {20 ms, 0}, CTRE v6 {1 ms, 1 ms},
  // REV NEO built-in {1 ms, 112 ms velocity}; REV's output factor 1/12.
  EXPECT_DOUBLE_EQ(target_preset(Target::kWpilib).sample_time, 0.020);
  EXPECT_DOUBLE_EQ(target_preset(Target::kWpilib).measurement_delay, 0.0);
  EXPECT_DOUBLE_EQ(target_preset(Target::kCtrePhoenix6).sample_time, 0.001);
  EXPECT_DOUBLE_EQ(target_preset(Target::kCtrePhoenix6).measurement_delay, 0.001);
  EXPECT_DOUBLE_EQ(target_preset(Target::kRevSparkMax).sample_time, 0.001);
  EXPECT_DOUBLE_EQ(target_preset(Target::kRevSparkMax).velocity_measurement_delay, 0.112);
  EXPECT_DOUBLE_EQ(target_preset(Target::kRevSparkMax).measurement_delay, 0.0);  // position: none documented
  EXPECT_DOUBLE_EQ(target_preset(Target::kRevSparkMax).output_per_volt, 1.0 / 12.0);
}

TEST(Presets, ApplyTargetSetsTheControllerFieldsOnly) {
  TuneSpec base;
  base.max_overshoot = 2.0;
  const TuneSpec wpilib = apply_target(target_preset(Target::kWpilib), base);
  EXPECT_DOUBLE_EQ(wpilib.sample_time, 0.020);
  EXPECT_FALSE(wpilib.tune_filter);  // WPILib's PIDController has no filter: no Tf tuned
  EXPECT_DOUBLE_EQ(wpilib.Tf, 0.0);
  EXPECT_EQ(wpilib.anti_windup, AntiWindup::kNone);
  EXPECT_DOUBLE_EQ(wpilib.max_overshoot, 2.0);  // the requirements stay the user's
  const TuneSpec rev = apply_target(target_preset(Target::kRevSparkMax), base);
  EXPECT_EQ(rev.derivative_on, DerivativeOn::kError);
  const TuneSpec arduino = apply_target(target_preset(Target::kArduino), base);
  EXPECT_EQ(arduino.derivative_on, DerivativeOn::kMeasurement);  // PID_v1 differentiates the input
  const TuneSpec foc = apply_target(target_preset(Target::kSimpleFoc), base);
  EXPECT_TRUE(foc.tune_filter);  // LPF_velocity.Tf is tuned
  // The controller the tuner builds carries the derivative form.
  PlantModel plant;
  plant.u_max = 12.0;
  EXPECT_EQ(make_controller(rev, plant, 1, 0, 0.1, 0).derivative_on, DerivativeOn::kError);
}

TEST(Presets, TargetPlantAddsTheMeasurementDelay) {
  PlantModel plant;
  plant.delay = 0.002;
  EXPECT_DOUBLE_EQ(target_plant(target_preset(Target::kCtrePhoenix6), plant).delay, 0.003);
  EXPECT_DOUBLE_EQ(target_plant(target_preset(Target::kWpilib), plant).delay, 0.002);
}

struct PresetsCli : ::testing::Test {
  std::filesystem::path dir = testing::scratch_dir("presets");
  std::string path(const std::string& name) const { return (dir / name).string(); }
  const std::string model = std::string(MOTORTUNE_SOURCE_DIR) + "/datasets/lab_plant.model.json";
  nlohmann::json tune(const std::string& flags) const {
    const auto r = testing::run_cli("tune '" + model + "' --max-evaluations 60 -q -o '" + path("g.json") + "' " + flags);
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.err;
    return nlohmann::json::parse(testing::slurp(path("g.json")));
  }
};

TEST_F(PresetsCli, TargetSetsTheControllerAndFlagsOverrideIt) {
  const nlohmann::json wpilib = tune("--target wpilib");
  EXPECT_DOUBLE_EQ(wpilib["controller"]["Ts"].get<double>(), 0.02);
  EXPECT_DOUBLE_EQ(wpilib["controller"]["Tf"].get<double>(), 0.0);
  EXPECT_EQ(wpilib["controller"]["anti_windup"], "none");
  const nlohmann::json faster = tune("--target wpilib --sample-time 0.01 --anti-windup clamping --tf 0.003");
  EXPECT_DOUBLE_EQ(faster["controller"]["Ts"].get<double>(), 0.01);
  EXPECT_EQ(faster["controller"]["anti_windup"], "clamping");
  EXPECT_DOUBLE_EQ(faster["controller"]["Tf"].get<double>(), 0.003);
  const nlohmann::json rev = tune("--target rev-sparkmax");
  EXPECT_EQ(rev["controller"]["derivative_on"], "error");
  const auto ctre = testing::run_cli("tune '" + model + "' --max-evaluations 40 -o '" + path("c.json") +
                                     "' --target ctre-phoenix6");
  EXPECT_NE(ctre.err.find("measurement delay of 0.001 s"), std::string::npos) << ctre.err;
  const auto bad = testing::run_cli("tune '" + model + "' --target vesc");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--target must be one of wpilib"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace motortune
