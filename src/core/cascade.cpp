#include "motortune/cascade.hpp"

#include <algorithm>
#include <cmath>

namespace motortune {
namespace {
// As pid.cpp: 15 decades either side of the natural scale.
constexpr double kLargest = 1e15;
constexpr double kSmallest = 1e-15;
constexpr double kLongestSampleTime = 1e9;  // [s]

bool within(double v) { return std::isfinite(v) && std::fabs(v) <= kLargest; }
bool limit_ok(double v) { return !std::isnan(v) && v > 0.0 && (std::isinf(v) || (v >= kSmallest && v <= kLargest)); }
}  // namespace

const char* to_string(CascadeIntegral form) {
  return form == CascadeIntegral::kTustin ? "tustin" : "backward-euler";
}

bool parse_cascade_integral(const std::string& name, CascadeIntegral& form) {
  if (name == "tustin") form = CascadeIntegral::kTustin;
  else if (name == "backward-euler") form = CascadeIntegral::kBackwardEuler;
  else return false;
  return true;
}

const char* cascade_gains_problem(const CascadeGains& g) {
  if (!within(g.position_p)) return "position_p must be finite and within +-1e15 [1/s]";
  if (!within(g.velocity_p)) return "velocity_p must be finite and within +-1e15 [in/(out/s)]";
  if (!within(g.velocity_i)) return "velocity_i must be finite and within +-1e15 [in/out]";
  if (!within(g.velocity_d)) return "velocity_d must be finite and within +-1e15 [in·s²/out]";
  if (!within(g.output_ramp) || g.output_ramp < 0.0) return "output_ramp must be finite, >= 0 and <= 1e15 [in/s]";
  if (!within(g.velocity_filter_tf) || g.velocity_filter_tf < 0.0)
    return "velocity_filter_tf must be finite, >= 0 and <= 1e15 s";
  if (!limit_ok(g.velocity_limit)) return "velocity_limit must be > 0, between 1e-15 and 1e15 [out/s] (or absent)";
  if (!limit_ok(g.output_limit)) return "output_limit must be > 0, between 1e-15 and 1e15 [in] (or absent)";
  if (!std::isfinite(g.Ts) || g.Ts < kSmallest || g.Ts > kLongestSampleTime)
    return "Ts must be between 1e-15 and 1e9 s";
  return "";
}

PidGains cascade_to_pid(const CascadeGains& c) {
  PidGains g;
  g.kp = c.velocity_p * c.position_p + c.velocity_i;
  g.ki = c.velocity_i * c.position_p;
  g.kd = c.velocity_p;
  g.setpoint_weight = g.kp != 0.0 ? c.velocity_p * c.position_p / g.kp : 0.0;
  g.derivative_on = DerivativeOn::kMeasurement;
  g.Tf = c.velocity_filter_tf;
  g.Ts = c.Ts;
  g.u_max = c.output_limit;
  return g;
}

namespace {
CascadeGains cascade_from(const PidGains& pid, double position_p, double velocity_i) {
  CascadeGains c;
  c.position_p = position_p;
  c.velocity_p = pid.kd;
  c.velocity_i = velocity_i;
  c.velocity_filter_tf = pid.Tf;
  c.output_limit = pid.u_max;
  c.Ts = pid.Ts;
  c.integral = CascadeIntegral::kBackwardEuler;
  return c;
}
constexpr double kOnSet = 1e-9;  // relative tolerance of b(1 − b)·kp² = kd·ki (rounding of a mapping)
}  // namespace

bool pid_to_cascade(const PidGains& pid, CascadeGains& cascade) {
  if (!(pid.kd > 0.0) || pid.derivative_on != DerivativeOn::kMeasurement) return false;
  const double b = pid.setpoint_weight;
  const double kvi = pid.kp * (1.0 - b);
  if (pid.ki == 0.0) {
    if (b != 1.0) return false;
    cascade = cascade_from(pid, pid.kp * b / pid.kd, 0.0);
    return true;
  }
  if (!(kvi > 0.0) || !(pid.ki > 0.0)) return false;
  const double lhs = b * (1.0 - b) * pid.kp * pid.kp;
  const double rhs = pid.kd * pid.ki;
  if (std::fabs(lhs - rhs) > kOnSet * std::max(std::fabs(lhs), std::fabs(rhs))) return false;
  cascade = cascade_from(pid, pid.ki / kvi, kvi);
  return true;
}

bool nearest_cascade(const PidGains& pid, CascadeGains& cascade) {
  if (!(pid.kd > 0.0) || !(pid.kp > 0.0) || !(pid.ki >= 0.0) || pid.derivative_on != DerivativeOn::kMeasurement)
    return false;
  const double discriminant = pid.kp * pid.kp - 4.0 * pid.kd * pid.ki;
  if (!(discriminant >= 0.0)) return false;
  // Roots Kp = (kp ± √D)/(2kd): b' = kd·Kp/kp = (1 ± √D/kp)/2, the larger ∈ [½, 1], the smaller ∈ [0, ½].
  const double root = std::sqrt(discriminant);
  const double larger = (pid.kp + root) / (2.0 * pid.kd);
  const double smaller = 2.0 * pid.ki / (pid.kp + root);  // (kp − √D)/(2kd) without cancellation
  const double b_larger = pid.kd * larger / pid.kp;
  const double b_smaller = pid.kd * smaller / pid.kp;
  const double position_p =
      std::fabs(b_larger - pid.setpoint_weight) <= std::fabs(b_smaller - pid.setpoint_weight) ? larger : smaller;
  cascade = cascade_from(pid, position_p, pid.kp - pid.kd * position_p);
  return true;
}

}  // namespace motortune
