#include "motortune/plant.hpp"

#include <cmath>

namespace motortune {

namespace {
// Where the arithmetic still means something: 15 decades either side of a motor's natural scale
// (gains of order 1, time constants of order 0.1 s, volts). Beyond, products such as K·tau·u or the
// tuner's bounds ~1/K under- or overflow (K = 5e-324 made the kp bounds collapse) and results lose
// every digit: such a value is a units mistake, named by its key.
constexpr double kSmallest = 1e-15;
constexpr double kLargest = 1e15;
// A delay longer than this (31 years) leaves the delay's phase ωT without a digit after the point
// over the margin search's frequencies.
constexpr double kLongestDelay = 1e9;  // [s]

bool within(double x) { return x >= kSmallest && x <= kLargest; }
}  // namespace

const char* plant_model_problem(const PlantModel& m) {
  // K > 0 is the sign convention (positive input drives positive velocity) that the friction relies
  // on: with K < 0 the term K·Vc·sign(ω) would push the motion along instead of braking it, and the
  // break-away direction sign(v) would be backwards. A reversed motor is the same plant with the
  // input (or output) negated.
  if (!std::isfinite(m.K) || !(m.K > 0.0))
    return "K must be finite and > 0 (a motor that turns backwards: negate the input or the output scale)";
  if (!within(m.K)) return "K must be between 1e-15 and 1e15 [out/(in·s)] (check the log's scales)";
  if (!std::isfinite(m.tau) || m.tau <= 0.0) return "tau must be finite and > 0";
  if (!within(m.tau)) return "tau must be between 1e-15 and 1e15 s";
  if (!std::isfinite(m.coulomb) || m.coulomb < 0.0) return "coulomb must be finite and >= 0";
  if (m.coulomb > kLargest) return "coulomb must be <= 1e15 [in]";
  if (!std::isfinite(m.static_friction) || m.static_friction < 0.0)
    return "static must be finite and >= 0";
  if (m.static_friction > kLargest) return "static must be <= 1e15 [in]";
  if (m.static_friction < m.coulomb) return "static must be >= coulomb (Karnopp model: Vs >= Vc)";
  if (!std::isfinite(m.offset)) return "offset must be finite";
  if (std::fabs(m.offset) > kLargest) return "offset must be within +-1e15 [in]";
  if (!std::isfinite(m.delay) || m.delay < 0.0) return "delay must be finite and >= 0";
  if (m.delay > kLongestDelay) return "delay must be <= 1e9 s";
  if (std::isnan(m.u_max) || m.u_max <= 0.0) return "u_max must be > 0 (or absent for no limit)";
  if (std::isfinite(m.u_max) && !within(m.u_max))
    return "u_max must be between 1e-15 and 1e15 [in] (or absent for no limit)";
  if (!std::isfinite(m.counts_per_unit) || m.counts_per_unit < 0.0)
    return "counts_per_unit must be finite and >= 0";
  if (m.counts_per_unit > kLargest) return "counts_per_unit must be <= 1e15";
  return "";
}

MotorState KarnoppMotor::advance_with_events(MotorState x, double v, const Hold& h) const {
  detail::karnopp_interval(x.position, x.velocity, v, K_, tau_, coulomb_, static_, h.length, h.decay, h.lag);
  return x;
}

}  // namespace motortune
