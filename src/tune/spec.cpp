// The spec's rules: defaults resolved against the plant, validation, the uncertainty set and the gain
// bounds of the search. Pure numerics (no NLopt).
#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>
#include <vector>

#include "motortune/tune.hpp"
#include "motortune/tune_fields.hpp"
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
  assert(find_spec_field("noise_realizations")->domain.hi == kMaxRealizations);
  // Each field's own domain, from the field table (the same check as spec.json's reader and the flags').
  for (const SpecField& field : spec_fields()) {
    const std::string problem = field_problem(field, get_field(field, s));
    require(problem.empty(), std::string(field.key) + " " + problem);
  }
  // What depends on more than one field.
  const double horizon = effective_horizon(s);
  require(horizon >= 10.0 * s.sample_time, "horizon must cover at least 10 samples");
  require(horizon / s.sample_time <= static_cast<double>(kMaxSamples),
          "horizon / sample_time gives more than 2e7 samples; shorten the horizon or enlarge Ts");
  require(std::isnan(s.u_max) || std::isinf(s.u_max) || (s.u_max >= 1e-15 && s.u_max <= 1e15),
          "u_max must be between 1e-15 and 1e15");
  require(!std::isfinite(s.disturbance_time) ||
              (s.disturbance_time + horizon) / s.sample_time <= static_cast<double>(kMaxSamples),
          "disturbance time + horizon gives more than 2e7 samples; an earlier --disturbance or a shorter horizon");
  require(s.weight_iae + s.weight_itae + s.weight_effort > 0.0, "at least one objective weight must be > 0");
  require(!(s.loop == TuneSpec::Loop::kVelocity && s.structure == TuneSpec::Structure::kCascade),
          "loop velocity tunes the velocity PID alone: structure must be pid (the cascade is a position loop)");
  require(!(s.loop == TuneSpec::Loop::kVelocity && std::isfinite(s.disturbance_time)),
          "the disturbance run is judged on the position loop only (loop velocity: no disturbance)");
  require(!(s.loop == TuneSpec::Loop::kVelocity && profile_run(s)),
          "a reference profile is a position move: loop must be position");
  const std::string profile = motion_profile_problem(s.reference);
  require(profile.empty(), "reference: " + profile);
  require(std::isfinite(s.max_tracking_error) ? profile_run(s) : true,
          "max_tracking_error needs a reference profile (--reference trapezoid:...)");
}

}  // namespace motortune
