// The exports (gain_export.hpp): for every target, the exported text is parsed back, the target's own
// recurrence — written here from the vendor's documented equations, not from motortune's code — runs it
// on the plant, and its response is compared with motortune's simulation of the tuned controller.
#include "motortune/io/gain_export.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "motortune/error.hpp"
#include "motortune/feedforward.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/metrics.hpp"
#include "motortune/presets.hpp"
#include "motortune/simulation.hpp"
#include "motortune/tune.hpp"
#include "support/cli_run.hpp"
#include "support/simplefoc.hpp"

namespace motortune {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = 2.0 * kPi;  // rad per rotation

// The lab plant (datasets/lab_plant.model.json: K 4.9, τ 0.085, Coulomb 0.3, 12 V) with a continuous
// sensor, so that a gain rounded to 9 digits in the text cannot flip a quantization level and the
// comparison measures the recurrences alone.
PlantModel lab_plant() {
  PlantModel p;
  p.K = 4.9;
  p.tau = 0.085;
  p.coulomb = 0.3;
  p.static_friction = 0.3;
  p.u_max = 12.0;
  return p;
}

// The number that follows `key` in `text` (after spaces, '=', '(' or '{'), e.g. "kP = 1.5;".
double number_after(const std::string& text, const std::string& key, std::size_t* end = nullptr) {
  const std::size_t at = text.find(key);
  EXPECT_NE(at, std::string::npos) << "'" << key << "' not in the export:\n" << text;
  if (at == std::string::npos) return std::nan("");
  std::size_t i = at + key.size();
  while (i < text.size() && (text[i] == ' ' || text[i] == '=' || text[i] == '(' || text[i] == '{')) ++i;
  char* stop = nullptr;
  const double x = std::strtod(text.c_str() + i, &stop);
  EXPECT_NE(stop, text.c_str() + i) << "no number after '" << key << "'";
  if (end != nullptr) *end = static_cast<std::size_t>(stop - text.c_str());
  return x;
}

// n comma-separated numbers after `key` ("pid(1.0, 2.0, 3.0)").
std::vector<double> numbers_after(const std::string& text, const std::string& key, int n) {
  std::vector<double> out;
  std::size_t end = 0;
  out.push_back(number_after(text, key, &end));
  for (int k = 1; k < n; ++k) {
    const std::size_t comma = text.find(',', end);
    char* stop = nullptr;
    out.push_back(std::strtod(text.c_str() + comma + 1, &stop));
    end = static_cast<std::size_t>(stop - text.c_str());
  }
  return out;
}

// The gains motortune tunes for a target: its preset, the lab spec, a small budget (the comparison
// needs realistic gains, not optimal ones).
PidGains tuned_for(Target target, const PlantModel& plant) {
  const TargetPreset& preset = target_preset(target);
  TuneSpec spec = apply_target(preset, TuneSpec{});
  spec.max_overshoot = 5.0;
  spec.max_settling_time = 0.3;
  TuneOptions options;
  options.max_evaluations = 120;
  options.baselines = false;
  return tune(target_plant(preset, plant), spec, options).gains;
}

constexpr double kDuration = 1.0;  // [s]: the step and its settling

// θ(t_k) of motortune's own closed loop (pid.hpp on the plant).
std::vector<double> motortune_response(const PlantModel& plant, const PidGains& gains, double step) {
  SimulationOptions options;
  options.duration = kDuration;
  return simulate_closed_loop(plant, gains, make_step(step), options).position;
}

// θ(t_k) of the plant under a controller u_k = controller(y_k), sampled every Ts.
template <typename Controller>
std::vector<double> vendor_response(const PlantModel& plant, double Ts, Controller controller) {
  SimulationOptions options;
  options.duration = kDuration;
  SampledPlant sampled(plant, Ts, options);
  std::vector<double> theta;
  const std::size_t n = static_cast<std::size_t>(std::floor(kDuration / Ts + 1e-9)) + 1;
  theta.reserve(n);
  // measure()/apply() one sample at a time (not run(), which keeps the state in registers), so that a
  // controller may read the true state (moteus' current loop supplies the back-EMF of the true ω).
  for (std::size_t k = 0; k < n; ++k) {
    const double y = sampled.measure();
    theta.push_back(sampled.state().position);
    sampled.apply(controller(y, sampled.state().position, sampled));
  }
  return theta;
}

double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0.0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) worst = std::max(worst, std::fabs(a[k] - b[k]));
  return worst;
}

double clamp(double v, double limit) { return std::max(-limit, std::min(limit, v)); }

io::ExportContext context_for(const PlantModel& plant) {
  io::ExportContext c;
  c.feedforward = plant_feedforward(plant);
  c.plant_gain = plant.K;
  return c;
}

// Tolerances on max |Δθ| over the 1 rad step [rad], each with its reason.
// Same recurrence, gains through 9-digit text: rounding only.
constexpr double kSameRecurrence = 1e-6;
// A first-sample derivative kick (the target's e_{−1} = 0) that the saturated output hides.
constexpr double kKickHidden = 1e-6;

TEST(GainExport, WpilibPidControllerReproducesTheTunedResponse) {
  const PlantModel plant = lab_plant();
  const PidGains g = tuned_for(Target::kWpilib, plant);
  ASSERT_EQ(g.derivative_on, DerivativeOn::kMeasurement);
  const std::string text = io::export_gains(g, io::ExportFormat::kWpilib, context_for(plant));
  const double kp = number_after(text, "double kP"), ki = number_after(text, "double kI"),
               kd = number_after(text, "double kD"), period = number_after(text, "double kPeriod"),
               vmax = number_after(text, "double kMaxVoltage");
  EXPECT_NEAR(number_after(text, "double kV"), 1.0 / plant.K, 1e-9);
  EXPECT_NE(text.find("setIntegratorRange(-kMaxVoltage, kMaxVoltage)"), std::string::npos);
  // edu.wpi.first.math.controller.PIDController (allwpilib): calculate(measurement, setpoint) calls
  // setSetpoint first, which recomputes the error with the previous measurement, so the derivative sees
  // the measurement's change only; integrator range ±kMaxVoltage; then the user's clamp of setVoltage.
  double measurement = 0.0, position_error = 0.0, total = 0.0;
  const auto wpilib = [&](double y, double, SampledPlant&) {
    position_error = 1.0 - measurement;  // setSetpoint(1.0)
    const double prev = position_error;  // calculate(y)
    measurement = y;
    position_error = 1.0 - y;
    const double velocity_error = (position_error - prev) / period;
    if (ki != 0.0) total = std::clamp(total + position_error * period, -vmax / ki, vmax / ki);
    return clamp(kp * position_error + ki * total + kd * velocity_error, vmax);
  };
  const double diff = max_difference(vendor_response(plant, period, wpilib), motortune_response(plant, g, 1.0));
  std::printf("wpilib: kp %g ki %g kd %g Ts %g: max |dtheta| %.3g rad\n", kp, ki, kd, period, diff);
  EXPECT_LT(diff, kSameRecurrence);
}

TEST(GainExport, Phoenix6SlotGainsInRotationsReproduceTheTunedResponse) {
  const PlantModel plant = target_plant(target_preset(Target::kCtrePhoenix6), lab_plant());
  const PidGains g = tuned_for(Target::kCtrePhoenix6, lab_plant());
  const std::string text = io::export_gains(g, io::ExportFormat::kCtrePhoenix6, context_for(plant));
  const double kP = number_after(text, "config.Slot0.kP"), kI = number_after(text, "config.Slot0.kI"),
               kD = number_after(text, "config.Slot0.kD"), peak = number_after(text, "PeakForwardVoltage");
  EXPECT_NEAR(number_after(text, "config.Slot0.kV"), kRad / plant.K, 1e-8);        // V/(rot/s)
  EXPECT_NEAR(number_after(text, "config.Slot0.kA"), kRad * plant.tau / plant.K, 1e-8);
  EXPECT_NEAR(number_after(text, "config.Slot0.kS"), plant.coulomb, 1e-12);
  // Phoenix 6 position loop at 1 kHz in rotations and seconds: kP·e + kI·∫e dt + kD·(v_target − v), the
  // velocity the position difference per period, the output clamped to the peak voltages.
  constexpr double T = 0.001;
  double integral = 0.0, previous = std::nan("");
  const auto talon = [&](double y, double, SampledPlant&) {
    const double rotations = y / kRad;
    if (std::isnan(previous)) previous = rotations;
    const double error = 1.0 / kRad - rotations;
    integral += error * T;
    const double velocity = (rotations - previous) / T;
    previous = rotations;
    return clamp(kP * error + kI * integral + kD * (0.0 - velocity), peak);
  };
  const double diff = max_difference(vendor_response(plant, T, talon), motortune_response(plant, g, 1.0));
  std::printf("phoenix6: max |dtheta| %.3g rad\n", diff);
  EXPECT_LT(diff, kSameRecurrence);
}

TEST(GainExport, RevSparkMaxNativeUnitsReproduceTheTunedResponse) {
  const PlantModel plant = lab_plant();
  const PidGains g = tuned_for(Target::kRevSparkMax, plant);
  const std::string text = io::export_gains(g, io::ExportFormat::kRevSparkMax, context_for(plant));
  const std::vector<double> pid = numbers_after(text, "config.closedLoop.pid", 3);
  const std::vector<double> range = numbers_after(text, ".outputRange", 2);
  EXPECT_NEAR(number_after(text, "pid.setI"), pid[1], 1e-12);
  // REV closed loop, 1 ms: e in rotations, iAccum += e each period, output = p·e + i·iAccum + d·(e − e_prev)
  // (e_prev = 0 before the first period), duty clamped to outputRange, times the 12 V bus.
  double accumulator = 0.0, previous_error = 0.0;
  const auto spark = [&](double y, double, SampledPlant&) {
    const double error = (1.0 - y) / kRad;
    accumulator += error;
    const double duty = pid[0] * error + pid[1] * accumulator + pid[2] * (error - previous_error);
    previous_error = error;
    return 12.0 * std::max(range[0], std::min(range[1], duty));
  };
  const double diff = max_difference(vendor_response(plant, 0.001, spark), motortune_response(plant, g, 1.0));
  std::printf("rev: p %g i %g d %g: max |dtheta| %.3g rad\n", pid[0], pid[1], pid[2], diff);
  EXPECT_LT(diff, kKickHidden);
}

TEST(GainExport, RosControlToolboxReproducesTheTunedResponse) {
  const PlantModel plant = lab_plant();
  const PidGains g = tuned_for(Target::kRos2, plant);
  ASSERT_EQ(g.anti_windup, AntiWindup::kClamping);
  const std::string text = io::export_gains(g, io::ExportFormat::kRos2Yaml, context_for(plant));
  const double p = number_after(text, "  p:"), i = number_after(text, "  i:"), d = number_after(text, "  d:"),
               umax = number_after(text, "u_clamp_max:");
  EXPECT_NE(text.find("antiwindup_strategy: conditional_integration"), std::string::npos);
  // control_toolbox Pid::compute_command: i_term += i·dt·e unless the output is saturated and e drives
  // it further (conditional integration); d·(e − e_last)/dt with e_last = 0 at the start.
  const double dt = g.Ts;
  double i_term = 0.0, last = 0.0;
  const auto ros = [&](double y, double, SampledPlant&) {
    const double e = 1.0 - y;
    const double derivative = d * (e - last) / dt;
    last = e;
    const double candidate = i_term + i * dt * e;
    const double unclamped = p * e + candidate + derivative;
    if (std::fabs(unclamped) <= umax || (unclamped > 0.0) != (e > 0.0)) {
      i_term = candidate;
      return clamp(unclamped, umax);
    }
    return clamp(p * e + i_term + derivative, umax);  // integration skipped
  };
  const double diff = max_difference(vendor_response(plant, dt, ros), motortune_response(plant, g, 1.0));
  std::printf("ros2: max |dtheta| %.3g rad\n", diff);
  // control_toolbox differentiates the error from e_last = 0: one sample of d·e_0/dt that motortune's
  // derivative on error (s_{-1} := s_0) does not have; here unsaturated, so it moves the response a little.
  constexpr double kFirstSampleKick = 1e-3;
  EXPECT_LT(diff, kFirstSampleKick);
}

TEST(GainExport, ArduinoPidV1ReproducesTheTunedResponse) {
  const PlantModel plant = lab_plant();
  const PidGains g = tuned_for(Target::kArduino, plant);
  const std::string text = io::export_gains(g, io::ExportFormat::kArduino, context_for(plant));
  const double Kp = number_after(text, "double Kp"), Ki = number_after(text, "double Ki"),
               Kd = number_after(text, "double Kd"), ms = number_after(text, "SetSampleTime");
  const std::vector<double> limits = numbers_after(text, "SetOutputLimits", 2);
  // PID_v1.cpp: SetSampleTime scales ki = Ki·Ts, kd = Kd/Ts; Compute(): outputSum += ki·e, clamped to
  // the limits; output = kp·e + outputSum − kd·(input − lastInput), clamped; Initialize() sets
  // lastInput = the first input (no kick). Output in counts, 255 = 12 V.
  const double Ts = ms / 1000.0, ki = Ki * Ts, kd = Kd / Ts;
  double sum = 0.0, last_input = std::nan("");
  const auto pid_v1 = [&](double input, double, SampledPlant&) {
    if (std::isnan(last_input)) last_input = input;
    const double error = 1.0 - input;
    sum = std::max(limits[0], std::min(limits[1], sum + ki * error));
    const double output = std::max(limits[0], std::min(limits[1], Kp * error + sum - kd * (input - last_input)));
    last_input = input;
    return output * 12.0 / 255.0;
  };
  const double diff = max_difference(vendor_response(plant, Ts, pid_v1), motortune_response(plant, g, 1.0));
  std::printf("arduino: max |dtheta| %.3g rad\n", diff);
  EXPECT_LT(diff, kSameRecurrence);
}

TEST(GainExport, CHeaderRecurrenceReproducesTheTunedResponse) {
  const PlantModel plant = lab_plant();
  TuneSpec spec;
  spec.max_settling_time = 0.3;
  TuneOptions options;
  options.max_evaluations = 120;
  options.baselines = false;
  const PidGains g = tune(plant, spec, options).gains;
  const std::string text = io::export_gains(g, io::ExportFormat::kCHeader);
  const double kp = number_after(text, "MOTORTUNE_KP"), ki_ts = number_after(text, "MOTORTUNE_KI_TS"),
               pole = number_after(text, "MOTORTUNE_D_POLE"), dgain = number_after(text, "MOTORTUNE_D_GAIN"),
               b = number_after(text, "MOTORTUNE_SETPOINT_WEIGHT"), umax = number_after(text, "MOTORTUNE_U_MAX"),
               Ts = number_after(text, "MOTORTUNE_TS ");
  ASSERT_NE(text.find("MOTORTUNE_ANTI_WINDUP_CLAMPING"), std::string::npos);
  // The header's own comment: I += ki·Ts·e (held while saturated further), D = pole·D + gain·(s − s_prev),
  // s = −y, s_prev = s_0 at the first sample.
  double I = 0.0, D = 0.0, s_prev = std::nan("");
  const auto firmware = [&](double y, double, SampledPlant&) {
    const double e = 1.0 - y, s = -y;
    if (std::isnan(s_prev)) s_prev = s;
    D = pole * D + dgain * (s - s_prev);
    s_prev = s;
    const double candidate = I + ki_ts * e;
    const double unclamped = kp * (b * 1.0 - y) + candidate + D;
    if (std::fabs(unclamped) <= umax || (unclamped > 0.0) != (e > 0.0)) {
      I = candidate;
      return clamp(unclamped, umax);
    }
    return clamp(kp * (b * 1.0 - y) + I + D, umax);
  };
  const double diff = max_difference(vendor_response(plant, Ts, firmware), motortune_response(plant, g, 1.0));
  std::printf("c-header: max |dtheta| %.3g rad\n", diff);
  EXPECT_LT(diff, kSameRecurrence);
}

// SimpleFOC's PIDController and LowPassFilter, as the cascade tests re-wrote them from its source.
using FocPid = test_support::SimpleFocPid;
using FocLpf = test_support::SimpleFocLpf;

// The motor.* assignments of a SimpleFOC export, as SimpleFOC's angle mode runs them (BLDCMotor::move:
// velocity = LPF((θ − θ_prev)/Ts); P_angle(r − θ) clamped to velocity_limit; Uq = PID_velocity(v_sp − v)).
struct SimpleFoc {
  FocPid angle, velocity;
  FocLpf lpf;
  double velocity_limit = 0, Ts = 0.001, previous = std::nan("");
  bool current_mode = false;  // TorqueControlType::foc_current: the output is a current set point [A]
  explicit SimpleFoc(const std::string& text, double ts) : Ts(ts) {
    angle.P = number_after(text, "motor.P_angle.P");
    angle.I = number_after(text, "motor.P_angle.I");
    angle.D = number_after(text, "motor.P_angle.D");
    angle.output_ramp = number_after(text, "motor.P_angle.output_ramp");
    velocity.P = number_after(text, "motor.PID_velocity.P");
    velocity.I = number_after(text, "motor.PID_velocity.I");
    velocity.D = number_after(text, "motor.PID_velocity.D");
    velocity.output_ramp = number_after(text, "motor.PID_velocity.output_ramp");
    lpf.Tf = number_after(text, "motor.LPF_velocity.Tf");
    velocity_limit = number_after(text, "motor.velocity_limit");
    // BLDCMotor::init: PID_velocity.limit = current_limit when the torque control is a current loop,
    // voltage_limit with voltage control (no phase resistance set); P_angle.limit = velocity_limit.
    current_mode = text.find("TorqueControlType::foc_current") != std::string::npos;
    velocity.limit = number_after(text, current_mode ? "motor.current_limit =" : "motor.voltage_limit =");
    angle.limit = velocity_limit;
  }
  double operator()(double target, double shaft_angle) {
    if (std::isnan(previous)) previous = shaft_angle;
    const double shaft_velocity = lpf((shaft_angle - previous) / Ts, Ts);
    previous = shaft_angle;
    const double setpoint = clamp(angle(target - shaft_angle, Ts), velocity_limit);
    return velocity(setpoint - shaft_velocity, Ts);
  }
};

TEST(GainExport, SimpleFocAngleModeReproducesTheTunedResponse) {
  const PlantModel plant = lab_plant();
  const PidGains g = tuned_for(Target::kSimpleFoc, plant);
  ASSERT_GT(g.Tf, 0.0);
  const std::string text = io::export_gains(g, io::ExportFormat::kSimpleFoc, context_for(plant));
  SimpleFoc foc(text, g.Ts);
  const auto run = [&](double y, double, SampledPlant&) { return foc(1.0, y); };
  const double diff = max_difference(vendor_response(plant, g.Ts, run), motortune_response(plant, g, 1.0));
  std::printf("simplefoc: P_angle %g/%g, PID_velocity.P %g, Tf %g: max |dtheta| %.3g rad\n", foc.angle.P,
              foc.angle.I, foc.velocity.P, foc.lpf.Tf, diff);
  // SimpleFOC integrates by Tustin's rule (half a sample's e lag, and half the first sample's e):
  // a difference of order ki·Ts·e/kp over the step.
  constexpr double kTustinVsBackwardEuler = 1e-4;
  EXPECT_LT(diff, kTustinVsBackwardEuler);
}

// The number after `key`, or NaN when the export does not set it.
double optional_number_after(const std::string& text, const std::string& key) {
  return text.find(key) == std::string::npos ? std::nan("") : number_after(text, key);
}

// ODrive v0.5 controller.cpp (pos_gain → vel_gain/vel_integrator_gain, integrator decaying while the
// torque is limited) on encoder.cpp's PLL position/velocity estimate, in turns. The torque is limited to
// min(motor.config.torque_lim, current_lim·torque_constant) (motor.cpp's max_available_torque); the
// motor's current loop makes current = torque/torque_constant. `motor_kt` is the motor's own torque
// constant, in force where the export leaves motor.config.torque_constant alone.
struct Odrive {
  double pos_gain, vel_gain, vel_i, vel_limit, torque_limit, torque_constant, bandwidth, dt;
  double pos_estimate = 0.0, vel_estimate = 0.0, integrator = 0.0;
  Odrive(const std::string& text, double Ts, double motor_kt) : dt(Ts) {
    pos_gain = number_after(text, "config.pos_gain");
    vel_gain = number_after(text, "config.vel_gain");
    vel_i = number_after(text, "config.vel_integrator_gain");
    vel_limit = number_after(text, "config.vel_limit");
    bandwidth = number_after(text, "encoder.config.bandwidth");
    torque_constant = optional_number_after(text, "axis0.motor.config.torque_constant");
    if (std::isnan(torque_constant)) torque_constant = motor_kt;
    double torque_lim = optional_number_after(text, "axis0.motor.config.torque_lim"),
           current_lim = optional_number_after(text, "axis0.motor.config.current_lim");
    if (std::isnan(torque_lim)) torque_lim = INFINITY;
    if (std::isnan(current_lim)) current_lim = INFINITY;
    torque_limit = std::min(torque_lim, current_lim * torque_constant);
  }
  // The current set point of the motor's current loop (a voltage in gimbal mode) for a measured angle [rad].
  double current(double y, double goal_rad) {
    const double pll_kp = 2.0 * bandwidth, pll_ki = 0.25 * pll_kp * pll_kp;
    const double turns = y / kRad;
    pos_estimate += dt * vel_estimate;
    const double delta = turns - pos_estimate;
    pos_estimate += dt * pll_kp * delta;
    vel_estimate += dt * pll_ki * delta;
    const double vel_des = clamp(pos_gain * (goal_rad / kRad - pos_estimate), vel_limit);
    const double v_err = vel_des - vel_estimate;
    double torque = vel_gain * v_err + integrator;
    const bool limited = std::fabs(torque) > torque_limit;
    torque = clamp(torque, torque_limit);
    if (limited) integrator *= 0.99;
    else integrator += vel_i * dt * v_err;
    return torque / torque_constant;
  }
};

// max |Δθ| between ODrive on `plant` and motortune's simulation of `g` with the export's set-point weight b
// (ODrive's position loop is P only, so the reference enters weighted). `input_per_current` turns the
// motor's current into the model's input: 1 for a current model (or gimbal volts), the motor's kt for a
// torque model. A 0.1 rad step keeps the torque below its limit.
double odrive_difference(const PlantModel& plant, const PidGains& g, const std::string& text, double motor_kt,
                         double input_per_current, const char* label) {
  Odrive odrive(text, g.Ts, motor_kt);
  const double step = 0.1;
  const auto run = [&](double y, double, SampledPlant&) { return input_per_current * odrive.current(y, step); };
  PidGains weighted = g;
  weighted.setpoint_weight = number_after(text, "set-point weight b");
  const double diff = max_difference(vendor_response(plant, g.Ts, run), motortune_response(plant, weighted, step));
  std::printf("odrive %s: pos_gain %g vel_gain %g vel_integrator_gain %g b %g: max |dtheta| %.3g rad\n", label,
              odrive.pos_gain, odrive.vel_gain, odrive.vel_i, weighted.setpoint_weight, diff);
  return diff;
}

// The PLL's estimate lags the position by a fraction of a millisecond at this bandwidth.
constexpr double kPllLag = 0.02 * 0.1;  // 2 % of the 0.1 rad step

TEST(GainExport, OdriveCascadeReproducesTheFeedbackOfTheTunedPid) {
  // A voltage model: gimbal mode, torque_constant 1, so the "current" ODrive commands is volts.
  const PlantModel plant = lab_plant();
  const PidGains g = tuned_for(Target::kOdrive, plant);
  const std::string text = io::export_gains(g, io::ExportFormat::kOdrive, context_for(plant));
  ASSERT_NE(text.find("MOTOR_TYPE_GIMBAL"), std::string::npos);
  EXPECT_LT(odrive_difference(plant, g, text, 1.0, 1.0, "V"), kPllLag);
}

// moteus servo.pid_position per revolution in N·m: kp·e + ∫ki·e clamped to ilimit + kd·(0 − v), v the
// difference quotient of the position [rev].
struct Moteus {
  double kp, ki, kd, ilimit, Ts;
  double integral = 0.0, previous = std::nan("");
  Moteus(const std::string& text, double ts)
      : kp(number_after(text, "\nconf set servo.pid_position.kp")), ki(number_after(text, "\nconf set servo.pid_position.ki")),
        kd(number_after(text, "\nconf set servo.pid_position.kd")),
        ilimit(number_after(text, "\nconf set servo.pid_position.ilimit")), Ts(ts) {}
  double torque(double y, double goal_rad) {
    const double rev = y / kRad;
    if (std::isnan(previous)) previous = rev;
    const double velocity = (rev - previous) / Ts;
    previous = rev;
    const double error = goal_rad / kRad - rev;
    integral = clamp(integral + ki * error * Ts, ilimit);
    return kp * error + integral + kd * (0.0 - velocity);
  }
};

TEST(GainExport, MoteusTorqueGainsOnACurrentLoopReproduceTheVoltageLoop) {
  // moteus' torque made by an ideal current loop on the voltage plant: u = R·(torque/kt) + ω/K (the
  // back-EMF the current loop supplies). With the export's back-EMF term in kd this is the tuned voltage
  // loop again.
  const PlantModel plant = lab_plant();
  const PidGains g = tuned_for(Target::kMoteus, plant);
  io::ExportContext context = context_for(plant);
  context.torque_constant = 0.05;
  context.resistance = 1.2;
  const std::string text = io::export_gains(g, io::ExportFormat::kMoteus, context);
  Moteus moteus(text, g.Ts);
  const auto run = [&](double y, double, SampledPlant& sampled) {
    const double torque = moteus.torque(y, 1.0);
    return clamp(context.resistance * torque / context.torque_constant + sampled.state().velocity / plant.K, 12.0);
  };
  const double diff = max_difference(vendor_response(plant, g.Ts, run), motortune_response(plant, g, 1.0));
  std::printf("moteus: kp %g ki %g kd %g Nm/rev: max |dtheta| %.3g rad\n", moteus.kp, moteus.ki, moteus.kd, diff);
  // The back-EMF the current loop supplies follows the true ω(t_k), the controller's term the difference
  // quotient: they differ by the velocity's change over half a sample.
  constexpr double kBackEmfSampling = 1e-4;
  EXPECT_LT(diff, kBackEmfSampling);
}

TEST(GainExport, MoteusWithoutATorqueConstantSaysWhatIsMissing) {
  const PlantModel plant = lab_plant();
  PidGains g;
  g.kp = 20.0;
  g.kd = 0.5;
  g.u_max = 12.0;
  const std::string text = io::export_gains(g, io::ExportFormat::kMoteus, context_for(plant));
  EXPECT_NE(text.find("--torque-constant"), std::string::npos);
  EXPECT_NE(text.find("--resistance"), std::string::npos);
  EXPECT_NE(text.find("# conf set servo.pid_position.kp"), std::string::npos);  // commented out: not N·m
  EXPECT_EQ(text.find("\nconf set"), std::string::npos);
}

// ---- Current- and torque-input models (issue #13 item 5) ------------------------------------------------

// The lab plant driven by a current or a torque: the same dynamics with the input in c units per lab
// volt (c = 0.5 A/V: a current drive; 0.05 N·m/V: a torque drive): K/c, friction and u_max × c.
PlantModel scaled_lab_plant(double c) {
  PlantModel p = lab_plant();
  p.K /= c;
  p.coulomb *= c;
  p.static_friction *= c;
  p.u_max *= c;
  return p;
}
constexpr double kAmpsPerVolt = 0.5, kNewtonMetresPerVolt = 0.05;
constexpr double kMotorKt = 0.08;  // [N·m/A]: the torque constant of the motor in these tests

io::ExportContext context_in(const PlantModel& plant, const char* input_unit, double torque_constant = std::nan("")) {
  io::ExportContext c = context_for(plant);
  c.input_unit = input_unit;
  c.torque_constant = torque_constant;
  return c;
}

// SimpleFOC integrates by Tustin's rule (half a sample's e lag, and half the first sample's e): a
// difference of order ki·Ts·e/kp over the step.
constexpr double kTustinVsBackwardEuler = 1e-4;

TEST(GainExport, OdriveTorqueModelWritesNewtonMetreGainsWithoutAVoltAssumption) {
  const PlantModel plant = scaled_lab_plant(kNewtonMetresPerVolt);  // input N·m
  const PidGains g = tuned_for(Target::kOdrive, plant);
  const std::string text = io::export_gains(g, io::ExportFormat::kOdrive, context_in(plant, "Nm"));
  EXPECT_EQ(text.find("GIMBAL"), std::string::npos) << text;
  EXPECT_EQ(text.find("motor.config.torque_constant ="), std::string::npos);  // the motor's own kt stays
  EXPECT_NEAR(number_after(text, "axis0.motor.config.torque_lim"), plant.u_max, 1e-9);
  // ODrive's current is torque/kt; the motor makes kt·current: the model's input is ODrive's torque.
  EXPECT_LT(odrive_difference(plant, g, text, kMotorKt, kMotorKt, "N*m"), kPllLag);
}

TEST(GainExport, OdriveCurrentModelUsesTheTorqueConstantOrTheCurrentForm) {
  const PlantModel plant = scaled_lab_plant(kAmpsPerVolt);  // input A
  const PidGains g = tuned_for(Target::kOdrive, plant);
  // With --torque-constant: N·m gains, torque_constant = kt, so ODrive's current torque/kt is the model's.
  const std::string torque_form = io::export_gains(g, io::ExportFormat::kOdrive, context_in(plant, "A", kMotorKt));
  EXPECT_NEAR(number_after(torque_form, "axis0.motor.config.torque_constant"), kMotorKt, 1e-12);
  EXPECT_NEAR(number_after(torque_form, "axis0.motor.config.current_lim"), plant.u_max, 1e-9);
  EXPECT_LT(odrive_difference(plant, g, torque_form, kMotorKt, 1.0, "A, kt given"), kPllLag);
  // Without: the current form, torque_constant 1 (ODrive's torque is amps), gains 1/kt of the above.
  const std::string current_form = io::export_gains(g, io::ExportFormat::kOdrive, context_in(plant, "A"));
  EXPECT_EQ(number_after(current_form, "axis0.motor.config.torque_constant"), 1.0);
  EXPECT_NEAR(number_after(torque_form, "config.vel_gain"), kMotorKt * number_after(current_form, "config.vel_gain"),
              1e-8 * number_after(torque_form, "config.vel_gain"));
  EXPECT_LT(odrive_difference(plant, g, current_form, kMotorKt, 1.0, "A, current form"), kPllLag);
  EXPECT_EQ(current_form.find("GIMBAL"), std::string::npos);
}

TEST(GainExport, MoteusTorqueAndCurrentModelsNeedNoVoltConversion) {
  // A torque model: moteus' PID output is the model's input; no --torque-constant, no --resistance.
  const PlantModel torque_plant = scaled_lab_plant(kNewtonMetresPerVolt);
  const PidGains gt = tuned_for(Target::kMoteus, torque_plant);
  const std::string nm = io::export_gains(gt, io::ExportFormat::kMoteus, context_in(torque_plant, "Nm"));
  EXPECT_EQ(nm.find("# conf set"), std::string::npos) << nm;
  EXPECT_NEAR(number_after(nm, "\nconf set servo.pid_position.ilimit"), torque_plant.u_max, 1e-9);
  Moteus on_torque(nm, gt.Ts);
  const auto torque_run = [&](double y, double, SampledPlant&) { return on_torque.torque(y, 1.0); };
  const double torque_diff =
      max_difference(vendor_response(torque_plant, gt.Ts, torque_run), motortune_response(torque_plant, gt, 1.0));
  // A current model and the motor's kt: moteus' current loop makes current = torque/kt.
  const PlantModel current_plant = scaled_lab_plant(kAmpsPerVolt);
  const PidGains gc = tuned_for(Target::kMoteus, current_plant);
  const std::string a = io::export_gains(gc, io::ExportFormat::kMoteus, context_in(current_plant, "A", kMotorKt));
  EXPECT_EQ(a.find("# conf set"), std::string::npos) << a;
  Moteus on_current(a, gc.Ts);
  const auto current_run = [&](double y, double, SampledPlant&) { return on_current.torque(y, 1.0) / kMotorKt; };
  const double current_diff =
      max_difference(vendor_response(current_plant, gc.Ts, current_run), motortune_response(current_plant, gc, 1.0));
  std::printf("moteus N*m model: kp %g Nm/rev, max |dtheta| %.3g rad; A model (kt %g): kp %g Nm/rev, max |dtheta| %.3g rad\n",
              on_torque.kp, torque_diff, kMotorKt, on_current.kp, current_diff);
  EXPECT_LT(torque_diff, kSameRecurrence);
  EXPECT_LT(current_diff, kSameRecurrence);
  // A current model without the torque constant: commented out, and the file names the missing flag.
  const std::string missing = io::export_gains(gc, io::ExportFormat::kMoteus, context_in(current_plant, "A"));
  EXPECT_NE(missing.find("# conf set servo.pid_position.kp"), std::string::npos);
  EXPECT_NE(missing.find("--torque-constant"), std::string::npos);
  EXPECT_EQ(missing.find("--resistance"), std::string::npos) << missing;
}

TEST(GainExport, SimpleFocCurrentModeFromACurrentOrTorqueModel) {
  const PlantModel current_plant = scaled_lab_plant(kAmpsPerVolt);
  const PidGains gc = tuned_for(Target::kSimpleFoc, current_plant);
  const std::string text = io::export_gains(gc, io::ExportFormat::kSimpleFoc, context_in(current_plant, "A"));
  EXPECT_EQ(text, io::export_gains(gc, io::ExportFormat::kSimpleFocCurrent, context_in(current_plant, "A")));
  EXPECT_EQ(text.find("voltage_limit ="), std::string::npos) << text;
  SimpleFoc foc(text, gc.Ts);
  ASSERT_TRUE(foc.current_mode);
  EXPECT_NEAR(foc.velocity.limit, current_plant.u_max, 1e-6);
  const auto current_run = [&](double y, double, SampledPlant&) { return foc(1.0, y); };  // the current set point
  const double current_diff =
      max_difference(vendor_response(current_plant, gc.Ts, current_run), motortune_response(current_plant, gc, 1.0));
  // A torque model with the motor's kt: SimpleFOC's current set point, times kt, is the model's torque.
  const PlantModel torque_plant = scaled_lab_plant(kNewtonMetresPerVolt);
  const PidGains gt = tuned_for(Target::kSimpleFoc, torque_plant);
  SimpleFoc foc_nm(io::export_gains(gt, io::ExportFormat::kSimpleFoc, context_in(torque_plant, "Nm", kMotorKt)), gt.Ts);
  ASSERT_TRUE(foc_nm.current_mode);
  const auto torque_run = [&](double y, double, SampledPlant&) { return kMotorKt * foc_nm(1.0, y); };
  const double torque_diff =
      max_difference(vendor_response(torque_plant, gt.Ts, torque_run), motortune_response(torque_plant, gt, 1.0));
  std::printf("simplefoc current mode: A model PID_velocity.P %g A/(rad/s), max |dtheta| %.3g rad; N*m model "
              "(kt %g) PID_velocity.P %g A/(rad/s), max |dtheta| %.3g rad\n",
              foc.velocity.P, current_diff, kMotorKt, foc_nm.velocity.P, torque_diff);
  EXPECT_LT(current_diff, kTustinVsBackwardEuler);
  EXPECT_LT(torque_diff, kTustinVsBackwardEuler);
}

// The message of the InvalidArgument `f` throws, or "" (with a failure) when it throws none.
template <typename F>
std::string refusal(F f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InvalidArgument";
  return "";
}

TEST(GainExport, VoltTargetsRefuseCurrentAndTorqueModelsAndCurrentModeAVoltageModel) {
  PidGains g;
  g.kp = 1.0;
  g.kd = 0.05;
  g.u_max = 5.0;
  const PlantModel plant = lab_plant();
  for (const char* unit : {"A", "Nm", "N*m"})
    for (const io::ExportFormat f : {io::ExportFormat::kWpilib, io::ExportFormat::kCtrePhoenix6,
                                     io::ExportFormat::kRevSparkMax, io::ExportFormat::kArduino}) {
      const std::string message = refusal([&] { (void)io::export_gains(g, f, context_in(plant, unit)); });
      EXPECT_NE(message.find(std::string("input unit is '") + unit + "'"), std::string::npos) << message;
      EXPECT_NE(message.find("odrive, moteus or simplefoc"), std::string::npos) << message;
      EXPECT_NE(message.find("--input-unit V"), std::string::npos) << message;
    }
  const std::string volts = refusal(
      [&] { (void)io::export_gains(g, io::ExportFormat::kSimpleFocCurrent, context_in(plant, "V")); });
  EXPECT_NE(volts.find("simplefoc-current: the model's input unit is 'V'"), std::string::npos) << volts;
  EXPECT_NE(volts.find("--input-unit A"), std::string::npos) << volts;
  const std::string no_kt =
      refusal([&] { (void)io::export_gains(g, io::ExportFormat::kSimpleFoc, context_in(plant, "Nm")); });
  EXPECT_NE(no_kt.find("--torque-constant"), std::string::npos) << no_kt;
  // The unit-agnostic exports take any input; an unknown unit is taken as volts, and said so.
  for (const io::ExportFormat f : {io::ExportFormat::kCHeader, io::ExportFormat::kRos2Yaml, io::ExportFormat::kJson})
    EXPECT_FALSE(io::export_gains(g, f, context_in(plant, "A")).empty());
  EXPECT_NE(io::export_gains(g, io::ExportFormat::kWpilib, context_in(plant, "%")).find("'%' is not V, A or N*m"),
            std::string::npos);
}

TEST(GainExport, InputKindNamesVoltsAmpsAndNewtonMetres) {
  EXPECT_EQ(io::input_kind("V").quantity, io::InputQuantity::kVoltage);
  EXPECT_EQ(io::input_kind("volts").quantity, io::InputQuantity::kVoltage);
  EXPECT_EQ(io::input_kind("A").quantity, io::InputQuantity::kCurrent);
  EXPECT_EQ(io::input_kind("amps").quantity, io::InputQuantity::kCurrent);
  for (const char* torque : {"Nm", "N*m", "N.m", "N-m", "N·m"}) {
    EXPECT_EQ(io::input_kind(torque).quantity, io::InputQuantity::kTorque) << torque;
    EXPECT_STREQ(io::input_kind(torque).canonical, "N*m");
  }
  // Scaled units are not converted: they are another unit (taken as volts by the exports, with a note).
  for (const char* other : {"mA", "%", "duty", "v", ""}) EXPECT_EQ(io::input_kind(other).quantity, io::InputQuantity::kOther);
}

TEST(GainExport, PerRotationTargetsRefuseAnUnknownUnit) {
  PidGains g;
  g.kp = 1.0;
  io::ExportContext context;
  context.output_unit = "in";
  for (const io::ExportFormat f : {io::ExportFormat::kCtrePhoenix6, io::ExportFormat::kRevSparkMax,
                                   io::ExportFormat::kOdrive, io::ExportFormat::kSimpleFoc, io::ExportFormat::kMoteus}) {
    try {
      (void)io::export_gains(g, f, context);
      ADD_FAILURE() << "no error";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("'in'"), std::string::npos) << e.what();
    }
  }
  EXPECT_DOUBLE_EQ(io::units_per_rotation("deg"), 360.0);
  EXPECT_DOUBLE_EQ(io::units_per_rotation("turn"), 1.0);
  context.output_unit = "deg";  // per rotation: 360 × the per-degree gain
  const std::string text = io::export_gains(g, io::ExportFormat::kCtrePhoenix6, context);
  EXPECT_NEAR(number_after(text, "config.Slot0.kP"), 360.0, 1e-9);
}

TEST(GainExport, FeedforwardJsonStatesItsConvention) {
  PlantModel p = lab_plant();
  const nlohmann::json j = io::feedforward_to_json(plant_feedforward(p, {"K"}, {0.05}, {}), "V", "rad");
  EXPECT_DOUBLE_EQ(j["kS"].get<double>(), 0.3);
  EXPECT_DOUBLE_EQ(j["kV"].get<double>(), 1.0 / 4.9);
  EXPECT_DOUBLE_EQ(j["kA"].get<double>(), 0.085 / 4.9);
  EXPECT_TRUE(j["stddev"]["kA"].is_null());
  EXPECT_NEAR(j["stddev"]["kV"].get<double>(), 0.05 / (4.9 * 4.9), 1e-15);
  EXPECT_NE(j["convention"].get<std::string>().find("before the output clamp"), std::string::npos);
  EXPECT_EQ(j["units"]["kA"], "V*s^2/rad");
}

// The command line: every export name writes a non-empty file, and gains.json carries the feedforward.
struct GainExportCli : ::testing::Test {
  std::filesystem::path dir = testing::scratch_dir("gain_export");
  std::string path(const std::string& name) const { return (dir / name).string(); }
  const std::string model = std::string(MOTORTUNE_SOURCE_DIR) + "/datasets/lab_plant.model.json";
};

TEST_F(GainExportCli, EveryExportNameWritesAFileAndGainsCarryTheFeedforward) {
  for (const char* name : {"wpilib", "ctre-phoenix6", "rev-sparkmax", "odrive", "simplefoc", "moteus", "ros2-yaml",
                           "c-header", "arduino", "json"}) {
    const std::string file = path(std::string("export_") + name);
    const auto r = testing::run_cli("tune '" + model + "' --max-evaluations 60 -q -o '" + path("gains.json") +
                                    "' --export " + name + " --export-file '" + file + "'");
    EXPECT_EQ(r.exit_code == 0 || r.exit_code == 3, true) << name << ": " << r.err;
    EXPECT_GT(testing::slurp(file).size(), 100u) << name;
  }
  const nlohmann::json gains = nlohmann::json::parse(testing::slurp(path("gains.json")));
  // The model has K 4.9, τ 0.085, Coulomb 0.3: kS, kV, kA within 0.5 % of the closed form (issue #13).
  EXPECT_NEAR(gains["feedforward"]["kS"].get<double>(), 0.3, 0.005 * 0.3);
  EXPECT_NEAR(gains["feedforward"]["kV"].get<double>(), 1.0 / 4.9, 0.005 / 4.9);
  EXPECT_NEAR(gains["feedforward"]["kA"].get<double>(), 0.085 / 4.9, 0.005 * 0.085 / 4.9);
  const auto bad = testing::run_cli("tune '" + model + "' --export vesc");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("simplefoc"), std::string::npos) << bad.err;
}

TEST_F(GainExportCli, CurrentModelExportsToTheDrivesAndIsRefusedByVoltTargets) {
  // The lab plant as a current drive (K 9.8 rad/(A*s), Coulomb 0.15 A, 6 A limit), as identify
  // --input-unit A writes it.
  const std::string current_model = path("current.model.json");
  testing::write_text(current_model, R"({"format": "motortune.model/1",
    "plant": {"K": 9.8, "tau": 0.085, "coulomb": 0.15, "static": 0.15, "u_max": 6},
    "units": {"input": "A", "output": "rad", "time": "s"}})");
  const std::string quick = "tune '" + current_model + "' --max-evaluations 60 -q ";
  const auto foc = testing::run_cli(quick + "--target simplefoc -o '" + path("current_gains.json") +
                                    "' --export simplefoc --export-file '" + path("foc.h") + "'");
  ASSERT_TRUE(foc.exit_code == 0 || foc.exit_code == 3) << foc.err;
  EXPECT_NE(testing::slurp(path("foc.h")).find("TorqueControlType::foc_current"), std::string::npos);
  const nlohmann::json gains = nlohmann::json::parse(testing::slurp(path("current_gains.json")));
  EXPECT_EQ(gains["feedforward"]["units"]["kS"], "A");
  EXPECT_EQ(gains["feedforward"]["units"]["kV"], "A*s/rad");
  const auto odrive = testing::run_cli(quick + "--export odrive --torque-constant 0.08 --resistance 1.2 --export-file '" +
                                       path("odrive.txt") + "'");
  ASSERT_TRUE(odrive.exit_code == 0 || odrive.exit_code == 3) << odrive.err;
  EXPECT_NE(odrive.err.find("note: --resistance is not used: the model's input is 'A'"), std::string::npos) << odrive.err;
  EXPECT_NE(testing::slurp(path("odrive.txt")).find("motor.config.torque_constant = 0.08"), std::string::npos);
  const auto wpilib = testing::run_cli(quick + "--export wpilib --export-file '" + path("wpilib.java") + "'");
  EXPECT_EQ(wpilib.exit_code, 2);
  EXPECT_NE(wpilib.err.find("--export wpilib: the model's input unit is 'A'"), std::string::npos) << wpilib.err;
  EXPECT_FALSE(std::filesystem::exists(path("wpilib.java")));
}

TEST_F(GainExportCli, SimpleFocTargetMeetsTheSpecThroughSimpleFocsRecurrence) {
  // Issue #13's check: tune --target simplefoc, export, run SimpleFOC's angle mode on the plant with a
  // 4096-count encoder: ≤ 7 % overshoot, settled within 0.35 s, |sse| ≤ 0.01 rad.
  const std::string file = path("foc.h");
  const auto r = testing::run_cli("tune '" + model + "' --target simplefoc --sample-time 0.001 --max-overshoot 5 "
                                  "--max-settling-time 0.3 -q --export simplefoc --export-file '" + file + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  PlantModel plant = io::read_model_file(model).plant;
  plant.counts_per_unit = 4096.0 / kRad;
  SimpleFoc foc(testing::slurp(file), 0.001);
  std::vector<double> time, reference, theta;
  const auto run = [&](double y, double position, SampledPlant&) {
    time.push_back(0.001 * static_cast<double>(time.size()));
    reference.push_back(1.0);
    theta.push_back(position);
    return foc(1.0, y);
  };
  (void)vendor_response(plant, 0.001, run);
  const StepMetrics m = step_metrics(time, reference, theta);
  std::printf("simplefoc CLI: overshoot %.3g %%, settling %.3g s, sse %.3g rad\n", m.overshoot_percent,
              m.settling_time, m.steady_state_error);
  EXPECT_LE(m.overshoot_percent, 7.0);
  EXPECT_LE(m.settling_time, 0.35);
  EXPECT_LE(std::fabs(m.steady_state_error), 0.01);
}

}  // namespace
}  // namespace motortune
