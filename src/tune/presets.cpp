#include "motortune/presets.hpp"

#include <cassert>
#include <iterator>

namespace motortune {
namespace {

// One row per target; see presets.hpp for the sources of each figure.
const TargetPreset kPresets[] = {
    {Target::kWpilib, "wpilib", 0.020, 0.0, 0.0, false, DerivativeOn::kMeasurement, AntiWindup::kNone, 1.0, "V",
     "sum(e*T) times ki, bounded by setIntegratorRange (set to +-u_max by the export)",
     "WPILib's PIDController has no derivative filter; it differentiates the error, but setSetpoint "
     "recomputes the error with the previous measurement, so a set-point change does not kick the D term "
     "(derivative on measurement in effect); its integrator is bounded, not held, under saturation"},
    {Target::kCtrePhoenix6, "ctre-phoenix6", 0.001, 0.001, 0.001, false, DerivativeOn::kMeasurement,
     AntiWindup::kNone, 1.0, "V",
     "integral of the error in rotations*s, no documented anti-windup",
     "the Talon FX's own velocity filtering is not modelled; a position request with target velocity 0 "
     "takes the velocity as the error derivative (derivative on measurement)"},
    {Target::kRevSparkMax, "rev-sparkmax", 0.001, 0.0, 0.112, false, DerivativeOn::kError, AntiWindup::kNone,
     1.0 / 12.0, "duty",
     "iAccum += e every 1 ms (kI per ms), iZone and iMaxAccum 0 (off)",
     "the 112 ms NEO (81.5 ms other encoders) delay is the velocity estimate's; the position loop gets no "
     "documented delay and none is added; dFilter is left 0"},
    {Target::kOdrive, "odrive", 0.000125, 0.0, 0.0, false, DerivativeOn::kMeasurement, AntiWindup::kClamping, 1.0,
     "V (gimbal mode) for a voltage model, N*m or A for a torque or current model",
     "velocity integrator vel_integrator_gain*dt*v_err, decaying while the torque is limited",
     "ODrive's position loop is P only: a PID with set-point weight 1 maps onto its cascade with the same "
     "feedback and b = Kv*Kp/kp < 1 on the reference; the velocity estimate is a PLL (encoder bandwidth), "
     "tuned unfiltered"},
    {Target::kSimpleFoc, "simplefoc", 0.001, 0.0, 0.0, true, DerivativeOn::kMeasurement, AntiWindup::kNone, 1.0,
     "V (Uq) for a voltage model, A (foc_current) for a current or torque model",
     "Tustin I*Ts/2*(e + e_prev), clamped to +-limit",
     "SimpleFOC integrates by Tustin's rule (motortune backward Euler) and clamps the integral at the "
     "velocity limit instead of holding it"},
    {Target::kMoteus, "moteus", 0.0001, 0.0, 0.0, false, DerivativeOn::kMeasurement, AntiWindup::kNone, 1.0,
     "N*m",
     "ki*integral of the error, clamped to ilimit",
     "moteus commands torque: a torque model's gains are its own, a current model's convert with the torque "
     "constant (--torque-constant), a voltage model's with the torque constant and the winding resistance "
     "(--torque-constant, --resistance)"},
    {Target::kRos2, "ros2", 0.010, 0.0, 0.0, false, DerivativeOn::kError, AntiWindup::kClamping, 1.0, "V",
     "i_term += i*e*dt, conditional integration",
     "control_toolbox has no derivative filter and differentiates the error"},
    {Target::kArduino, "arduino", 0.010, 0.0, 0.0, false, DerivativeOn::kMeasurement, AntiWindup::kNone,
     255.0 / 12.0, "PWM counts (255 = 12 V)",
     "outputSum += Ki*Ts*e, clamped to the output limits",
     "PID_v1 has no derivative filter; its integral is clamped to the output limits, not held"},
};

}  // namespace

const TargetPreset* find_target(const std::string& name) {
  for (const TargetPreset& preset : kPresets)
    if (name == preset.name) return &preset;
  return nullptr;
}

const TargetPreset& target_preset(Target target) {
  for (const TargetPreset& preset : kPresets)
    if (preset.target == target) return preset;
  assert(false && "every Target has a preset");
  return kPresets[0];
}

std::string target_names() {
  std::string names;
  for (const TargetPreset& preset : kPresets) names += (names.empty() ? "" : ", ") + std::string(preset.name);
  return names;
}

TuneSpec apply_target(const TargetPreset& preset, TuneSpec spec) {
  spec.sample_time = preset.sample_time;
  spec.tune_filter = preset.filter;
  spec.Tf = 0.0;
  spec.anti_windup = preset.anti_windup;
  spec.derivative_on = preset.derivative_on;
  return spec;
}

PlantModel target_plant(const TargetPreset& preset, PlantModel plant) {
  plant.delay += preset.measurement_delay;
  return plant;
}

}  // namespace motortune
