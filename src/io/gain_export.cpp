#include "motortune/io/gain_export.hpp"

#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "motortune/error.hpp"
#include "motortune/format.hpp"
#include "motortune/io/json_files.hpp"
#include "gain_export_detail.hpp"

namespace motortune::io {
namespace detail {

std::string format_number(double x) {
  std::string s = motortune::format_number(x, 9);
  // A C or YAML reader must see a floating-point literal.
  if (s.find_first_of(".eE") == std::string::npos && s.find("inf") == std::string::npos &&
      s.find("nan") == std::string::npos)
    s += ".0";
  return s;
}

std::string float_literal(double x) { return format_number(x) + "f"; }

namespace {
std::string sigma_text(const FeedforwardGain& gain) {
  return std::isfinite(gain.stddev) ? " (sigma " + format_number(gain.stddev) + ")" : " (sigma unknown)";
}

}  // namespace

double per_rotation(const ExportContext& context, const char* target) {
  const double r = units_per_rotation(context.output_unit);
  if (!(r > 0.0))
    throw InvalidArgument(std::string("--export ") + target + ": the model's output unit '" + context.output_unit +
                          "' is not rad, deg or a rotation (rev, rot, turn): the target works per rotation, so the "
                          "gains cannot be converted; identify the model with the position in one of those units");
  return r;
}

std::string form_notes(const PidGains& g, const TargetForm& t) {
  std::ostringstream out;
  const std::string c = t.comment;
  if (g.kd != 0.0 && g.derivative_on != t.derivative_on)
    out << c << " note: motortune tuned the derivative on the "
        << (g.derivative_on == DerivativeOn::kMeasurement ? "measurement" : "error") << ", " << t.name
        << " differentiates the " << (t.derivative_on == DerivativeOn::kMeasurement ? "measurement" : "error")
        << " (same loop; a reference step " << (t.derivative_on == DerivativeOn::kError ? "now kicks" : "no longer kicks")
        << " the D term); tune with --target for its own form\n";
  if (g.Tf > 0.0 && !t.filter)
    out << c << " note: " << t.name << " has no derivative filter; motortune tuned with Tf = " << format_number(g.Tf)
        << " s: tune with --target (no filter) for gains that expect none\n";
  if (g.setpoint_weight != 1.0 && !t.setpoint_weight)
    out << c << " note: " << t.name << " has no set-point weight; motortune tuned b = " << format_number(g.setpoint_weight)
        << "\n";
  if (g.ki != 0.0)
    out << c << " integral: " << t.integral << "; motortune tuned anti-windup '" << to_string(g.anti_windup) << "'\n";
  out << c << " loop period: the gains are tuned for Ts = " << format_number(g.Ts)
      << " s; run the controller at that rate (or re-tune for yours with --sample-time)\n";
  return out.str();
}

std::string feedforward_comment(const Feedforward& ff, const ExportContext& context, const char* comment) {
  std::ostringstream out;
  const std::string c = comment;
  out << c << " feedforward (WPILib SimpleMotorFeedforward convention), added to the PID output before the clamp:\n"
      << c << "   u = PID + kS*sign(v_ref) + kV*v_ref + kA*a_ref + kG   (v_ref, a_ref: the reference's velocity and\n"
      << c << "   acceleration; kG only where the model's offset is a constant load, e.g. a gravity-loaded elevator)\n"
      << c << "   kS = " << format_number(ff.kS.value) << " " << context.input_unit << sigma_text(ff.kS) << ", kV = "
      << format_number(ff.kV.value) << " " << context.input_unit << "*s/" << context.output_unit << sigma_text(ff.kV)
      << ",\n"
      << c << "   kA = " << format_number(ff.kA.value) << " " << context.input_unit << "*s^2/" << context.output_unit
      << sigma_text(ff.kA) << ", kG = " << format_number(ff.kG.value) << " " << context.input_unit << sigma_text(ff.kG)
      << "\n";
  return out.str();
}

void require_voltage_input(const ExportContext& context, const char* target, const char* what_it_drives) {
  const InputKind kind = input_kind(context.input_unit);
  if (kind.quantity != InputQuantity::kCurrent && kind.quantity != InputQuantity::kTorque) return;
  const char* quantity = kind.quantity == InputQuantity::kCurrent ? "a current" : "a torque";
  throw InvalidArgument(std::string("--export ") + target + ": the model's input unit is '" + context.input_unit +
                        "' (" + quantity + "), but " + target + " drives " + what_it_drives +
                        ": its gains cannot be written without a volt assumption; export a current- or torque-input "
                        "model to odrive, moteus or simplefoc (current mode), or identify the model with the drive's "
                        "voltage as input (--input-unit V)");
}

std::string unknown_input_note(const ExportContext& context, const char* comment) {
  if (input_kind(context.input_unit).quantity != InputQuantity::kOther) return "";
  return std::string(comment) + " note: the model's input unit '" + context.input_unit +
         "' is not V, A or N*m: it is taken as volts (identify with --input-unit V, A or Nm to say which)\n";
}

double nonbinding_velocity_limit(const PidGains& g, const ExportContext& context, double velocity_gain) {
  // Beyond |ω| = K·u_max (the no-load speed) plus u_max/Kv the velocity loop's output is saturated
  // whatever the speed, so a velocity set point clamped there gives the same output as an unclamped one.
  const double u = std::isfinite(g.u_max) ? g.u_max : context.bus_voltage;
  const double no_load = std::isfinite(context.plant_gain) ? context.plant_gain * u : 0.0;
  return no_load + (velocity_gain > 0.0 ? u / velocity_gain : 0.0) + (no_load > 0.0 ? 0.0 : 1e3);
}

}  // namespace detail

namespace {
using namespace detail;

std::string ros2_feedforward(const Feedforward& ff, const ExportContext& context) {
  return feedforward_comment(ff, context, "#");
}

std::string wpilib(const PidGains& g, const ExportContext& context) {
  require_voltage_input(context, "wpilib", "volts (motor.setVoltage, kS/kV/kA in volts)");
  const std::string unit = context.output_unit;
  const std::string in = context.input_unit;
  const double limit = std::isfinite(g.u_max) ? g.u_max : context.bus_voltage;
  std::ostringstream out;
  out << "// PID gains tuned by motortune for WPILib's PIDController (edu.wpi.first.math.controller).\n"
         "// calculate(): u = kP*e + kI*sum(e*period) + kD*(e - e_prev)/period, continuous gains in seconds;\n"
         "// position in the model's unit '" << unit << "' (scale the encoder so it reads in " << unit
      << "), output in " << in << " (motor.setVoltage).\n"
         "// WPILib's default integrator range is +-1: set it to the output limit as below.\n"
      << form_notes(g, {"WPILib's PIDController", "//", DerivativeOn::kMeasurement, false, false,
                        "WPILib bounds kI*sum(e*period) by setIntegratorRange (not held under saturation)"})
      << unknown_input_note(context, "//");
  if (context.feedforward) out << feedforward_comment(*context.feedforward, context, "//");
  out << "//   u = MathUtil.clamp(pid.calculate(position, goal) + ff, -kMaxVoltage, kMaxVoltage)\n\n"
         "// Java\n"
      << "public static final double kP = " << format_number(g.kp) << ";  // " << in << "/" << unit << "\n"
      << "public static final double kI = " << format_number(g.ki) << ";  // " << in << "/(" << unit << "*s)\n"
      << "public static final double kD = " << format_number(g.kd) << ";  // " << in << "/(" << unit << "/s)\n"
      << "public static final double kPeriod = " << format_number(g.Ts) << ";  // s\n"
      << "public static final double kMaxVoltage = " << format_number(limit) << ";  // " << in << "\n";
  if (context.feedforward) {
    const Feedforward& ff = *context.feedforward;
    out << "public static final double kS = " << format_number(ff.kS.value) << ";  // " << in << "\n"
        << "public static final double kV = " << format_number(ff.kV.value) << ";  // " << in << "*s/" << unit << "\n"
        << "public static final double kA = " << format_number(ff.kA.value) << ";  // " << in << "*s^2/" << unit << "\n"
        << "public static final double kG = " << format_number(ff.kG.value) << ";  // " << in << "\n";
  }
  out << "// PIDController pid = new PIDController(kP, kI, kD, kPeriod);\n"
         "// pid.setIntegratorRange(-kMaxVoltage, kMaxVoltage);\n";
  if (context.feedforward)
    out << "// SimpleMotorFeedforward ff = new SimpleMotorFeedforward(kS, kV, kA);  // or ElevatorFeedforward(kS, kG, kV, kA)\n";
  out << "\n// C++\n"
      << "inline constexpr double kP = " << format_number(g.kp) << ";\n"
      << "inline constexpr double kI = " << format_number(g.ki) << ";\n"
      << "inline constexpr double kD = " << format_number(g.kd) << ";\n"
      << "inline constexpr double kPeriod = " << format_number(g.Ts) << ";  // s\n"
      << "inline constexpr double kMaxVoltage = " << format_number(limit) << ";\n";
  if (context.feedforward) {
    const Feedforward& ff = *context.feedforward;
    out << "inline constexpr double kS = " << format_number(ff.kS.value) << ";\n"
        << "inline constexpr double kV = " << format_number(ff.kV.value) << ";\n"
        << "inline constexpr double kA = " << format_number(ff.kA.value) << ";\n"
        << "inline constexpr double kG = " << format_number(ff.kG.value) << ";\n";
  }
  out << "// frc::PIDController pid{kP, kI, kD, units::second_t{kPeriod}};\n"
         "// pid.SetIntegratorRange(-kMaxVoltage, kMaxVoltage);\n";
  return out.str();
}

std::string phoenix6(const PidGains& g, const ExportContext& context) {
  require_voltage_input(context, "ctre-phoenix6", "volts (a PositionVoltage request, Slot0 gains in V/rot)");
  const double r = per_rotation(context, "ctre-phoenix6");
  const double limit = std::isfinite(g.u_max) ? g.u_max : context.bus_voltage;
  std::ostringstream out;
  out << "// PID gains tuned by motortune for CTRE Phoenix 6 (Talon FX on-board loop, PositionVoltage request).\n"
         "// Slot gains per rotation of the mechanism (set Feedback.SensorToMechanismRatio so that one rotation is\n"
         "// one turn of the shaft the model measured), output in volts, time in seconds:\n"
         "// kP V/rot, kI V/(rot*s), kD V/(rot/s), kS V, kV V/(rot/s), kA V/(rot/s^2), kG V.\n"
      << form_notes(g, {"Phoenix 6 (position request, target velocity 0)", "//", DerivativeOn::kMeasurement, false,
                        false, "Phoenix 6 integrates the error with no documented anti-windup"})
      << unknown_input_note(context, "//");
  if (context.feedforward) out << feedforward_comment(*context.feedforward, context, "//");
  const double kp = g.kp * r, ki = g.ki * r, kd = g.kd * r;
  out << "\n// Java\n"
         "var config = new TalonFXConfiguration();\n"
      << "config.Slot0.kP = " << format_number(kp) << ";\n"
      << "config.Slot0.kI = " << format_number(ki) << ";\n"
      << "config.Slot0.kD = " << format_number(kd) << ";\n";
  if (context.feedforward) {
    const Feedforward& ff = *context.feedforward;
    out << "config.Slot0.kS = " << format_number(ff.kS.value) << ";\n"
        << "config.Slot0.kV = " << format_number(ff.kV.value * r) << ";\n"
        << "config.Slot0.kA = " << format_number(ff.kA.value * r) << ";\n"
        << "config.Slot0.kG = " << format_number(ff.kG.value) << ";\n"
        << "config.Slot0.GravityType = GravityTypeValue.Elevator_Static;\n";
  }
  out << "config.Voltage.PeakForwardVoltage = " << format_number(limit) << ";\n"
      << "config.Voltage.PeakReverseVoltage = " << format_number(-limit) << ";\n"
      << "talonFX.getConfigurator().apply(config);\n"
         "// talonFX.setControl(new PositionVoltage(goalRotations).withSlot(0));\n"
         "\n// C++\n"
         "ctre::phoenix6::configs::TalonFXConfiguration config{};\n"
      << "config.Slot0.kP = " << format_number(kp) << ";\n"
      << "config.Slot0.kI = " << format_number(ki) << ";\n"
      << "config.Slot0.kD = " << format_number(kd) << ";\n";
  if (context.feedforward) {
    const Feedforward& ff = *context.feedforward;
    out << "config.Slot0.kS = " << format_number(ff.kS.value) << ";\n"
        << "config.Slot0.kV = " << format_number(ff.kV.value * r) << ";\n"
        << "config.Slot0.kA = " << format_number(ff.kA.value * r) << ";\n"
        << "config.Slot0.kG = " << format_number(ff.kG.value) << ";\n"
        << "config.Slot0.GravityType = ctre::phoenix6::signals::GravityTypeValue::Elevator_Static;\n";
  }
  out << "config.Voltage.PeakForwardVoltage = units::volt_t{" << format_number(limit) << "};\n"
      << "config.Voltage.PeakReverseVoltage = units::volt_t{" << format_number(-limit) << "};\n"
      << "talonFX.GetConfigurator().Apply(config);\n";
  return out.str();
}

std::string rev(const PidGains& g, const ExportContext& context) {
  require_voltage_input(context, "rev-sparkmax", "a duty cycle (volts over --bus-voltage)");
  const double r = per_rotation(context, "rev-sparkmax");
  constexpr double kNativePeriod = 0.001;  // the SPARK's loop: kI per ms of accumulation, kD per ms
  const double s = 1.0 / context.bus_voltage;
  const double p = s * r * g.kp;
  const double i = s * r * g.ki * kNativePeriod;
  const double d = s * r * g.kd / kNativePeriod;
  const double limit = (std::isfinite(g.u_max) ? g.u_max : context.bus_voltage) * s;
  std::ostringstream out;
  out << "// PID gains tuned by motortune for a REV SPARK MAX / SPARK Flex (on-board position loop, 1 ms).\n"
         "// Native units: position in rotations (positionConversionFactor 1), output duty -1..1 (1 = "
      << format_number(context.bus_voltage) << " V),\n"
         "// p duty/rot, i duty/(rot*ms) (iAccum += e every 1 ms), d duty/(rot/ms) (d*(e - e_prev)):\n"
         "// p = Kp*c/V, i = Ki*c*T/V, d = Kd*c/(T*V) with c = " << format_number(r) << " " << context.output_unit
      << "/rot, T = 0.001 s, V = " << format_number(context.bus_voltage) << " V.\n"
      << form_notes(g, {"the SPARK", "//", DerivativeOn::kError, false, false,
                        "the SPARK accumulates the error every 1 ms, iZone and iMaxAccum 0 (unbounded)"})
      << unknown_input_note(context, "//");
  if (g.Ts != kNativePeriod)
    out << "// note: the SPARK's loop runs every 1 ms; these gains were tuned for " << format_number(g.Ts)
        << " s and are scaled to 1 ms as if tuned for it: tune with --target rev-sparkmax\n";
  if (context.feedforward) {
    const Feedforward& ff = *context.feedforward;
    out << feedforward_comment(ff, context, "//")
        << "// as arbitrary feedforward in volts, per rotation: arbFF = kS*sign(v) + kV*v + kA*a + kG (v rot/s, a rot/s^2)\n"
        << "static final double kS = " << format_number(ff.kS.value) << ";  // V\n"
        << "static final double kV = " << format_number(ff.kV.value * r) << ";  // V/(rot/s)\n"
        << "static final double kA = " << format_number(ff.kA.value * r) << ";  // V/(rot/s^2)\n"
        << "static final double kG = " << format_number(ff.kG.value) << ";  // V\n";
  }
  out << "\n// Java, REVLib 2025\n"
         "SparkMaxConfig config = new SparkMaxConfig();\n"
         "config.encoder.positionConversionFactor(1.0);\n"
      << "config.closedLoop.pid(" << format_number(p) << ", " << format_number(i) << ", " << format_number(d) << ")\n"
      << "    .iZone(0.0)\n"
      << "    .outputRange(" << format_number(-limit) << ", " << format_number(limit) << ");\n"
      << "spark.configure(config, ResetMode.kResetSafeParameters, PersistMode.kPersistParameters);\n"
         "// spark.getClosedLoopController().setReference(goalRotations, ControlType.kPosition, ClosedLoopSlot.kSlot0,\n"
         "//     arbFF, ArbFFUnits.kVoltage);\n"
         "\n// Java, REVLib before 2025\n"
         "SparkPIDController pid = spark.getPIDController();\n"
      << "pid.setP(" << format_number(p) << ");\n"
      << "pid.setI(" << format_number(i) << ");\n"
      << "pid.setD(" << format_number(d) << ");\n"
      << "pid.setIZone(0.0);\n"
      << "pid.setOutputRange(" << format_number(-limit) << ", " << format_number(limit) << ");\n"
         "\n// C++, REVLib 2025\n"
         "rev::spark::SparkMaxConfig config;\n"
      << "config.closedLoop.Pid(" << format_number(p) << ", " << format_number(i) << ", " << format_number(d)
      << ").IZone(0.0).OutputRange(" << format_number(-limit) << ", " << format_number(limit) << ");\n";
  return out.str();
}

std::string arduino(const PidGains& g, const ExportContext& context) {
  require_voltage_input(context, "arduino", "PWM counts (volts over --bus-voltage)");
  const double s = 255.0 / context.bus_voltage;
  const double limit = s * (std::isfinite(g.u_max) ? g.u_max : context.bus_voltage);
  const double ms = g.Ts * 1000.0;
  std::ostringstream out;
  out << "// PID gains tuned by motortune for the Arduino PID library (br3ttb PID_v1), P_ON_E, derivative on measurement.\n"
         "// Continuous gains (PID_v1 scales ki = Ki*Ts and kd = Kd/Ts itself), Input and Setpoint in the model's unit '"
      << context.output_unit << "',\n"
         "// Output in analogWrite counts, signed: 255 = " << format_number(context.bus_voltage)
      << " V (drive the direction pin by the sign of Output).\n"
      << form_notes(g, {"PID_v1", "//", DerivativeOn::kMeasurement, false, false,
                        "PID_v1 clamps outputSum to the output limits"})
      << unknown_input_note(context, "//");
  if (std::fabs(ms - std::round(ms)) > 1e-9 * ms)
    out << "// note: SetSampleTime takes whole milliseconds; " << format_number(ms) << " ms is rounded: tune with a whole-ms --sample-time\n";
  if (context.feedforward) {
    const Feedforward& ff = *context.feedforward;
    out << feedforward_comment(ff, context, "//")
        << "//   in counts: Output += " << format_number(s * ff.kS.value) << "*sign(v) + " << format_number(s * ff.kV.value)
        << "*v + " << format_number(s * ff.kA.value) << "*a + " << format_number(s * ff.kG.value) << "\n";
  }
  out << "double Kp = " << format_number(s * g.kp) << ";\n"
      << "double Ki = " << format_number(s * g.ki) << ";\n"
      << "double Kd = " << format_number(s * g.kd) << ";\n"
      << "PID pid(&Input, &Output, &Setpoint, Kp, Ki, Kd, P_ON_E, DIRECT);\n"
      << "// in setup():\n"
      << "pid.SetSampleTime(" << static_cast<long>(std::lround(ms)) << ");\n"
      << "pid.SetOutputLimits(" << format_number(-limit) << ", " << format_number(limit) << ");\n"
      << "pid.SetMode(AUTOMATIC);\n";
  return out.str();
}

}  // namespace

std::string export_gains(const PidGains& g, ExportFormat format, const ExportContext& context) {
  std::ostringstream out;
  switch (format) {
    case ExportFormat::kJson:
      return dump_json(gains_to_json(g));
    case ExportFormat::kWpilib:
      return wpilib(g, context);
    case ExportFormat::kCtrePhoenix6:
      return phoenix6(g, context);
    case ExportFormat::kRevSparkMax:
      return rev(g, context);
    case ExportFormat::kOdrive:
      return odrive(g, context);
    case ExportFormat::kSimpleFoc:
      return simplefoc(g, context, false);
    case ExportFormat::kSimpleFocCurrent:
      return simplefoc(g, context, true);
    case ExportFormat::kMoteus:
      return moteus(g, context);
    case ExportFormat::kArduino:
      return arduino(g, context);
    case ExportFormat::kCHeader: {
      out << "// PID gains tuned by motortune. Parallel form, evaluated once per sample Ts:\n"
             "//   u = clamp(kp*(b*r - y) + I + D, -U_MAX, U_MAX),  I += ki*Ts*e,\n"
             "//   D = Tf/(Tf+Ts)*D + kd/(Tf+Ts)*(s - s_prev),  s = "
          << (g.derivative_on == DerivativeOn::kMeasurement ? "-y (derivative on measurement)" : "e (derivative on error)")
          << "\n//   anti-windup: " << to_string(g.anti_windup) << "\n"
          << "// Continuous gains in seconds; KI_TS = ki*Ts, D_POLE = Tf/(Tf+Ts), D_GAIN = kd/(Tf+Ts) are the\n"
             "// per-sample constants of the recurrences above.\n"
             "#ifndef MOTORTUNE_GAINS_H\n#define MOTORTUNE_GAINS_H\n\n"
          << "#define MOTORTUNE_KP " << format_number(g.kp) << "\n"
          << "#define MOTORTUNE_KI " << format_number(g.ki) << "\n"
          << "#define MOTORTUNE_KD " << format_number(g.kd) << "\n"
          << "#define MOTORTUNE_TF " << format_number(g.Tf) << "\n"
          << "#define MOTORTUNE_TS " << format_number(g.Ts) << "\n"
          << "#define MOTORTUNE_KI_TS " << format_number(g.ki * g.Ts) << "\n"
          << "#define MOTORTUNE_D_POLE " << format_number(g.Tf / (g.Tf + g.Ts)) << "\n"
          << "#define MOTORTUNE_D_GAIN " << format_number(g.kd / (g.Tf + g.Ts)) << "\n"
          << "#define MOTORTUNE_SETPOINT_WEIGHT " << format_number(g.setpoint_weight) << "\n";
      if (std::isfinite(g.u_max)) out << "#define MOTORTUNE_U_MAX " << format_number(g.u_max) << "\n";
      else out << "/* no output limit: MOTORTUNE_U_MAX undefined */\n";
      out << "#define MOTORTUNE_ANTI_WINDUP_" << (g.anti_windup == AntiWindup::kNone ? "NONE"
                                                  : g.anti_windup == AntiWindup::kClamping ? "CLAMPING"
                                                                                          : "BACK_CALCULATION")
          << " 1\n";
      if (g.tracking_time > 0.0) out << "#define MOTORTUNE_TRACKING_TIME " << format_number(g.tracking_time) << "\n";
      out << "#define MOTORTUNE_DERIVATIVE_ON_"
          << (g.derivative_on == DerivativeOn::kMeasurement ? "MEASUREMENT" : "ERROR") << " 1\n\n"
          << "#endif  // MOTORTUNE_GAINS_H\n";
      return out.str();
    }
    case ExportFormat::kRos2Yaml: {
      // control_toolbox 6.x: parallel form in seconds, i_term += i*e*dt, D = d*Δe/dt without a filter,
      // back-calculation default Tt = sqrt(d/i) as motortune's.
      const char* strategy = g.anti_windup == AntiWindup::kNone       ? "none"
                             : g.anti_windup == AntiWindup::kClamping ? "conditional_integration"
                                                                      : "back_calculation";
      out << "# PID gains tuned by motortune, as ros2_control (control_toolbox 6.x) PID parameters.\n"
             "# Put the block under your controller's gains.<joint> namespace.\n";
      if (g.Tf > 0.0)
        out << "# note: control_toolbox has no derivative filter; motortune tuned with Tf = " << format_number(g.Tf)
            << " s.\n";
      if (g.derivative_on == DerivativeOn::kMeasurement && g.kd != 0.0)
        out << "# note: control_toolbox differentiates the error; motortune tuned derivative on measurement\n"
               "#       (same loop, but a reference step gives a derivative kick).\n";
      if (g.setpoint_weight != 1.0)
        out << "# note: control_toolbox has no set-point weight; motortune tuned b = " << format_number(g.setpoint_weight)
            << ".\n";
      if (context.feedforward) out << ros2_feedforward(*context.feedforward, context);
      out << "# sample time the gains were tuned for: " << format_number(g.Ts) << " s\n"
          << "pid:\n"
          << "  p: " << format_number(g.kp) << "\n"
          << "  i: " << format_number(g.ki) << "\n"
          << "  d: " << format_number(g.kd) << "\n";
      if (std::isfinite(g.u_max)) {
        out << "  u_clamp_max: " << format_number(g.u_max) << "\n"
            << "  u_clamp_min: " << format_number(-g.u_max) << "\n"
            << "  i_clamp_max: " << format_number(g.u_max) << "\n"
            << "  i_clamp_min: " << format_number(-g.u_max) << "\n";
      }
      out << "  antiwindup_strategy: " << strategy << "\n";
      if (g.anti_windup == AntiWindup::kBackCalculation) {
        double tt = g.tracking_time;
        if (!(tt > 0.0) && g.ki > 0.0) tt = g.kd > 0.0 ? std::sqrt(g.kd / g.ki) : g.kp / g.ki;
        out << "  tracking_time_constant: " << format_number(tt) << "\n";
      }
      return out.str();
    }
  }
  return out.str();
}

bool parse_export_format(const std::string& name, ExportFormat& format) {
  static const std::pair<const char*, ExportFormat> kNames[] = {
      {"c-header", ExportFormat::kCHeader},        {"ros2-yaml", ExportFormat::kRos2Yaml},
      {"json", ExportFormat::kJson},               {"wpilib", ExportFormat::kWpilib},
      {"ctre-phoenix6", ExportFormat::kCtrePhoenix6}, {"rev-sparkmax", ExportFormat::kRevSparkMax},
      {"odrive", ExportFormat::kOdrive},           {"simplefoc", ExportFormat::kSimpleFoc},
      {"moteus", ExportFormat::kMoteus},           {"arduino", ExportFormat::kArduino},
      {"simplefoc-current", ExportFormat::kSimpleFocCurrent}};
  for (const auto& [text, value] : kNames)
    if (name == text) {
      format = value;
      return true;
    }
  return false;
}

std::string export_format_names() {
  return "wpilib, ctre-phoenix6, rev-sparkmax, odrive, simplefoc, simplefoc-current, moteus, ros2-yaml, c-header, "
         "arduino, json";
}

double units_per_rotation(const std::string& unit) {
  if (unit == "rad" || unit == "radian" || unit == "radians") return 2.0 * kPi;
  if (unit == "deg" || unit == "degree" || unit == "degrees") return 360.0;
  if (unit == "rev" || unit == "rot" || unit == "turn" || unit == "turns" || unit == "rotation" ||
      unit == "rotations" || unit == "revolution" || unit == "revolutions")
    return 1.0;
  return 0.0;
}

InputKind input_kind(const std::string& unit) {
  static const char* const kVolts[] = {"V", "volt", "volts"};
  static const char* const kAmps[] = {"A", "amp", "amps", "ampere", "amperes"};
  static const char* const kNewtonMetres[] = {"Nm", "N*m", "N.m", "N-m", "N m", "N\u00b7m", "newton-metre",
                                             "newton-meter"};
  for (const char* name : kVolts)
    if (unit == name) return {InputQuantity::kVoltage, "V"};
  for (const char* name : kAmps)
    if (unit == name) return {InputQuantity::kCurrent, "A"};
  for (const char* name : kNewtonMetres)
    if (unit == name) return {InputQuantity::kTorque, "N*m"};
  return {};
}

nlohmann::json feedforward_to_json(const Feedforward& ff, const std::string& in, const std::string& out) {
  const auto sigma = [](const FeedforwardGain& g) {
    return std::isfinite(g.stddev) ? nlohmann::json(g.stddev) : nlohmann::json(nullptr);
  };
  return {{"kS", ff.kS.value},
          {"kV", ff.kV.value},
          {"kA", ff.kA.value},
          {"kG", ff.kG.value},
          {"stddev", {{"kS", sigma(ff.kS)}, {"kV", sigma(ff.kV)}, {"kA", sigma(ff.kA)}, {"kG", sigma(ff.kG)}}},
          {"units", {{"kS", in}, {"kV", in + "*s/" + out}, {"kA", in + "*s^2/" + out}, {"kG", in}}},
          {"convention",
           "WPILib SimpleMotorFeedforward: u = PID + kS*sign(v_ref) + kV*v_ref + kA*a_ref + kG, added before the "
           "output clamp; kS = coulomb, kV = 1/K, kA = tau/K, kG = offset"},
          {"kG_applies",
           "kG is the model's constant offset: the gravity term of a gravity-loaded elevator when the offset is that "
           "load (or an amplifier bias); not an arm's cos(theta) gravity"}};
}

}  // namespace motortune::io
