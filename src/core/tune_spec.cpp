// The spec's automatic fields resolved against the plant, and the controller a candidate stands for
// (tune_spec.hpp): pure rules, no tuning, so io and the report use them without linking the tuner.
#include "motortune/tune_spec.hpp"

#include <algorithm>
#include <cmath>

namespace motortune {
namespace {

// Standstill voltage noise allowed by default, as a fraction of u_max: 4 % (0.48 V of 12 V), the
// default issue #11 set from its hardware-like check (σ ≤ 0.5 V on a 12 V supply).
constexpr double kDefaultInputNoiseFraction = 0.04;

bool profile_run(const TuneSpec& spec) { return spec.reference.kind != MotionProfile::Kind::kNone; }

double move_duration(const TuneSpec& spec) {
  return profile_run(spec) && motion_profile_problem(spec.reference).empty() ? MotionPlan(spec.reference).duration()
                                                                           : 0.0;
}

}  // namespace

TuneSpec resolve_spec(const TuneSpec& spec, const PlantModel& plant) {
  TuneSpec s = spec;
  if (profile_run(s)) {
    s.step = s.reference.distance;
    if (std::isnan(s.max_settling_time)) s.max_settling_time = 2.0 * plant.tau + 10.0 * plant.delay;
    if (std::isnan(s.max_steady_state_error))
      s.max_steady_state_error = std::min(0.01 * std::fabs(s.step), 0.5 * s.max_tracking_error);
    if (std::isnan(s.ff_static)) s.ff_static = plant.coulomb;
    if (std::isnan(s.ff_velocity)) s.ff_velocity = 1.0 / plant.K;
    if (std::isnan(s.ff_acceleration)) s.ff_acceleration = plant.tau / plant.K;
    if (std::isnan(s.ff_offset)) s.ff_offset = plant.offset;
  }
  if (std::isnan(s.max_settling_time)) s.max_settling_time = 5.0 * plant.tau + 10.0 * plant.delay;
  s.max_steady_state_error = effective_steady_state_error(s);
  s.horizon = effective_horizon(s);
  s.hunting_threshold = effective_hunting_threshold(s);
  s.u_max = effective_u_max(s, plant);
  if (std::isnan(s.counts_per_unit)) s.counts_per_unit = plant.counts_per_unit;
  if (std::isnan(s.max_input_noise))
    s.max_input_noise = std::isfinite(s.u_max) ? kDefaultInputNoiseFraction * s.u_max : TuneSpec::kInf;
  if (std::isnan(s.extra_delay)) s.extra_delay = s.sample_time;
  if (std::isnan(s.actuator_lag)) s.actuator_lag = s.sample_time;
  return s;
}

double effective_horizon(const TuneSpec& spec) {
  if (spec.horizon > 0.0) return spec.horizon;
  // A profile run: the move, then the usual hold after it.
  return move_duration(spec) + (std::isfinite(spec.max_settling_time) ? 10.0 * spec.max_settling_time : 2.0);
}

double effective_steady_state_error(const TuneSpec& spec) {
  return std::isnan(spec.max_steady_state_error) ? 0.01 * std::fabs(spec.step) : spec.max_steady_state_error;
}

double effective_hunting_threshold(const TuneSpec& spec) {
  return spec.hunting_threshold > 0.0 ? spec.hunting_threshold : 1e-3 * std::fabs(spec.step);
}

double effective_u_max(const TuneSpec& spec, const PlantModel& plant) {
  return std::isnan(spec.u_max) ? plant.u_max : spec.u_max;
}

PidGains make_controller(const TuneSpec& spec, const PlantModel& plant, double kp, double ki, double kd,
                         double Tf) {
  PidGains g;
  g.kp = kp;
  g.ki = ki;
  g.kd = kd;
  g.Tf = Tf;
  g.Ts = spec.sample_time;
  g.u_max = effective_u_max(spec, plant);
  g.anti_windup = spec.anti_windup;
  g.derivative_on = spec.derivative_on;
  // Tracking a profile, the derivative acts on the error (WPILib's PIDController): on the measurement
  // it would brake the move by kd·v_ref, against the feedforward.
  if (profile_run(spec)) g.derivative_on = DerivativeOn::kError;
  return g;
}

}  // namespace motortune
