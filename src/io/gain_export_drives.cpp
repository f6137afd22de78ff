// The exports to drives whose controller output may be a voltage, a current or a torque: ODrive,
// SimpleFOC and moteus (gain_export.hpp states each form). The model's input unit decides which.
#include <cmath>
#include <sstream>
#include <string>

#include "gain_export_detail.hpp"
#include "motortune/error.hpp"

namespace motortune::io::detail {
namespace {

bool known(double x) { return std::isfinite(x) && x > 0.0; }

// ODrive's torque unit for this model, and the factor from the model's input unit to it.
struct OdriveTorque {
  double scale = 1.0;         // ODrive torque units per model input unit
  const char* unit = "V";     // ODrive's torque unit in this export (not a std::string: gcc 12's
                              // -Wrestrict misfires on a short literal assigned to one inlined here)
  std::string motor_lines;    // motor.config lines
  std::string comment;        // what the torque set point is
};

OdriveTorque odrive_torque(const ExportContext& context, double u) {
  OdriveTorque t;
  const InputQuantity q = input_kind(context.input_unit).quantity;
  std::ostringstream lines, comment;
  if (q == InputQuantity::kTorque) {
    t.unit = "N*m";
    comment << "# The model is torque-driven (input " << context.input_unit
            << "): ODrive's controller outputs torque, so the gains are the model's own; ODrive divides the torque\n"
               "# by motor.config.torque_constant for its current loop: keep it the motor's (8.27/KV), and set\n"
               "# current_lim at or above torque_lim/torque_constant.\n";
    lines << "odrv0.axis0.motor.config.torque_lim = " << format_number(u) << "\n";
  } else if (q == InputQuantity::kCurrent && known(context.torque_constant)) {
    t.scale = context.torque_constant;
    t.unit = "N*m";
    comment << "# The model is current-driven (input " << context.input_unit << "): ODrive's torque is kt*current, so\n"
            << "# the gains are the model's times kt = " << format_number(context.torque_constant)
            << " N*m/A (--torque-constant), and torque_constant is set to kt: ODrive's\n"
               "# current set point torque/kt is then the model's input exactly.\n";
    lines << "odrv0.axis0.motor.config.torque_constant = " << format_number(context.torque_constant) << "\n"
          << "odrv0.axis0.motor.config.current_lim = " << format_number(u) << "\n"
          << "odrv0.axis0.motor.config.torque_lim = " << format_number(u * context.torque_constant) << "\n";
  } else if (q == InputQuantity::kCurrent) {
    t.unit = "A";
    comment << "# The model is current-driven (input " << context.input_unit
            << ") and no --torque-constant was given: the current form.\n"
               "# torque_constant is set to 1, so ODrive's torque set points and gains are amps (its current set\n"
               "# point = torque/1); with --torque-constant KT the export is in N*m with torque_constant = KT.\n";
    lines << "odrv0.axis0.motor.config.torque_constant = 1.0\n"
          << "odrv0.axis0.motor.config.current_lim = " << format_number(u) << "\n";
  } else {
    comment << "# The model is voltage-driven (input " << context.input_unit
            << "): the motor runs in gimbal mode, where ODrive applies its torque set\n"
               "# point divided by torque_constant as a voltage; torque_constant 1 makes the set point, the gains and\n"
               "# current_lim volts (the volt assumption of this form). For a high-current motor in current control,\n"
               "# identify the model with current (--input-unit A) or torque (--input-unit Nm) as input.\n"
            << unknown_input_note(context, "#");
    lines << "odrv0.axis0.motor.config.motor_type = MOTOR_TYPE_GIMBAL\n"
             "odrv0.axis0.motor.config.torque_constant = 1.0\n"
          << "odrv0.axis0.motor.config.current_lim = " << format_number(u) << "\n";
  }
  t.motor_lines = lines.str();
  t.comment = comment.str();
  return t;
}

// The cascade ODrive runs: as tuned, the exact mapping of the PID, or the nearest representable one.
CascadeGains odrive_cascade(const PidGains& g, const ExportContext& context, std::string& mapping) {
  CascadeGains c;
  if (context.cascade) {
    mapping = "# the cascade as tuned (--structure cascade)\n";
    return *context.cascade;
  }
  PidGains pid = g;
  pid.derivative_on = DerivativeOn::kMeasurement;
  if (!nearest_cascade(pid, c)) {
    // No real root (kp² < 4·kd·ki), or no D: the nearest representable cascade keeps kp and kd and
    // takes the double root Kp = kp/(2 kd), whose ki = kp²/(4 kd) is below the tuned one.
    c.velocity_p = g.kd;
    c.position_p = g.kd > 0.0 ? g.kp / (2.0 * g.kd) : 0.0;
    c.velocity_i = g.kp - g.kd * c.position_p;
    c.velocity_filter_tf = g.Tf;
    c.output_limit = g.u_max;
    c.Ts = g.Ts;
    mapping = "# note: ODrive's cascade cannot represent these gains (kp^2 < 4 kd ki or kd = 0): written with kp and kd\n"
              "#       kept and ki = " + format_number(c.velocity_i * c.position_p) + " instead of " +
              format_number(g.ki) + "; tune with --target odrive\n";
  } else {
    const double b = c.velocity_p * c.position_p / g.kp;
    mapping = "# mapping: the same feedback as the tuned PID (kp = vel_gain*pos_gain + vel_integrator_gain,\n"
              "#   ki = vel_integrator_gain*pos_gain, kd = vel_gain, per rad); its position loop is P only, so the\n"
              "#   reference enters with set-point weight b = " + format_number(b) + " (the tuned PID: " +
              format_number(g.setpoint_weight) + ")\n";
  }
  return c;
}

}  // namespace

std::string odrive(const PidGains& g, const ExportContext& context) {
  const double r = per_rotation(context, "odrive");
  std::string mapping;
  const CascadeGains c = odrive_cascade(g, context, mapping);
  const double u = std::isfinite(c.output_limit) ? c.output_limit : context.bus_voltage;
  const double vlim = std::isfinite(c.velocity_limit) ? c.velocity_limit : nonbinding_velocity_limit(g, context, c.velocity_p);
  const OdriveTorque torque = odrive_torque(context, u);
  const std::string T = torque.unit;
  std::ostringstream out;
  out << "# PID gains tuned by motortune for ODrive (>= 0.5, odrivetool), as its cascade: position P -> velocity PI.\n"
         "# pos_gain (turn/s)/turn, vel_gain " << T << "/(turn/s), vel_integrator_gain " << T
      << "/(turn/s*s), vel_limit turn/s.\n"
      << torque.comment << mapping
      << "# velocity estimate: ODrive's encoder PLL, not a first-order filter: its bandwidth is set to 0.25/Ts (its\n"
         "# gains 2*bw and bw^2 stay stable at the loop rate) so that it tracks within a few samples";
  if (c.velocity_filter_tf > 0.0) out << "; motortune tuned Tf = " << format_number(c.velocity_filter_tf) << " s";
  out << "\n# loop period: tuned for Ts = " << format_number(c.Ts) << " s (ODrive's control loop runs at about 8 kHz)\n";
  if (context.feedforward) {
    out << feedforward_comment(*context.feedforward, context, "#")
        << "#   on ODrive: input_vel / input_torque of the command";
    if (torque.scale != 1.0) out << " (input_torque = " << format_number(torque.scale) << " * the feedforward, N*m)";
    out << ", in " << T << "\n";
  }
  out << torque.motor_lines
      << "odrv0.axis0.controller.config.control_mode = CONTROL_MODE_POSITION_CONTROL\n"
      << "odrv0.axis0.controller.config.input_mode = INPUT_MODE_PASSTHROUGH\n"
      << "odrv0.axis0.controller.config.pos_gain = " << format_number(c.position_p) << "\n"
      << "odrv0.axis0.controller.config.vel_gain = " << format_number(c.velocity_p * r * torque.scale) << "\n"
      << "odrv0.axis0.controller.config.vel_integrator_gain = " << format_number(c.velocity_i * r * torque.scale) << "\n"
      << "odrv0.axis0.controller.config.vel_limit = " << format_number(vlim / r) << "\n"
      << "odrv0.axis0.encoder.config.bandwidth = " << format_number(0.25 / c.Ts) << "\n"
      << "odrv0.save_configuration()\n";
  return out.str();
}

namespace {

// SimpleFOC's torque control for this model: voltage (Uq) or current, and the factor from the model's
// input unit to PID_velocity's output unit.
struct FocTorque {
  bool current = false;
  double scale = 1.0;  // PID_velocity output units per model input unit
  std::string note;
};

FocTorque foc_torque(const ExportContext& context, bool current_requested) {
  const char* target = current_requested ? "simplefoc-current" : "simplefoc";
  FocTorque t;
  switch (input_kind(context.input_unit).quantity) {
    case InputQuantity::kCurrent:
      t.current = true;
      return t;
    case InputQuantity::kTorque:
      if (!known(context.torque_constant))
        throw InvalidArgument(std::string("--export ") + target + ": the model's input unit is '" + context.input_unit +
                              "' (a torque), but SimpleFOC's current mode commands amps: give --torque-constant "
                              "(N*m/A) to convert, or identify the model with the current as input (--input-unit A)");
      t.current = true;
      t.scale = 1.0 / context.torque_constant;
      t.note = "// converted from the torque model (input " + context.input_unit + "): current = torque/kt, kt = " +
               format_number(context.torque_constant) + " N*m/A (--torque-constant)\n";
      return t;
    default:
      if (current_requested)
        throw InvalidArgument("--export simplefoc-current: the model's input unit is '" + context.input_unit +
                              "', not a current (A) or a torque (N*m): the current mode's PID_velocity outputs amps, "
                              "which a voltage model's gains are not; identify the model with the current as input "
                              "(--input-unit A), or use --export simplefoc (voltage mode)");
      t.note = unknown_input_note(context, "//");
      return t;
  }
}

}  // namespace

std::string simplefoc(const PidGains& g, const ExportContext& context, bool current_mode_requested) {
  const double r = per_rotation(context, current_mode_requested ? "simplefoc-current" : "simplefoc");
  const FocTorque torque = foc_torque(context, current_mode_requested);
  const double per_rad = r / (2.0 * kPi) * torque.scale;  // model units per radian, in PID_velocity's output unit
  const char* out_unit = torque.current ? "A" : "V";
  double angle_p, angle_i, vel_p, vel_i, vel_d, ramp, tf, u, vlim;
  std::ostringstream head;
  if (context.cascade) {
    const CascadeGains& c = *context.cascade;
    angle_p = c.position_p;
    angle_i = 0.0;
    vel_p = c.velocity_p * per_rad;
    vel_i = c.velocity_i * per_rad;
    vel_d = c.velocity_d * per_rad;
    ramp = c.output_ramp * torque.scale;
    tf = c.velocity_filter_tf;
    u = std::isfinite(c.output_limit) ? c.output_limit : context.bus_voltage;
    vlim = (std::isfinite(c.velocity_limit) ? c.velocity_limit : nonbinding_velocity_limit(g, context, c.velocity_p)) /
           (r / (2.0 * kPi));
    head << "// the cascade as tuned on SimpleFOC's recurrence (--structure cascade)\n";
  } else {
    // out = kd·(kp/kd·e + ki/kd·∫e − ω_f) = kp·e + ki·∫e − kd·ω_f: the PID with b = 1, D on the measurement
    // filtered by LPF_velocity, which is motortune's derivative filter exactly.
    angle_p = g.kd > 0.0 ? g.kp / g.kd : 0.0;
    angle_i = g.kd > 0.0 ? g.ki / g.kd : 0.0;
    vel_p = g.kd * per_rad;
    vel_i = 0.0;
    vel_d = 0.0;
    ramp = 0.0;
    tf = g.Tf;
    u = std::isfinite(g.u_max) ? g.u_max : context.bus_voltage;
    vlim = nonbinding_velocity_limit(g, context, g.kd) / (r / (2.0 * kPi));
    head << "// mapping: P_angle = PI(kp/kd, ki/kd) on the angle error, PID_velocity = P(kd) on the filtered velocity:\n"
            "//   out = kd*(kp/kd*e + ki/kd*integral(e) - LPF(dtheta/Ts)) = kp*e + ki*integral(e) - kd*LPF(dtheta/Ts),\n"
            "//   the tuned PID itself (set-point weight 1, derivative on measurement, its Tf as LPF_velocity.Tf).\n";
    if (g.kd <= 0.0)
      head << "// note: the tuned PID has no D term, which this cascade needs (PID_velocity.P = kd): tune with --target simplefoc\n";
    if (g.derivative_on != DerivativeOn::kMeasurement)
      head << "// note: motortune tuned the derivative on the error; SimpleFOC's cascade differentiates the angle\n";
    if (g.setpoint_weight != 1.0)
      head << "// note: SimpleFOC has no set-point weight; motortune tuned b = " << format_number(g.setpoint_weight) << "\n";
    if (g.ki != 0.0)
      head << "// integral: SimpleFOC integrates by Tustin's rule, clamped to +-velocity_limit (motortune tuned anti-windup '"
           << to_string(g.anti_windup) << "')\n";
  }
  u *= torque.scale;
  std::ostringstream out;
  out << "// PID gains tuned by motortune for SimpleFOC (Arduino-FOC), angle mode with "
      << (torque.current ? "current (foc_current)" : "voltage") << " torque control.\n"
         "// Paste before motor.init(); call motor.move() every " << format_number(g.Ts)
      << " s (the rate the gains were tuned for).\n";
  if (torque.current)
    out << "// Units: angle rad, velocity rad/s, current A: P_angle (rad/s)/rad, PID_velocity A/(rad/s); PID_velocity's\n"
           "// output is the q-axis current set point, limited by motor.current_limit (motor.init() makes it\n"
           "// PID_velocity.limit). foc_current needs current sensing (motor.linkCurrentSense); dc_current takes the same\n"
           "// gains. Leave motor.voltage_limit at the supply: it bounds the current loops' own output.\n";
  else
    out << "// Units: angle rad, velocity rad/s, voltage V: P_angle (rad/s)/rad, PID_velocity V/(rad/s).\n";
  out << torque.note << head.str() << "// velocity_limit: the no-load speed plus " << (torque.current ? "current" : "voltage")
      << "_limit/PID_velocity.P, where it never binds before the\n"
         "// output limit does; lower it to cap the speed (then the response differs from the tuned one).\n";
  if (context.feedforward)
    out << feedforward_comment(*context.feedforward, context, "//") << "//   SimpleFOC has no output feedforward: add it to "
        << (torque.current ? "motor.current_sp" : "motor.voltage.q")
        << " in your own loop, or use\n"
           "//   motor.feed_forward_velocity for the velocity part\n";
  out << "motor.controller = MotionControlType::angle;\n"
      << "motor.torque_controller = TorqueControlType::" << (torque.current ? "foc_current" : "voltage") << ";\n"
      << "motor.P_angle.P = " << float_literal(angle_p) << ";\n"
      << "motor.P_angle.I = " << float_literal(angle_i) << ";\n"
      << "motor.P_angle.D = 0.0f;\n"
      << "motor.P_angle.output_ramp = 0.0f;\n"
      << "motor.PID_velocity.P = " << float_literal(vel_p) << ";\n"
      << "motor.PID_velocity.I = " << float_literal(vel_i) << ";\n"
      << "motor.PID_velocity.D = " << float_literal(vel_d) << ";\n"
      << "motor.PID_velocity.output_ramp = " << float_literal(ramp) << ";  // " << out_unit << "/s; 0 = no ramp\n"
      << "motor.LPF_velocity.Tf = " << float_literal(tf) << ";  // s\n"
      << (torque.current ? "motor.current_limit = " : "motor.voltage_limit = ") << float_literal(u) << ";  // "
      << out_unit << "\n"
      << "motor.velocity_limit = " << float_literal(vlim) << ";  // rad/s\n";
  return out.str();
}

std::string moteus(const PidGains& g, const ExportContext& context) {
  const double r = per_rotation(context, "moteus");
  const InputQuantity q = input_kind(context.input_unit).quantity;
  // scale: N·m per model input unit; back_emf: the voltage model's ω term [in/(unit/s)].
  double scale = 1.0, back_emf = 0.0;
  bool convertible = false;
  std::ostringstream how;
  if (q == InputQuantity::kTorque) {
    convertible = true;
    how << "# the model is torque-driven (input " << context.input_unit
        << "): its gains are moteus' own, per revolution (x 2*pi per rad); no motor constant needed\n";
  } else if (q == InputQuantity::kCurrent) {
    convertible = known(context.torque_constant);
    if (convertible) {
      scale = context.torque_constant;
      how << "# the model is current-driven (input " << context.input_unit << "): torque = kt*current, kt = "
          << format_number(context.torque_constant) << " N*m/A (--torque-constant)\n";
    } else {
      how << "# moteus commands torque, but this model is current-driven and the torque constant is unknown: give\n"
             "# --torque-constant (N*m/A) for N*m gains. Below, the gains in the current model's terms (A/rev, A/(rev*s),\n"
             "# A/(rev/s), A), commented out: they are not moteus' units.\n";
    }
  } else {
    convertible = known(context.torque_constant) && known(context.resistance) && std::isfinite(context.plant_gain);
    if (convertible) {
      scale = context.torque_constant / context.resistance;
      back_emf = 1.0 / context.plant_gain;
      how << "# converted with kt = " << format_number(context.torque_constant) << " N*m/A and R = "
          << format_number(context.resistance) << " ohm: torque = (kt/R)*(u + omega/K), so kd gains the back-EMF term\n"
          << "# (kt/R)/K = " << format_number(scale * back_emf * r) << " N*m/(rev/s) (K = " << format_number(context.plant_gain)
          << " " << context.output_unit << "/(V*s)); the motor's current loop is assumed ideal\n";
    } else {
      how << "# moteus commands torque, but this model is voltage-driven and the torque constant and winding resistance are\n"
             "# unknown: give --torque-constant (N*m/A) and --resistance (ohm) for N*m gains (or identify the model with\n"
             "# current or torque as input: --input-unit A or Nm). Below, the gains in the voltage model's terms (V/rev,\n"
             "# V/(rev*s), V/(rev/s), V), commented out: they are not moteus' units.\n";
    }
    how << unknown_input_note(context, "#");
  }
  const double kp = scale * g.kp * r;
  const double ki = scale * g.ki * r;
  const double kd = scale * (g.kd + back_emf) * r;
  const double ilimit = scale * (std::isfinite(g.u_max) ? g.u_max : context.bus_voltage);
  std::ostringstream out;
  out << "# PID gains tuned by motortune for moteus (servo.pid_position: one PID to torque), per revolution:\n"
         "# kp N*m/rev, ki N*m/(rev*s), kd N*m/(rev/s), ilimit N*m (moteus_tool / tview console).\n"
      << form_notes(g, {"moteus", "#", DerivativeOn::kMeasurement, false, false,
                        "moteus clamps the integral to ilimit"})
      << how.str();
  const std::string prefix = convertible ? "" : "# ";
  if (context.feedforward) {
    out << feedforward_comment(*context.feedforward, context, "#") << "#   on moteus: feedforward_torque of the position command";
    if (convertible && scale != 1.0) out << " (times " << format_number(scale) << " for N*m)";
    out << "\n";
  }
  out << prefix << "conf set servo.pid_position.kp " << format_number(kp) << "\n"
      << prefix << "conf set servo.pid_position.ki " << format_number(ki) << "\n"
      << prefix << "conf set servo.pid_position.kd " << format_number(kd) << "\n"
      << prefix << "conf set servo.pid_position.ilimit " << format_number(ilimit) << "\n"
      << prefix << "conf write\n";
  return out.str();
}

}  // namespace motortune::io::detail
