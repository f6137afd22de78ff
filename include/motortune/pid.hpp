// motortune — the discrete PID controller exactly as it runs on a microcontroller.
//
// Parallel form, sample time Ts, evaluated once per sample k on the reference r_k and measurement y_k:
//
//     e_k = r_k − y_k
//     P_k = kp · (b · r_k − y_k)                                  b: set-point weight
//     I_k = I_{k−1} + ki · Ts · e_k                               (+ anti-windup, below)
//     D_k = Tf/(Tf+Ts) · D_{k−1} + kd/(Tf+Ts) · (s_k − s_{k−1})   s = −y (derivative on measurement,
//                                                                 the default) or s = e
//     u_k = clamp(P_k + I_k + D_k, −u_max, +u_max)
//
// D is the backward-Euler discretization of kd·s/(Tf·s + 1); Tf = 0 gives the plain difference
// kd·(s_k − s_{k−1})/Ts. At the first sample s_{−1} := s_0, so there is no derivative kick.
// Continuous equivalent: C(s) = kp + ki/s + kd s/(Tf s + 1) (standard form kp(1 + 1/(Ti s) + Td s)
// with Ti = kp/ki, Td = kd/kp).
//
// Anti-windup, acting only when u_max is finite:
//   none              I_k as above, however far the output is saturated.
//   clamping          conditional integration: I_k = I_{k−1} (the integrator holds) when the unclamped
//                     output is saturated and e_k would drive it further into saturation.
//   back-calculation  I_k = I_{k−1} + ki·Ts·e_k + (Ts/Tt)·(u_k − v_k), v_k the unclamped output;
//                     Tt = tracking time (default √(Ti·Td) = √(kd/ki), or Ti = kp/ki when kd = 0,
//                     as in Åström & Hägglund and ros2_control).
#pragma once

#include <cmath>
#include <limits>
#include <string>

namespace motortune {

enum class AntiWindup { kNone, kClamping, kBackCalculation };
enum class DerivativeOn { kMeasurement, kError };

/// Controller configuration: gains and everything else that defines the firmware's behaviour.
struct PidGains {
  double kp = 0.0;                ///< proportional gain [in/out]
  double ki = 0.0;                ///< integral gain [in/(out·s)]
  double kd = 0.0;                ///< derivative gain [in·s/out]
  double Tf = 0.0;                ///< derivative filter time constant [s]; 0 = unfiltered
  double Ts = 0.001;              ///< sample time [s]
  double u_max = std::numeric_limits<double>::infinity();  ///< output limit |u| ≤ u_max [in]; ∞ = none
  AntiWindup anti_windup = AntiWindup::kClamping;             ///< integrator protection under saturation
  double setpoint_weight = 1.0;   ///< b in P = kp(b·r − y) [-]
  DerivativeOn derivative_on = DerivativeOn::kMeasurement;    ///< signal the D term differentiates
  double tracking_time = 0.0;     ///< back-calculation Tt [s]; 0 = default √(kd/ki) (kp/ki if kd = 0)
};

/// Names used in files and on the command line: "none", "clamping", "back-calculation";
/// "measurement", "error". The parsers return false for an unknown name.
const char* to_string(AntiWindup mode);
const char* to_string(DerivativeOn mode);
bool parse_anti_windup(const std::string& name, AntiWindup& mode);
bool parse_derivative_on(const std::string& name, DerivativeOn& mode);

/// Empty when `gains` is valid, otherwise a message naming the first offending field: finite values,
/// |kp|, |ki|, |kd|, |setpoint_weight|, Tf and tracking_time at most 1e15, Ts in [1e-15, 1e9] s, a
/// finite u_max in [1e-15, 1e15].
const char* pid_gains_problem(const PidGains& gains);

/// The discrete controller. Construct once, call update() once per sample; no allocation.
///
/// The output is evaluated as u_k = clamp(c_k − g·y_k), g = kp + ki·Ts + kd/(Tf+Ts) and c_k the part
/// of P_k + I_k + D_k that does not depend on y_k (the reference, I_{k−1}, D_{k−1}, s_{k−1}): equal to
/// P + I + D up to rounding, but y_k reaches u_k through one multiply and one subtraction, which is
/// what bounds a closed-loop simulation (the measurement depends on the previous output). The states
/// I_k and D_k follow the equations above term by term.
class PidController {
 public:
  explicit PidController(const PidGains& gains) : g_(gains) {
    const double denominator = g_.Tf + g_.Ts;
    d_pole_ = g_.Tf / denominator;
    d_gain_ = g_.kd / denominator;
    double tt = g_.tracking_time;
    if (!(tt > 0.0) && g_.ki > 0.0) tt = g_.kd > 0.0 ? std::sqrt(g_.kd / g_.ki) : g_.kp / g_.ki;
    back_gain_ = tt > 0.0 ? g_.Ts / tt : 0.0;
    ki_ts_ = g_.ki * g_.Ts;
    reference_gain_ = g_.kp * g_.setpoint_weight + ki_ts_;
    output_gain_ = g_.kp + ki_ts_ + d_gain_;
    on_measurement_ = g_.derivative_on == DerivativeOn::kMeasurement;
  }

  /// Clears the controller's memory (integrator, filter, previous sample).
  void reset() {
    integral_ = 0.0;
    derivative_ = 0.0;
    first_ = true;
  }

  /// Sets the integrator state (bumpless start from a known output).
  void set_integral(double value) { integral_ = value; }
  double integral() const { return integral_; }

  /// One controller sample: returns u_k for reference r and measurement y.
  double update(double r, double y) { return step<false>(r, y, 0.0); }
  /// The same with a feedforward u_ff added before the clamp, u_k = clamp(P + I + D + u_ff) (WPILib's
  /// SimpleMotorFeedforward convention); the anti-windup sees the output with u_ff.
  double update(double r, double y, double u_ff) { return step<true>(r, y, u_ff); }

  const PidGains& gains() const { return g_; }

 private:
  template <bool kFeedforward>
  double step(double r, double y, double u_ff) {
    const double e = r - y;
    const double s = on_measurement_ ? -y : e;
    double unclamped;
    if (first_) [[unlikely]] {
      // s_{−1} := s_0, so D_0 = Tf/(Tf+Ts)·D_{−1}; the y-free split below assumes a previous sample.
      previous_s_ = s;
      first_ = false;
      unclamped = g_.kp * (g_.setpoint_weight * r - y) + (integral_ + ki_ts_ * e) + d_pole_ * derivative_;
    } else {
      const double s_reference = on_measurement_ ? 0.0 : r;  // s = s_reference − y
      const double y_free = reference_gain_ * r + integral_ + d_pole_ * derivative_ +
                            d_gain_ * (s_reference - previous_s_);
      unclamped = y_free - output_gain_ * y;
    }
    if constexpr (kFeedforward) unclamped += u_ff;
    derivative_ = d_pole_ * derivative_ + d_gain_ * (s - previous_s_);
    previous_s_ = s;
    const double candidate = integral_ + ki_ts_ * e;
    const double u = clamp(unclamped);
    switch (g_.anti_windup) {
      case AntiWindup::kNone:
        integral_ = candidate;
        break;
      case AntiWindup::kClamping: {
        const bool saturated = unclamped != u;
        if (!saturated || (unclamped > 0.0) != (g_.ki * e > 0.0)) [[likely]] {
          integral_ = candidate;  // not saturated, or e drives the output back out of saturation
          return u;
        }
        // Integrator held: u = clamp(P + I_{k−1} + D).
        return clamp(g_.kp * (g_.setpoint_weight * r - y) + integral_ + derivative_ + (kFeedforward ? u_ff : 0.0));
      }
      case AntiWindup::kBackCalculation:
        integral_ = candidate + back_gain_ * (u - unclamped);
        break;
    }
    return u;
  }

  // A compare and a branch rather than minsd/maxsd, which would lengthen the closed loop's critical path.
  double clamp(double v) const {
    if (std::fabs(v) > g_.u_max) return std::copysign(g_.u_max, v);
    return v;
  }

  PidGains g_;
  double d_pole_ = 0.0;
  double d_gain_ = 0.0;
  double back_gain_ = 0.0;
  double ki_ts_ = 0.0;           // ki·Ts
  double reference_gain_ = 0.0;  // kp·b + ki·Ts: weight of r_k in the output
  double output_gain_ = 0.0;     // kp + ki·Ts + kd/(Tf+Ts): weight of −y_k in the output
  bool on_measurement_ = true;
  double integral_ = 0.0;
  double derivative_ = 0.0;
  double previous_s_ = 0.0;
  bool first_ = true;
};

}  // namespace motortune
