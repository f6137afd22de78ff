// motortune — target presets: what the tuning assumes about the controller that will run the gains.
//
// A gain tuned for a 1 kHz loop on a clean measurement does not survive a 20 ms loop, a 112 ms-late
// velocity signal, an unfiltered derivative or an integrator that never stops. `--target NAME` sets,
// before the spec file and the flags (each of which overrides it), the TuneSpec fields that describe
// the target's controller, and adds its measurement delay to the plant:
//
//   target          Ts       delay   derivative (filter)              integral                  output
//   wpilib          20 ms    0       on measurement*, none (Tf = 0)   none (I-term range ±u_max) V
//   ctre-phoenix6   1 ms     1 ms    on measurement, none             none                      V
//   rev-sparkmax    1 ms     0 (pos) on error, none (dFilter 0)       none (iZone, iMaxAccum 0) duty = V/12
//   odrive          0.125 ms 0       on measurement, none (PLL)       cascade velocity integr.  V (gimbal mode)
//   simplefoc       1 ms     0       on measurement, LPF Tf tuned     none (I clamped ±limit)   V (Uq)
//   moteus          0.1 ms   0       on measurement, none             none (ilimit)             N·m
//   ros2            10 ms    0       on error, none                   clamping (conditional)    V
//   arduino         10 ms    0       on measurement, none             none (clamped to limits)  PWM = 255·V/12
//
// Sources: SysId's FeedbackControllerPreset (wpilibsuite/allwpilib sysid: WPILib {20 ms, delay 0},
// CTRE Phoenix 6 {1 ms, 1 ms}, REV {1 ms, NEO built-in encoder velocity 112 ms}), the vendors'
// controllers as listed in ../shared/reference/gain-targets.md, and their documented defaults.
// REV's 112 ms (81.5 ms for other encoders) is the delay of the SPARK's *velocity* estimate (its
// moving-average filter); its position signal is the encoder count, for which neither REV nor SysId
// documents a delay, so a position tune adds none (velocity_measurement_delay keeps the figure for a
// velocity loop). ODrive's ≈ 8 kHz and moteus' PWM-rate loops are faster than these plants need;
// the presets tune at 0.125 ms and 0.1 ms (override with --sample-time for yours). Arduino PID_v1's
// default SetSampleTime is 100 ms; the preset assumes SetSampleTime(10), which its export calls.
//
// * WPILib's PIDController differentiates the error, but calculate(y, r) → setSetpoint(r) recomputes
//   the error with the previous measurement, so the derivative sees only the measurement's change.
//
// Forms a TuneSpec cannot represent, stated in `unrepresented`: Tustin integration (SimpleFOC), an
// integrator clamped at a level rather than held (WPILib, SimpleFOC, Arduino: tuned with none, the
// level set to ±u_max in the export so it binds only after the output has), ODrive's PLL velocity
// estimate and integrator decay, REV's dFilter. Thread-safe (constant tables).
#pragma once

#include <string>

#include "motortune/pid.hpp"
#include "motortune/plant.hpp"
#include "motortune/tune.hpp"

namespace motortune {

enum class Target { kWpilib, kCtrePhoenix6, kRevSparkMax, kOdrive, kSimpleFoc, kMoteus, kRos2, kArduino };

/// What one target's controller is, as the tuning models it.
struct TargetPreset {
  Target target = Target::kWpilib;
  const char* name = "";                 ///< the --target name
  double sample_time = 0.001;            ///< loop period [s]
  double measurement_delay = 0.0;        ///< delay of the position measurement, added to the plant's [s]
  double velocity_measurement_delay = 0.0;  ///< delay of the target's velocity measurement [s] (a velocity loop's)
  bool filter = false;                   ///< the target filters its derivative / velocity: Tf is tuned
  DerivativeOn derivative_on = DerivativeOn::kMeasurement;  ///< what the D term differentiates
  AntiWindup anti_windup = AntiWindup::kNone;               ///< the integrator's protection as tuned
  double output_per_volt = 1.0;          ///< native output per model input unit (per volt of a voltage model)
  const char* output_unit = "V";         ///< native output unit
  const char* integral_form = "";        ///< the target's integral, in words
  const char* unrepresented = "";        ///< what of the target the tuning does not model
};

/// The preset of `name` (one of target_names()), or null.
const TargetPreset* find_target(const std::string& name);
const TargetPreset& target_preset(Target target);
/// "wpilib, ctre-phoenix6, rev-sparkmax, odrive, simplefoc, moteus, ros2, arduino".
std::string target_names();

/// `spec` with the target's controller fields set: sample_time, Tf = 0 and tune_filter = filter,
/// anti_windup and derivative_on. Apply it to the defaults, before a spec file and the flags.
TuneSpec apply_target(const TargetPreset& preset, TuneSpec spec);
/// `plant` with the target's measurement delay added to its delay (in a loop, a delay of the
/// measurement acts as one of the input: the loop transfer is the same).
PlantModel target_plant(const TargetPreset& preset, PlantModel plant);

}  // namespace motortune
