// The spec's rules: defaults resolved against the plant, validation, the uncertainty set and the gain
// bounds of the search. Pure numerics (no NLopt).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "motortune/tune.hpp"
#include "tune_internal.hpp"

namespace motortune {
namespace {

using tune_detail::kMaxRealizations;
using tune_detail::kMaxSamples;
using tune_detail::profile_run;
using tune_detail::require;

// The corners run 4 settling limits (0.4 of the default 10): long enough for the step figures and a
// settled final value; the long hold that shows hunting and noise is simulated on the nominal paths.
constexpr double kCornerHorizonFraction = 0.4;

}  // namespace

GainUpperBounds gain_upper_bounds(const PlantModel& plant, const TuneSpec& spec_in) {
  const TuneSpec spec = resolve_spec(spec_in, plant);
  const double noise = effective_measurement_noise(spec, plant);
  const double g = noise > 0.0 && std::isfinite(spec.max_input_noise)
                       ? 2.0 * spec.max_input_noise / noise
                       : (std::isfinite(spec.u_max) ? spec.u_max : 1.0) / (1e-3 * std::fabs(spec.step));
  const double omega0 = std::isfinite(spec.max_settling_time) ? 5.0 / spec.max_settling_time : 1.0 / plant.tau;
  return {g, g * omega0, g * (2.0 * plant.tau + spec.sample_time)};
}

double effective_measurement_noise(const TuneSpec& spec, const PlantModel& plant) {
  const double counts = std::isnan(spec.counts_per_unit) ? plant.counts_per_unit : spec.counts_per_unit;
  const double q = counts > 0.0 ? 1.0 / counts : 0.0;
  return std::sqrt(spec.noise_stddev * spec.noise_stddev + q * q / 12.0);
}

std::vector<PlantModel> uncertainty_set(const PlantModel& plant, const TuneSpec& spec_in,
                                        std::vector<EvaluationPath>& paths) {
  const TuneSpec spec = resolve_spec(spec_in, plant);
  std::vector<PlantModel> plants{plant};
  paths.assign(1, EvaluationPath{});
  if (!spec.unmodelled) return plants;
  paths[0].realizations = 1;  // the model itself: [1] is the same plant on a harder path
  EvaluationPath hardware;
  hardware.extra_delay = spec.extra_delay;
  hardware.actuator_lag = spec.actuator_lag;
  plants.push_back(plant);
  paths.push_back(hardware);
  // The corners: a step response is monotone in neither K nor τ alone, so all four.
  EvaluationPath corner = hardware;
  corner.noise_figures = false;
  corner.realizations = 1;
  corner.noise = true;
  corner.horizon_fraction = kCornerHorizonFraction;
  corner.judge_tracking = false;
  for (const double k : {1.0 - spec.gain_uncertainty, 1.0 + spec.gain_uncertainty})
    for (const double t : {1.0 - spec.tau_uncertainty, 1.0 + spec.tau_uncertainty}) {
      PlantModel p = plant;
      p.K *= k;
      p.tau *= t;
      plants.push_back(p);
      paths.push_back(corner);
    }
  return plants;
}

void validate_spec(const TuneSpec& s) {
  require(std::isfinite(s.step) && s.step != 0.0, "step must be finite and non-zero");
  require(!std::isnan(s.max_overshoot) && s.max_overshoot >= 0.0, "max_overshoot must be >= 0");
  require(!std::isnan(s.max_rise_time) && s.max_rise_time > 0.0, "max_rise_time must be > 0");
  require(std::isnan(s.max_settling_time) || s.max_settling_time > 0.0, "max_settling_time must be > 0");
  require(std::isnan(s.max_steady_state_error) || s.max_steady_state_error >= 0.0,
          "max_steady_state_error must be >= 0");
  require(std::isfinite(s.settling_band) && s.settling_band > 0.0 && s.settling_band < 1.0,
          "settling_band must be in (0, 1)");
  require(std::isfinite(s.sample_time) && s.sample_time > 0.0, "sample_time must be finite and > 0");
  require(std::isfinite(s.horizon) && s.horizon >= 0.0, "horizon must be finite and >= 0 (0 = automatic)");
  const double horizon = effective_horizon(s);
  require(horizon >= 10.0 * s.sample_time, "horizon must cover at least 10 samples");
  require(horizon / s.sample_time <= static_cast<double>(kMaxSamples),
          "horizon / sample_time gives more than 2e7 samples; shorten the horizon or enlarge Ts");
  require(std::isnan(s.u_max) || s.u_max > 0.0, "u_max must be > 0");
  require(std::isnan(s.u_max) || std::isinf(s.u_max) || (s.u_max >= 1e-15 && s.u_max <= 1e15),
          "u_max must be between 1e-15 and 1e15");
  require(!std::isfinite(s.disturbance_time) ||
              (s.disturbance_time + horizon) / s.sample_time <= static_cast<double>(kMaxSamples),
          "disturbance time + horizon gives more than 2e7 samples; an earlier --disturbance or a shorter horizon");
  require(std::isfinite(s.Tf) && s.Tf >= 0.0, "Tf must be finite and >= 0");
  require(!std::isnan(s.disturbance_time) && s.disturbance_time >= 0.0,
          "disturbance time must be >= 0 (or absent)");
  require(std::isfinite(s.disturbance_amplitude), "disturbance amplitude must be finite");
  require(!std::isnan(s.max_disturbance_peak) && s.max_disturbance_peak > 0.0,
          "max_disturbance_peak must be > 0");
  require(!std::isnan(s.max_recovery_time) && s.max_recovery_time > 0.0, "max_recovery_time must be > 0");
  require(std::isfinite(s.min_phase_margin) && s.min_phase_margin >= 0.0 && s.min_phase_margin < 180.0,
          "min_phase_margin must be in [0, 180) degrees");
  require(!std::isnan(s.max_sensitivity) && s.max_sensitivity > 1.0, "max_sensitivity must be > 1");
  require(std::isfinite(s.hunting_threshold) && s.hunting_threshold >= 0.0,
          "hunting_threshold must be finite and >= 0");
  require(std::isfinite(s.weight_iae) && s.weight_iae >= 0.0, "weight_iae must be finite and >= 0");
  require(std::isfinite(s.weight_itae) && s.weight_itae >= 0.0, "weight_itae must be finite and >= 0");
  require(std::isfinite(s.weight_effort) && s.weight_effort >= 0.0, "weight_effort must be finite and >= 0");
  require(s.weight_iae + s.weight_itae + s.weight_effort > 0.0, "at least one objective weight must be > 0");
  require(std::isfinite(s.penalty_weight) && s.penalty_weight > 0.0, "penalty_weight must be finite and > 0");
  require(std::isfinite(s.noise_stddev) && s.noise_stddev >= 0.0, "noise_stddev must be finite and >= 0");
  require(std::isnan(s.counts_per_unit) || (std::isfinite(s.counts_per_unit) && s.counts_per_unit >= 0.0),
          "counts_per_unit must be finite and >= 0 (0 = no quantization)");
  require(s.noise_realizations >= 1 && s.noise_realizations <= kMaxRealizations,
          "noise_realizations must be in 1..64");
  require(std::isnan(s.max_input_noise) || s.max_input_noise > 0.0, "max_input_noise must be > 0");
  require(std::isfinite(s.max_rail_fraction) && s.max_rail_fraction >= 0.0 && s.max_rail_fraction <= 1.0,
          "max_rail_fraction must be in [0, 1]");
  require(std::isfinite(s.gain_uncertainty) && s.gain_uncertainty >= 0.0 && s.gain_uncertainty < 0.9,
          "gain_uncertainty (K) must be in [0, 0.9)");
  require(std::isfinite(s.tau_uncertainty) && s.tau_uncertainty >= 0.0 && s.tau_uncertainty < 0.9,
          "tau_uncertainty must be in [0, 0.9)");
  require(std::isnan(s.extra_delay) || (std::isfinite(s.extra_delay) && s.extra_delay >= 0.0),
          "extra_delay must be finite and >= 0");
  require(std::isnan(s.actuator_lag) || (std::isfinite(s.actuator_lag) && s.actuator_lag >= 0.0),
          "actuator_lag must be finite and >= 0");
  require(std::isfinite(s.measurement_refresh) && s.measurement_refresh >= 0.0,
          "measurement_refresh must be finite and >= 0 (0 = a fresh value every sample)");
  require(!(s.loop == TuneSpec::Loop::kVelocity && s.structure == TuneSpec::Structure::kCascade),
          "loop velocity tunes the velocity PID alone: structure must be pid (the cascade is a position loop)");
  require(!(s.loop == TuneSpec::Loop::kVelocity && std::isfinite(s.disturbance_time)),
          "the disturbance run is judged on the position loop only (loop velocity: no disturbance)");
  require(!(s.loop == TuneSpec::Loop::kVelocity && profile_run(s)),
          "a reference profile is a position move: loop must be position");
  require(!std::isnan(s.velocity_limit) && s.velocity_limit > 0.0, "velocity_limit must be > 0");
  require(std::isfinite(s.output_ramp) && s.output_ramp >= 0.0, "output_ramp must be finite and >= 0 (0 = none)");
  const std::string profile = motion_profile_problem(s.reference);
  require(profile.empty(), "reference: " + profile);
  require(!std::isnan(s.max_tracking_error) && s.max_tracking_error > 0.0, "max_tracking_error must be > 0");
  require(std::isfinite(s.max_tracking_error) ? profile_run(s) : true,
          "max_tracking_error needs a reference profile (--reference trapezoid:...)");
  for (const double ff : {s.ff_static, s.ff_velocity, s.ff_acceleration, s.ff_offset})
    require(std::isnan(ff) || std::isfinite(ff), "feedforward gains must be finite (or automatic)");
}

}  // namespace motortune
