#include "motortune/pid.hpp"

#include <cmath>

namespace motortune {

const char* to_string(AntiWindup mode) {
  switch (mode) {
    case AntiWindup::kNone: return "none";
    case AntiWindup::kClamping: return "clamping";
    case AntiWindup::kBackCalculation: return "back-calculation";
  }
  return "none";
}

const char* to_string(DerivativeOn mode) {
  return mode == DerivativeOn::kMeasurement ? "measurement" : "error";
}

bool parse_anti_windup(const std::string& name, AntiWindup& mode) {
  if (name == "none") mode = AntiWindup::kNone;
  else if (name == "clamping") mode = AntiWindup::kClamping;
  else if (name == "back-calculation") mode = AntiWindup::kBackCalculation;
  else return false;
  return true;
}

bool parse_derivative_on(const std::string& name, DerivativeOn& mode) {
  if (name == "measurement") mode = DerivativeOn::kMeasurement;
  else if (name == "error") mode = DerivativeOn::kError;
  else return false;
  return true;
}

namespace {
// As plant.cpp: 15 decades either side of the natural scale (a kd of 1e100 gave a controller output
// of exactly 0, and exit 0).
constexpr double kLargest = 1e15;
constexpr double kSmallest = 1e-15;
constexpr double kLongestSampleTime = 1e9;  // [s], as the plant's longest delay
}  // namespace

const char* pid_gains_problem(const PidGains& g) {
  if (!std::isfinite(g.kp)) return "kp must be finite";
  if (std::fabs(g.kp) > kLargest) return "kp must be within +-1e15 [in/out]";
  if (!std::isfinite(g.ki)) return "ki must be finite";
  if (std::fabs(g.ki) > kLargest) return "ki must be within +-1e15 [in/(out·s)]";
  if (!std::isfinite(g.kd)) return "kd must be finite";
  if (std::fabs(g.kd) > kLargest) return "kd must be within +-1e15 [in·s/out]";
  if (!std::isfinite(g.Tf) || g.Tf < 0.0) return "Tf must be finite and >= 0";
  if (g.Tf > kLargest) return "Tf must be <= 1e15 s";
  if (!std::isfinite(g.Ts) || g.Ts <= 0.0) return "Ts must be finite and > 0";
  if (g.Ts < kSmallest || g.Ts > kLongestSampleTime) return "Ts must be between 1e-15 and 1e9 s";
  if (std::isnan(g.u_max) || g.u_max <= 0.0) return "u_max must be > 0 (or absent for no limit)";
  if (std::isfinite(g.u_max) && (g.u_max < kSmallest || g.u_max > kLargest))
    return "u_max must be between 1e-15 and 1e15 [in] (or absent for no limit)";
  if (!std::isfinite(g.setpoint_weight)) return "setpoint_weight must be finite";
  if (std::fabs(g.setpoint_weight) > kLargest) return "setpoint_weight must be within +-1e15";
  if (!std::isfinite(g.tracking_time) || g.tracking_time < 0.0)
    return "tracking_time must be finite and >= 0";
  if (g.tracking_time > kLargest) return "tracking_time must be <= 1e15 s";
  return "";
}

}  // namespace motortune
