// motortune I/O — the tuned controller in the form and units of the firmware that will run it.
//
// Every export writes the same controller (the tuned PidGains and the plant's feedforward,
// feedforward.hpp) in the target's names, units, time scaling and form, ready to paste:
//
//   c-header       #defines of motortune's own recurrence (pid.hpp), continuous gains + per-sample constants
//   ros2-yaml      control_toolbox 6.x `pid:` block: p, i, d [s], clamps, antiwindup_strategy
//   json           gains.json's "controller" object
//   wpilib         Java and C++ constants for PIDController(kP, kI, kD, period) (continuous gains, the
//                  model's unit, volts) and SimpleMotorFeedforward / ElevatorFeedforward kS kV kA kG
//   ctre-phoenix6  Java and C++ TalonFXConfiguration: Slot0 kP kI kD kS kV kA kG per rotation
//                  [V/rot, V/(rot·s), V/(rot/s), V, V/(rot/s), V/(rot/s²), V], peak voltages
//   rev-sparkmax   REVLib config calls: duty per rotation with the native 1 ms time scaling,
//                  p = s·c·Kp, i = s·c·Ki·T, d = s·c·Kd/T (s = 1/bus_voltage, c = model units per
//                  rotation, T = 1 ms); the feedforward as arbitrary feedforward in volts
//   odrive         odrivetool lines: the cascade pos_gain [(turn/s)/turn], vel_gain [T/(turn/s)],
//                  vel_integrator_gain [T/(turn/s·s)] of nearest_cascade() (cascade.hpp: the same kp, ki,
//                  kd; set-point weight b' stated), T being ODrive's torque unit, by the model's input:
//                    V    gimbal mode, torque_constant 1: ODrive applies its torque set point as volts
//                         (the volt assumption: T = V, current_lim = u_max volts);
//                    N*m  T = N·m directly (torque_lim = u_max; motor.config.torque_constant stays the
//                         motor's own, ODrive divides by it for the current);
//                    A    with the torque constant kt: T = N·m, gains × kt, torque_constant = kt; without:
//                         the current form, torque_constant 1 so that T = A (current_lim = u_max)
//   simplefoc      C++ assignments, angle mode: P_angle P/I (= kp/kd, ki/kd), PID_velocity.P = kd
//                  (I = D = 0, output_ramp 0), LPF_velocity.Tf = Tf, velocity_limit; with b = 1 and D on
//                  measurement this is the PID itself:
//                  out = kd·(kp/kd·e + ki/kd·∫e − ω_f) = kp·e + ki·∫e − kd·ω_f, ω_f SimpleFOC's LPF of
//                  Δθ/Ts, which is motortune's filtered derivative exactly. A tuned cascade
//                  (ExportContext::cascade) is written as it is instead. The torque control follows the
//                  model's input: V → TorqueControlType::voltage (out = Uq [V], voltage_limit); A →
//                  foc_current (out = the current set point [A], current_limit, which SimpleFOC makes
//                  PID_velocity's limit); N*m → foc_current with the gains divided by the torque
//                  constant (required). simplefoc-current is the current mode or an error for a voltage
//                  model.
//   moteus         `conf set servo.pid_position.*` per revolution in N·m (its PID's output is a torque):
//                    N*m  the gains × 2π (per revolution), no motor constant needed;
//                    A    × the torque constant kt [N·m/A] (required: without it the gains are written in
//                         A, commented out, and the file says what is missing);
//                    V    needs kt and the winding resistance R [Ω]: a current-controlled motor with
//                         torque = (kt/R)·(PID output + ω/K) is the voltage-driven plant again, so
//                         kp' = 2π·(kt/R)·kp, ki' = 2π·(kt/R)·ki, kd' = 2π·(kt/R)·(kd + 1/K) (the back-EMF
//                         term); without them the gains are written in the voltage model's terms,
//                         commented out, and the file says which parameters are missing
//   arduino        br3ttb PID_v1: continuous Kp, Ki, Kd scaled to analogWrite counts (255/bus_voltage per
//                  volt), SetSampleTime(ms), SetOutputLimits, P_ON_E, D on measurement (PID_v1's own)
//
// The model's input unit (input_kind) says what the drive takes: V (volts), A (a current) or N*m (a
// torque); another name is taken as volts with a note. wpilib, ctre-phoenix6, rev-sparkmax and arduino
// drive volts (or duty, PWM counts): a current or torque model is an InvalidArgument naming the unit and
// the targets that take it. c-header, ros2-yaml and json are in the model's own units.
// Per-rotation targets need the model's output unit: "rad" (2π per rotation), "deg" (360) or a
// rotation ("rev", "rot", "turn", "rotation", "revolution"); another unit is an InvalidArgument
// naming it. What a target cannot represent (its derivative form, a filter, set-point weight, loop
// period) is stated in a comment at the top of the export. Thread-safe (pure functions).
#pragma once

#include <limits>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "motortune/cascade.hpp"
#include "motortune/feedforward.hpp"
#include "motortune/pid.hpp"

namespace motortune::io {

enum class ExportFormat {
  kCHeader, kRos2Yaml, kJson, kWpilib, kCtrePhoenix6, kRevSparkMax, kOdrive, kSimpleFoc, kMoteus, kArduino,
  kSimpleFocCurrent
};
/// "c-header", "ros2-yaml", "json", "wpilib", "ctre-phoenix6", "rev-sparkmax", "odrive", "simplefoc",
/// "simplefoc-current", "moteus", "arduino"; false for another name.
bool parse_export_format(const std::string& name, ExportFormat& format);
/// The names above, comma-separated, for messages.
std::string export_format_names();

/// What an export needs besides the gains.
struct ExportContext {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::optional<Feedforward> feedforward;  ///< the plant's feedforward (none: not written)
  std::string input_unit = "V";            ///< the model's input unit (input_kind: V, A or N*m)
  std::string output_unit = "rad";         ///< the model's position unit
  double plant_gain = kNaN;                ///< K of the model [out/(in·s)] (moteus' back-EMF term)
  double bus_voltage = 12.0;               ///< supply the duty and PWM scalings refer to [V]
  double torque_constant = kNaN;           ///< kt [N·m/A] (moteus of a V or A model, odrive and simplefoc of an
                                           ///< A or N*m model); NaN = unknown
  double resistance = kNaN;                ///< winding resistance R [Ω]; NaN = unknown
  std::optional<CascadeGains> cascade;     ///< a tuned cascade (ODrive, SimpleFOC) to write instead of a mapping
};

/// What a model's input is, by its unit name.
enum class InputQuantity { kVoltage, kCurrent, kTorque, kOther };
struct InputKind {
  InputQuantity quantity = InputQuantity::kOther;
  const char* canonical = "";  ///< "V", "A" or "N*m"; "" for another unit
};
/// V, volt(s) → voltage; A, amp(s), ampere(s) → current; Nm, N*m, N.m, N-m, N m, N·m → torque (SI units
/// only: a scaled unit such as mA is kOther, not converted).
InputKind input_kind(const std::string& unit);

/// The controller in the target's form (see above). ros2-yaml maps anti-windup to control_toolbox's
/// strategies (clamping → conditional_integration, back-calculation → back_calculation). Throws
/// InvalidArgument for a per-rotation target with an output unit it cannot convert, for a volt target
/// and a current or torque model, for simplefoc-current and a voltage model, and for a torque model to
/// SimpleFOC without the torque constant.
std::string export_gains(const PidGains& gains, ExportFormat format, const ExportContext& context = {});

/// Model output units per rotation: 2π for "rad", 360 for "deg", 1 for a rotation; 0 for another unit.
double units_per_rotation(const std::string& unit);

/// gains.json's "feedforward": {"kS", "kV", "kA", "kG" (numbers, the model's units), "stddev": {"kS",
/// …} (null = unknown), "units": {…}, "convention": "…", "kG_applies": "…"}.
nlohmann::json feedforward_to_json(const Feedforward& feedforward, const std::string& input_unit,
                                   const std::string& output_unit);

}  // namespace motortune::io
