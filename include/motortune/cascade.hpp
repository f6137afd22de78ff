// motortune — the cascaded position P → velocity PI(D) controller of ODrive and SimpleFOC, and its
// mapping to and from the 2-DOF parallel PID of pid.hpp.
//
// The recurrence is SimpleFOC's (simplefoc/Arduino-FOC, commit b01d56d6: src/common/pid.cpp,
// src/common/lowpass_filter.cpp, BLDCMotor::move() in angle mode), evaluated once per sample k with
// sample time Ts on the angle set point r_k and the measured angle y_k:
//
//     ω̂_k   = (y_k − y_{k−1}) / Ts                         velocity: the angle difference over Ts,
//                                                         y_{−1} := y_0 (the sensor's init angle)
//     ω_k   = α·ω_{k−1} + (1 − α)·ω̂_k,  α = Tf/(Tf + Ts)  LPF_velocity, ω_{−1} = 0 (Tf = 0: ω = ω̂)
//     v_k   = clamp(v_ff,k + Kp·(r_k − y_k), ±velocity_limit)      P_angle, then motor.velocity_limit
//     e_k   = v_k − ω_k                                   velocity error (velocity mode: v_k = the
//                                                         velocity set point itself)
//     I_k   = clamp(I_{k−1} + Kvi·Ts·0.5·(e_k + e_{k−1}), ±output_limit)   Tustin, e_{−1} = 0
//             (backward-Euler form, e.g. ODrive's: I_{k−1} + Kvi·Ts·e_k, same clamp)
//     D_k   = Kvd·(e_k − e_{k−1}) / Ts
//     w_k   = clamp(Kv·e_k + I_k + D_k + u_ff,k, ±output_limit)      PID_velocity.limit = voltage_limit
//     u_k   = w_k limited to u_{k−1} ± output_ramp·Ts (when output_ramp > 0), u_{−1} = 0
//
// u_ff is an output feedforward (kS·sign v_ref + kV·v_ref + kA·a_ref, WPILib's SimpleMotorFeedforward)
// added before the clamp; SimpleFOC itself has none (u_ff = 0 is its recurrence exactly). v_ff is
// SimpleFOC's feed_forward_velocity. SimpleFOC's initial e_{−1} = 0 gives a derivative kick Kvd·e_0/Ts at
// the first sample, kept as it is.
//
// Mapping to the 2-DOF PID (continuous time, no clamps, no filter, Kvd = 0). With θ' = ω and
// ∫ω dt = θ (from θ = 0):
//     u = Kv(Kp(r − θ) − ω) + Kvi∫(Kp(r − θ) − ω) dt
//       = Kv·Kp·r − (Kv·Kp + Kvi)·θ + Kvi·Kp·∫(r − θ) dt − Kv·θ'
// which is P = kp(b·r − y), I = ki∫e, D = −kd·y' (derivative on measurement) with
//     kp = Kv·Kp + Kvi,   ki = Kvi·Kp,   kd = Kv,   b = Kv·Kp/kp,
// and inversely Kv = kd, Kvi = kp(1 − b), Kp = ki/Kvi (Kp = kp·b/kd when ki = 0, where b = 1). The
// inverse is exact only for the PIDs that are cascades, b(1 − b)·kp² = kd·ki (four PID parameters,
// three cascade ones); nearest_cascade() keeps kp, ki, kd of any other PID and moves b.
// The discrete loops agree sample for sample too when the cascade integrates backward-Euler (the PID's
// form), Tf = 0 (the PID's D is then the same difference −kd(y_k − y_{k−1})/Ts), no clamp acts, the
// ramp is off and the run starts from y_0 = 0 (otherwise the cascade's integral of ω̂ is short by
// Kvi·y_0). A velocity D term Kvd acts on θ'' and has no PID counterpart. The velocity filter (on both
// Kv and Kvi) differs from the PID's derivative filter (on kd only); the mappings carry Tf across as the
// nearest equivalent, which is then approximate. The clamps differ: velocity_limit bounds the
// velocity set point, and the integral is clamped to ±output_limit rather than conditionally held.
//
// Units: "unit" is the model's output unit (rad for SimpleFOC, turn for ODrive after conversion),
// "in" its input unit (V for SimpleFOC voltage mode, N·m or A for a torque/current drive).
#pragma once

#include <cmath>
#include <limits>
#include <string>

#include "motortune/pid.hpp"

namespace motortune {

/// How the velocity integrator integrates: SimpleFOC's trapezoid, or ODrive's and pid.hpp's
/// backward Euler.
enum class CascadeIntegral { kTustin, kBackwardEuler };

/// Names used in files and on the command line: "tustin", "backward-euler". The parser returns false
/// for an unknown name.
const char* to_string(CascadeIntegral form);
bool parse_cascade_integral(const std::string& name, CascadeIntegral& form);

/// Cascaded position P → velocity PID gains and limits.
struct CascadeGains {
  double position_p = 0.0;          ///< Kp: velocity set point per angle error [(unit/s)/unit] = [1/s]
  double velocity_p = 0.0;          ///< Kv: output per velocity error [in/(unit/s)]
  double velocity_i = 0.0;          ///< Kvi: output per integrated velocity error [in/unit]
                                    ///< (= [in/((unit/s)·s)])
  double velocity_d = 0.0;          ///< Kvd: output per velocity-error rate [in/(unit/s²)] = [in·s²/unit]
  double output_ramp = 0.0;         ///< output slew limit [in/s]; 0 = none (SimpleFOC's default 1000 V/s)
  double velocity_filter_tf = 0.0;  ///< velocity low-pass time constant Tf [s]; 0 = unfiltered
                                    ///< (SimpleFOC's default 0.005 s)
  double velocity_limit = std::numeric_limits<double>::infinity();  ///< |velocity set point| limit [unit/s]
  double output_limit = std::numeric_limits<double>::infinity();    ///< |u| and |I| limit [in]
  double Ts = 0.001;                ///< sample time [s]
  CascadeIntegral integral = CascadeIntegral::kTustin;  ///< velocity integrator form
};

/// Empty when `gains` is valid, otherwise a message naming the first offending field: finite gains
/// within ±1e15, output_ramp and velocity_filter_tf finite and ≥ 0, limits > 0 (∞ allowed), Ts in
/// [1e-15, 1e9] s.
const char* cascade_gains_problem(const CascadeGains& gains);

/// The 2-DOF PID equivalent of `cascade` (header comment): kp = Kv·Kp + Kvi, ki = Kvi·Kp, kd = Kv,
/// b = Kv·Kp/kp (b = 0 when kp = 0), derivative on measurement, Tf = velocity_filter_tf (approximate
/// when > 0), Ts, u_max = output_limit. velocity_d, output_ramp and velocity_limit have no PID
/// counterpart and are dropped.
PidGains cascade_to_pid(const CascadeGains& cascade);

/// The cascade equivalent of a 2-DOF PID with derivative on measurement, by the inverse above:
/// Kv = kd, Kvi = kp(1 − b), Kp = ki/Kvi (Kp = kp·b/kd when ki = 0), velocity_filter_tf = Tf,
/// output_limit = u_max, Ts; the velocity limit and ramp off, the integral backward-Euler (the PID's
/// own form). A PID has four parameters and the cascade three: the cascades are the PIDs with
/// b(1 − b)·kp² = kd·ki (from kp·b = Kv·Kp and kp(1 − b)·Kp = ki). Returns false (and leaves `cascade`
/// unchanged) for a PID off that set (relative 1e-9), and for kd ≤ 0, derivative on error, ki > 0
/// with b ≥ 1, or ki = 0 with b ≠ 1. nearest_cascade() maps any other PID.
bool pid_to_cascade(const PidGains& pid, CascadeGains& cascade);

/// The cascade with the PID's kp, ki and kd (so the same loop, disturbance response and margins),
/// whose set-point weight b' = Kv·Kp/kp is the one nearest the PID's b: Kv = kd and Kp the root of
/// kd·Kp² − kp·Kp + ki = 0 (from kp = Kv·Kp + Kvi, ki = Kvi·Kp) giving b' nearest b, Kvi = kp − kd·Kp.
/// Equals pid_to_cascade() on its set. Returns false (cascade unchanged) for kd ≤ 0, kp ≤ 0, ki < 0,
/// derivative on error or kp² < 4·kd·ki (no real root: no cascade has this loop).
bool nearest_cascade(const PidGains& pid, CascadeGains& cascade);

/// The discrete cascade controller (header comment). Construct once, call update() (angle mode) or
/// update_velocity() (velocity mode) once per sample; no allocation, no exceptions.
class CascadeController {
 public:
  explicit CascadeController(const CascadeGains& gains) : g_(gains) {
    alpha_ = g_.velocity_filter_tf > 0.0 ? g_.velocity_filter_tf / (g_.velocity_filter_tf + g_.Ts) : 0.0;
    half_ = g_.integral == CascadeIntegral::kTustin ? 0.5 : 1.0;
    previous_weight_ = g_.integral == CascadeIntegral::kTustin ? 0.5 : 0.0;
  }

  /// Clears the controller's memory (the next sample is a first sample again).
  void reset() {
    velocity_ = 0.0;
    integral_ = 0.0;
    error_prev_ = 0.0;
    output_prev_ = 0.0;
    first_ = true;
  }

  /// Angle mode: u_k for angle set point r and measured angle y, with the velocity feedforward v_ff
  /// [unit/s] added to the position loop's output and the output feedforward u_ff [in] before the clamp.
  double update(double r, double y, double v_ff = 0.0, double u_ff = 0.0) {
    estimate_velocity(y);
    double v = v_ff + g_.position_p * (r - y);
    if (std::fabs(v) > g_.velocity_limit) v = std::copysign(g_.velocity_limit, v);
    velocity_setpoint_ = v;
    return velocity_pid(v - velocity_, u_ff);
  }

  /// Velocity mode: u_k for velocity set point v [unit/s] and measured angle y (SimpleFOC
  /// MotionControlType::velocity: the set point is not clamped to velocity_limit).
  double update_velocity(double v, double y, double u_ff = 0.0) {
    estimate_velocity(y);
    velocity_setpoint_ = v;
    return velocity_pid(v - velocity_, u_ff);
  }

  double velocity() const { return velocity_; }                   ///< filtered velocity ω_k [unit/s]
  double velocity_setpoint() const { return velocity_setpoint_; }  ///< v_k [unit/s]
  double integral() const { return integral_; }                   ///< I_k [in]
  const CascadeGains& gains() const { return g_; }

 private:
  void estimate_velocity(double y) {
    if (first_) {
      angle_prev_ = y;
      first_ = false;
    }
    const double raw = (y - angle_prev_) / g_.Ts;
    angle_prev_ = y;
    velocity_ = alpha_ * velocity_ + (1.0 - alpha_) * raw;
  }

  double clamp_output(double v) const {
    if (std::fabs(v) > g_.output_limit) return std::copysign(g_.output_limit, v);
    return v;
  }

  double velocity_pid(double e, double u_ff) {
    // pid.cpp: Tustin integral I_{k−1} + I·Ts·0.5·(e_k + e_{k−1}), clamped to ±limit.
    const double integral =
        clamp_output(integral_ + g_.velocity_i * g_.Ts * (half_ * e + previous_weight_ * error_prev_));
    const double derivative = g_.velocity_d * (e - error_prev_) / g_.Ts;
    double u = clamp_output(g_.velocity_p * e + integral + derivative + u_ff);
    if (g_.output_ramp > 0.0) {
      const double step = g_.output_ramp * g_.Ts;
      if (u - output_prev_ > step) u = output_prev_ + step;
      else if (u - output_prev_ < -step) u = output_prev_ - step;
    }
    integral_ = integral;
    output_prev_ = u;
    error_prev_ = e;
    return u;
  }

  CascadeGains g_;
  double alpha_ = 0.0;
  double half_ = 0.5;             // weight of e_k in the integral step
  double previous_weight_ = 0.5;  // weight of e_{k−1}
  double angle_prev_ = 0.0;
  double velocity_ = 0.0;
  double velocity_setpoint_ = 0.0;
  double integral_ = 0.0;
  double error_prev_ = 0.0;
  double output_prev_ = 0.0;
  bool first_ = true;
};

}  // namespace motortune
