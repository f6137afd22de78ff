#include "motortune/plant.hpp"

#include <cmath>

namespace motortune {

const char* plant_model_problem(const PlantModel& m) {
  // K > 0 is the sign convention (positive input drives positive velocity) that the friction relies
  // on: with K < 0 the term K·Vc·sign(ω) would push the motion along instead of braking it, and the
  // break-away direction sign(v) would be backwards. A reversed motor is the same plant with the
  // input (or output) negated.
  if (!std::isfinite(m.K) || !(m.K > 0.0))
    return "K must be finite and > 0 (a motor that turns backwards: negate the input or the output scale)";
  if (!std::isfinite(m.tau) || m.tau <= 0.0) return "tau must be finite and > 0";
  if (!std::isfinite(m.coulomb) || m.coulomb < 0.0) return "coulomb must be finite and >= 0";
  if (!std::isfinite(m.static_friction) || m.static_friction < 0.0)
    return "static must be finite and >= 0";
  if (m.static_friction < m.coulomb) return "static must be >= coulomb (Karnopp model: Vs >= Vc)";
  if (!std::isfinite(m.offset)) return "offset must be finite";
  if (!std::isfinite(m.delay) || m.delay < 0.0) return "delay must be finite and >= 0";
  if (std::isnan(m.u_max) || m.u_max <= 0.0) return "u_max must be > 0 (or absent for no limit)";
  if (!std::isfinite(m.counts_per_unit) || m.counts_per_unit < 0.0)
    return "counts_per_unit must be finite and >= 0";
  return "";
}

MotorState KarnoppMotor::advance_with_events(MotorState x, double v, const Hold& h) const {
  detail::karnopp_interval(x.position, x.velocity, v, K_, tau_, coulomb_, static_, h.length, h.decay, h.lag);
  return x;
}

}  // namespace motortune
