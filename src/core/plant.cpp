#include "motortune/plant.hpp"

#include <cmath>

namespace motortune {

const char* plant_model_problem(const PlantModel& m) {
  if (!std::isfinite(m.K) || m.K == 0.0) return "K must be finite and non-zero";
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
  double decay = h.decay;      // e^{−remaining/τ}
  double lag = h.lag;          // τ(1 − e^{−remaining/τ})
  double remaining = h.length;
  for (int pass = 0; pass < 3; ++pass) {
    double direction;
    if (x.velocity == 0.0) {
      if (std::fabs(v) <= static_) return x;  // stuck for the rest of the interval
      direction = v > 0.0 ? 1.0 : -1.0;
    } else {
      direction = x.velocity > 0.0 ? 1.0 : -1.0;
    }
    const double w = K_ * (v - coulomb_ * direction);  // velocity the motion relaxes towards
    if (w * direction < 0.0) {
      // Decelerating towards a reversal: does ω reach zero within the interval?
      const double crossing_decay = w / (w - x.velocity);  // e^{−t*/τ} ∈ (0, 1)
      if (crossing_decay > decay) {
        const double t_cross = -tau_ * std::log(crossing_decay);
        x.position += w * t_cross + tau_ * (x.velocity - w) * (1.0 - crossing_decay);
        x.velocity = 0.0;
        remaining -= t_cross;
        decay /= crossing_decay;  // e^{−(remaining − t*)/τ} without another exp()
        lag = tau_ * (1.0 - decay);
        continue;  // stick test at the crossing instant
      }
    }
    x.position += w * remaining + (x.velocity - w) * lag;
    x.velocity = w + (x.velocity - w) * decay;
    // Rounding may leave a velocity of the wrong sign after a grazing approach; never cross silently.
    if (x.velocity * direction < 0.0) x.velocity = 0.0;
    return x;
  }
  return x;
}

}  // namespace motortune
