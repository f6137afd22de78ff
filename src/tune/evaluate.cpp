// Candidate evaluation for tuning: online step figures on the nonlinear plant, requirements, score.
// No NLopt here (see search.cpp).
#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>

#include "motortune/error.hpp"
#include "motortune/simulation.hpp"
#include "motortune/tune.hpp"

namespace motortune {
namespace {

constexpr double kTimeTolerance = 1e-9;        // [s] sample instants equal up to rounding
constexpr std::size_t kMaxSamples = 20'000'000;  // per run; a larger run is a typo
// A position this many step amplitudes away has diverged (saturated plants cannot get here, linear
// unstable ones get here fast).
constexpr double kDivergence = 1e3;
constexpr double kFinalFraction = 0.05;        // as metrics.hpp: y_final over the last 5 % of samples
// Standstill voltage noise allowed by default, as a fraction of u_max: 4 % (0.48 V of 12 V), the
// default issue #11 set from its hardware-like check (σ ≤ 0.5 V on a 12 V supply).
constexpr double kDefaultInputNoiseFraction = 0.04;
constexpr int kMaxRealizations = 64;
constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxPhaseStep = 0.3;  // [rad] largest phase change of the delay between margin-grid points
// The corners run 4 settling limits (0.4 of the default 10): long enough for the step figures and a
// settled final value; the long hold that shows hunting and noise is simulated on the nominal paths.
constexpr double kCornerHorizonFraction = 0.4;

void require(bool ok, const std::string& message) {
  if (!ok) throw InvalidArgument(message);
}

std::size_t sample_count(double duration, double Ts) {
  return static_cast<std::size_t>(std::floor(duration / Ts + kTimeTolerance)) + 1;
}

std::size_t final_count(std::size_t n) {
  const auto m = static_cast<std::size_t>(std::floor(kFinalFraction * static_cast<double>(n) + 1e-9));
  return std::max<std::size_t>(1, m);
}

// Linear interpolation of the instant y crosses `level` between (t0, y0) and (t0 + h, y1).
double crossing(double t0, double y0, double y1, double h, double level) {
  const double dy = y1 - y0;
  if (dy == 0.0) return t0;
  return t0 + h * (level - y0) / dy;
}

// One requirement as scored and reported. violation is the relative miss used by the penalty.
struct Item {
  const char* name;
  const char* unit;
  double limit;
  double achieved;
  double miss;
  double violation;
  bool met;
};
constexpr int kMaxItems = 13;

// Relative miss of an upper limit; a missing figure (NaN) is scored as `fallback`.
Item upper_limit(const char* name, const char* unit, double limit, double achieved, double fallback,
                 double scale) {
  const double value = std::isnan(achieved) ? fallback : achieved;
  const double miss = std::max(0.0, value - limit);
  const bool met = !std::isnan(achieved) && miss == 0.0;
  double violation = miss / scale;
  if (!met && violation == 0.0) violation = 1e-3;  // a missing figure exactly at its fallback
  return {name, unit, limit, achieved, std::isnan(achieved) ? std::max(miss, 0.0) : miss, violation, met};
}

int collect(const TuneSpec& spec, const TuneMetrics& m, const LoopMargins* margins, Item* items) {
  const double horizon = effective_horizon(spec);
  const double step = std::fabs(spec.step);
  int count = 0;
  if (std::isfinite(spec.max_overshoot))
    items[count++] = upper_limit("overshoot", "%", spec.max_overshoot, m.overshoot_percent, 100.0,
                                 std::max(spec.max_overshoot, 1.0));
  if (std::isfinite(spec.max_rise_time))
    items[count++] = upper_limit("rise_time", "s", spec.max_rise_time, m.rise_time, horizon,
                                 spec.max_rise_time);
  if (std::isfinite(spec.max_settling_time))
    items[count++] = upper_limit("settling_time", "s", spec.max_settling_time, m.settling_time, horizon,
                                 spec.max_settling_time);
  const double sse_limit = effective_steady_state_error(spec);
  if (std::isfinite(sse_limit))
    items[count++] = upper_limit("steady_state_error", "out", sse_limit, std::fabs(m.steady_state_error),
                                 step, std::max(sse_limit, 1e-3 * step));
  {
    // Hunting: a count, limit 1 reversal; the violation grows with the swing so the optimizer is
    // pushed towards quieter holds.
    Item item{"hunting_reversals", "-", 1.0, static_cast<double>(m.hold_reversals), 0.0, 0.0, true};
    if (m.hunting) {
      item.met = false;
      item.miss = item.achieved - item.limit;
      item.violation = 1.0 + std::min(m.hold_swing / (spec.settling_band * step), 10.0);
    }
    items[count++] = item;
  }
  if (m.noise_figures && std::isfinite(spec.max_input_noise)) {
    // A candidate whose linear loop diverges has no noise figure: scored as 10 × the limit.
    items[count++] = upper_limit("input_noise", "in", spec.max_input_noise,
                                 std::isfinite(m.input_noise) ? m.input_noise : TuneMetrics::kNaN,
                                 10.0 * spec.max_input_noise, spec.max_input_noise);
    items[count++] = upper_limit("hold_input_noise", "in", spec.max_input_noise, m.hold_input_stddev,
                                 10.0 * spec.max_input_noise, spec.max_input_noise);
  }
  if (m.noise_figures && spec.max_rail_fraction < 1.0)
    items[count++] = upper_limit("rail_fraction", "-", spec.max_rail_fraction, m.hold_rail_fraction, 1.0,
                                 std::max(spec.max_rail_fraction, 0.01));
  if (std::isfinite(spec.max_tracking_error) && m.tracking_run)
    items[count++] = upper_limit("tracking_error", "out", spec.max_tracking_error, m.tracking_error, step,
                                 spec.max_tracking_error);
  if (m.disturbance_run) {
    if (std::isfinite(spec.max_disturbance_peak))
      items[count++] = upper_limit("disturbance_peak", "out", spec.max_disturbance_peak, m.disturbance_peak,
                                   10.0 * step, spec.max_disturbance_peak);
    if (std::isfinite(spec.max_recovery_time))
      items[count++] = upper_limit("recovery_time", "s", spec.max_recovery_time, m.recovery_time, horizon,
                                   spec.max_recovery_time);
  }
  if (margins != nullptr && spec.min_phase_margin > 0.0) {
    const double pm = std::isnan(margins->phase_margin) ? 0.0 : margins->phase_margin;
    const double miss = std::max(0.0, spec.min_phase_margin - pm);
    items[count++] = {"phase_margin", "deg", spec.min_phase_margin, margins->phase_margin, miss,
                      miss / spec.min_phase_margin, miss == 0.0};
  }
  if (margins != nullptr && std::isfinite(spec.max_sensitivity)) {
    const double ms = margins->ms;
    const double miss = std::isfinite(ms) ? std::max(0.0, ms - spec.max_sensitivity) : TuneSpec::kInf;
    const double violation = std::isfinite(miss) ? miss / spec.max_sensitivity : 10.0;
    items[count++] = {"sensitivity", "-", spec.max_sensitivity, ms, miss, violation, miss == 0.0};
  }
  return count;
}

// The control laws a candidate runs as. start() gives a fresh controller for one run, callable as
// law(k, y) → u_k; `zero_reference` (the noise-gain run) regulates to 0 without feedforward.
struct Tables {
  const double* reference = nullptr;  // r_k (nullptr: the constant)
  const double* velocity = nullptr;   // v_ref,k
  const double* feedforward = nullptr;  // u_ff,k
  double constant = 0.0;
};

struct PidLaw {
  PidGains gains;
  Tables tables;
  struct Run {
    PidController controller;
    Tables t;
    double operator()(std::size_t k, double y) {
      if (t.reference == nullptr) [[likely]] return controller.update(t.constant, y);
      if (t.feedforward == nullptr) return controller.update(t.reference[k], y);
      return controller.update(t.reference[k], y, t.feedforward[k]);
    }
  };
  Run start(bool zero_reference) const {
    Tables t = tables;
    if (zero_reference) t = Tables{};
    return Run{PidController(gains), t};
  }
};

struct CascadeLaw {
  CascadeGains gains;
  Tables tables;
  bool velocity_loop = false;  // the velocity PID alone on a velocity set point
  struct Run {
    CascadeController controller;
    Tables t;
    bool velocity_loop;
    double operator()(std::size_t k, double y) {
      if (velocity_loop) return controller.update_velocity(t.constant, y);
      if (t.reference == nullptr) return controller.update(t.constant, y);
      if (t.feedforward == nullptr) return controller.update(t.reference[k], y, t.velocity[k]);
      return controller.update(t.reference[k], y, t.velocity[k], t.feedforward[k]);
    }
  };
  Run start(bool zero_reference) const {
    Tables t = tables;
    if (zero_reference) t = Tables{};
    return Run{CascadeController(gains), t, velocity_loop};
  }
};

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

CandidateEvaluator::CandidateEvaluator(const PlantModel& plant, const TuneSpec& spec, const EvaluationPath& path)
    : plant_(plant), path_(path) {
  const std::string problem = plant_model_problem(plant);
  require(problem.empty(), "plant model: " + problem);
  validate_spec(spec);
  require(std::isfinite(path.extra_delay) && path.extra_delay >= 0.0, "extra delay must be finite and >= 0");
  require(std::isfinite(path.actuator_lag) && path.actuator_lag >= 0.0, "actuator lag must be finite and >= 0");
  require(path.realizations >= 0 && path.realizations <= kMaxRealizations, "realizations must be in 0..64");
  require(path.horizon_fraction > 0.0 && path.horizon_fraction <= 1.0, "horizon fraction must be in (0, 1]");
  spec_ = resolve_spec(spec, plant);
  if (path.horizon_fraction < 1.0) {
    spec_.horizon *= path.horizon_fraction;
    require(spec_.horizon >= 10.0 * spec_.sample_time, "horizon must cover at least 10 samples");
  }
  plant_.delay += path.extra_delay;
  plant_.counts_per_unit = spec_.counts_per_unit;
  if (!path.noise) spec_.noise_stddev = 0.0;
  realizations_ = spec_.noise_stddev > 0.0 ? (path.realizations > 0 ? path.realizations : spec_.noise_realizations) : 1;
  samples_ = sample_count(spec_.horizon, spec_.sample_time);
  if (std::isfinite(spec_.disturbance_time))
    disturbance_samples_ = sample_count(spec_.disturbance_time + spec_.horizon, spec_.sample_time);
  output_.resize(samples_);
  input_.resize(samples_);
  // The noise of every realization, drawn once: each candidate sees the same sequences (common random
  // numbers), and the runs take SampledPlant's fast path with the sensor applied in the controller.
  if (spec_.noise_stddev > 0.0) {
    noise_.resize(static_cast<std::size_t>(realizations_) * samples_);
    for (int r = 0; r < realizations_; ++r) {
      NormalNoise normal(spec_.noise_seed + static_cast<std::uint64_t>(r));
      for (std::size_t k = 0; k < samples_; ++k)
        noise_[static_cast<std::size_t>(r) * samples_ + k] = spec_.noise_stddev * normal.next();
    }
  }
  time_.resize(samples_);
  half_step_.resize(samples_);
  for (std::size_t k = 0; k < samples_; ++k) {
    time_[k] = static_cast<double>(k) * spec_.sample_time;
    half_step_[k] = k == 0 ? 0.0 : 0.5 * (time_[k] - time_[k - 1]);
  }
  reference_.assign(samples_, spec_.step);
  if (profile_run(spec_)) {
    // The profile and its feedforward, from the spec's (nominal) feedforward gains: the controller
    // knows the identified model, not the plant of this member of the uncertainty set.
    const MotionPlan plan(spec_.reference);
    reference_velocity_.resize(samples_);
    if (spec_.feedforward) feedforward_.resize(samples_);
    for (std::size_t k = 0; k < samples_; ++k) {
      const ProfilePoint q = plan.at(time_[k]);
      reference_[k] = q.position;
      reference_velocity_[k] = q.velocity;
      if (!spec_.feedforward) continue;
      const double sign = q.velocity > 0.0 ? 1.0 : (q.velocity < 0.0 ? -1.0 : 0.0);
      feedforward_[k] = spec_.ff_offset + spec_.ff_static * sign + spec_.ff_velocity * q.velocity +
                        spec_.ff_acceleration * q.acceleration;
    }
    move_samples_ = std::min(samples_, sample_count(plan.duration(), spec_.sample_time));
  }
}

TuneMetrics CandidateEvaluator::evaluate(const PidGains& gains) {
  if (pid_gains_problem(gains)[0] != '\0' || gains.Ts != spec_.sample_time) {
    TuneMetrics m;
    m.unstable = true;
    return m;
  }
  Tables tables;
  tables.constant = spec_.step;
  if (profile_run(spec_)) {
    tables.reference = reference_.data();
    tables.velocity = reference_velocity_.data();
    tables.feedforward = feedforward_.empty() ? nullptr : feedforward_.data();
  }
  if (spec_.loop == TuneSpec::Loop::kVelocity)
    return evaluate_law(CascadeLaw{velocity_loop_controller(spec_, gains), tables, true}, gains.u_max);
  return evaluate_law(PidLaw{gains, tables}, gains.u_max);
}

TuneMetrics CandidateEvaluator::evaluate(const CascadeGains& gains) {
  if (cascade_gains_problem(gains)[0] != '\0' || gains.Ts != spec_.sample_time) {
    TuneMetrics m;
    m.unstable = true;
    return m;
  }
  Tables tables;
  tables.constant = spec_.step;
  if (profile_run(spec_)) {
    tables.reference = reference_.data();
    tables.velocity = reference_velocity_.data();
    tables.feedforward = feedforward_.empty() ? nullptr : feedforward_.data();
  }
  return evaluate_law(CascadeLaw{gains, tables, false}, gains.output_limit);
}

template <typename Law>
TuneMetrics CandidateEvaluator::evaluate_law(const Law& law, double u_max) {
  TuneMetrics m;
  // Each realization is judged on its own; the worst figure of each kind counts.
  for (int i = 0; i < realizations_; ++i) {
    TuneMetrics one;
    if (!run_step(law, u_max, one, i)) {
      m.unstable = true;
      return m;
    }
    if (i == 0) {
      m = one;
      continue;
    }
    auto worst = [](double& a, double b) { if (std::isnan(a) || b > a) a = b; };
    auto worst_abs = [](double& a, double b) { if (std::isnan(a) || std::fabs(b) > std::fabs(a)) a = b; };
    auto mean = [i](double& a, double b) { a += (b - a) / static_cast<double>(i + 1); };
    // A figure that does not exist in one realization (never settles) does not exist for the set.
    m.rise_time = std::isnan(one.rise_time) ? one.rise_time : std::max(m.rise_time, one.rise_time);
    m.settling_time = std::isnan(one.settling_time) || std::isnan(m.settling_time)
                          ? TuneMetrics::kNaN
                          : std::max(m.settling_time, one.settling_time);
    if (one.overshoot_percent > m.overshoot_percent) {
      m.overshoot_percent = one.overshoot_percent;
      m.peak = one.peak;
      m.peak_time = one.peak_time;
    }
    if (std::fabs(one.steady_state_error) > std::fabs(m.steady_state_error)) m.final_value = one.final_value;
    worst_abs(m.steady_state_error, one.steady_state_error);
    mean(m.iae, one.iae);
    mean(m.itae, one.itae);
    mean(m.effort, one.effort);
    worst(m.max_abs_input, one.max_abs_input);
    worst(m.saturated_fraction, one.saturated_fraction);
    if (one.hold_reversals > m.hold_reversals) m.hold_reversals = one.hold_reversals;
    m.hold_swing = std::max(m.hold_swing, one.hold_swing);
    m.hunting = m.hunting || one.hunting;
    worst(m.hold_input_stddev, one.hold_input_stddev);
    worst(m.hold_total_variation, one.hold_total_variation);
    worst(m.hold_rail_fraction, one.hold_rail_fraction);
    worst(m.tracking_error, one.tracking_error);
  }
  if (path_.noise_figures) {
    m.noise_figures = true;
    m.input_noise = effective_measurement_noise(spec_, plant_) * noise_gain(law);
  }
  if (disturbance_samples_ > 0 && !run_disturbance(law, m)) m.unstable = true;
  return m;
}

std::size_t CandidateEvaluator::refresh_samples() const {
  if (!(spec_.measurement_refresh > 0.0)) return 1;
  const double n = std::round(spec_.measurement_refresh / spec_.sample_time);
  return n >= 2.0 && n < 1e6 ? static_cast<std::size_t>(n) : 1;
}

template <typename Law>
double CandidateEvaluator::noise_gain(const Law& law) {
  // Impulse response from the measurement to u of the linear loop (no friction, offset, limit or
  // quantization) through the same path; its energy is ‖·‖₂². The impulse comes at k = 1: at k = 0 the
  // controller takes s_{−1} := s_0 and would hide the derivative's response to it.
  PlantModel linear = plant_;
  linear.coulomb = linear.static_friction = linear.offset = 0.0;
  linear.u_max = TuneSpec::kInf;
  linear.counts_per_unit = 0.0;
  // The law without its output limit (the linear loop).
  Law unlimited = law;
  if constexpr (std::is_same_v<Law, PidLaw>) unlimited.gains.u_max = TuneSpec::kInf;
  else {
    unlimited.gains.output_limit = TuneSpec::kInf;
    unlimited.gains.velocity_limit = TuneSpec::kInf;
    unlimited.gains.output_ramp = 0.0;
  }
  const double Ts = spec_.sample_time;
  SimulationOptions options;
  options.duration = effective_horizon(spec_);
  SampledPlant plant(linear, Ts, options);
  auto controller = unlimited.start(true);
  const double alpha = path_.actuator_lag > 0.0 ? 1.0 - std::exp(-Ts / path_.actuator_lag) : 1.0;
  double lagged = 0.0, energy = 0.0;
  // Half the horizon (5 settling limits by default): a loop that meets its settling limit has long
  // forgotten the impulse by then, and one that does not is rejected by its step figures anyway.
  const std::size_t length = std::max<std::size_t>(samples_ / 2, 10);
  const std::size_t refresh = refresh_samples();
  double seen = 0.0;
  const std::size_t n = plant.run(length, [&](std::size_t k, double y) {
    // The impulse lands on a refresh instant, as a sensor's error would.
    const std::size_t impulse = refresh > 1 ? refresh : 1;
    double measured = k == impulse ? y + 1.0 : y;
    if (refresh > 1) {
      if (k % refresh == 0) seen = measured;
      measured = seen;
    }
    const double u = controller(k, measured);
    energy += u * u;
    if (!(energy < 1e300)) return TuneMetrics::kNaN;
    lagged += alpha * (u - lagged);
    return lagged;
  });
  if (n < length || !std::isfinite(energy)) return TuneSpec::kInf;
  return std::sqrt(energy);
}

template <typename Law>
bool CandidateEvaluator::run_step(const Law& law, double u_max, TuneMetrics& m, int realization) {
  const bool velocity_loop = spec_.loop == TuneSpec::Loop::kVelocity;
  SimulationOptions options;
  options.duration = effective_horizon(spec_);
  // The sensor (noise, then quantization) is applied below to the true angle, as SampledPlant would.
  PlantModel motor = plant_;
  motor.counts_per_unit = 0.0;
  const double Ts = spec_.sample_time;
  SampledPlant plant(motor, Ts, options);
  const double counts = plant_.counts_per_unit;
  const double* const noise =
      noise_.empty() ? nullptr : noise_.data() + static_cast<std::size_t>(realization) * samples_;
  const std::size_t refresh = refresh_samples();
  double seen = 0.0;  // the sensor's last delivered value
  auto controller = law.start(false);
  const double alpha = path_.actuator_lag > 0.0 ? 1.0 - std::exp(-Ts / path_.actuator_lag) : 1.0;
  double lagged = 0.0;
  const double r = spec_.step;
  const std::size_t n = samples_;
  const std::size_t final_start = n - final_count(n);
  const std::size_t hold_start = n / 2;
  const double bound = kDivergence * (std::fabs(r) + 1.0);
  const double u_limit = u_max;
  const double threshold = effective_hunting_threshold(spec_);
  double* const y_of = output_.data();

  // The simulation only stores θ_k and u_k; every figure is read off them afterwards, so the loop
  // around the plant's dependency chain stays short.
  double* const u_of = input_.data();
  // Velocity loop: the figures are on the motor's velocity over each sample, (θ_k − θ_{k−1})/Ts.
  double previous_position = 0.0;
  const double position_bound = velocity_loop ? bound * (effective_horizon(spec_) + 1.0) : bound;
  const std::size_t simulated = plant.run(n, [&](std::size_t k, double, double position) {
    if (!(std::fabs(position) <= position_bound)) return TuneMetrics::kNaN;  // diverged (also catches NaN): stop
    if (velocity_loop) {
      y_of[k] = k == 0 ? 0.0 : (position - previous_position) / Ts;
      previous_position = position;
      if (!(std::fabs(y_of[k]) <= bound)) return TuneMetrics::kNaN;
    } else {
      y_of[k] = position;
    }
    double y = noise != nullptr ? position + noise[k] : position;
    if (counts > 0.0) y = SampledPlant::nearest_integer(y * counts) / counts;
    if (refresh > 1) {
      if (k % refresh == 0) seen = y;
      y = seen;
    }
    const double u = controller(k, y);
    if (!std::isfinite(u)) return TuneMetrics::kNaN;
    u_of[k] = u;
    if (alpha == 1.0) return u;
    lagged += alpha * (u - lagged);
    return lagged;
  });
  if (simulated < n) return false;
  double effort = 0.0, max_u = 0.0;
  std::size_t saturated = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double u = u_of[k];
    effort += u * u * Ts;
    max_u = std::max(max_u, std::fabs(u));
    if (std::fabs(u) >= u_limit) ++saturated;
  }
  {
    // The hold (second half): what the actuator sees at standstill. Two passes: a large mean voltage
    // costs no precision.
    const double count = static_cast<double>(n - hold_start);
    double sum = 0.0, square = 0.0, variation = 0.0;
    std::size_t rails = 0;
    for (std::size_t k = hold_start; k < n; ++k) sum += u_of[k];
    const double mean_u = sum / count;
    for (std::size_t k = hold_start; k < n; ++k) {
      square += (u_of[k] - mean_u) * (u_of[k] - mean_u);
      if (k > hold_start) variation += std::fabs(u_of[k] - u_of[k - 1]);
      if (std::fabs(u_of[k]) >= u_limit) ++rails;
    }
    m.hold_input_stddev = std::sqrt(square / count);
    m.hold_total_variation = variation / (std::max(count - 1.0, 1.0) * Ts);
    m.hold_rail_fraction = static_cast<double>(rails) / count;
  }

  double final_sum = 0.0;
  for (std::size_t k = final_start; k < n; ++k) final_sum += y_of[k];
  const double y_init = y_of[0];
  const double y_final = final_sum / static_cast<double>(n - final_start);
  const double delta = y_final - y_init;
  const bool rising = delta > 0.0;
  const double sign = rising ? 1.0 : -1.0;  // beyond a level = in the direction of the step

  // One pass: IAE and ITAE (trapezoidal; at k = 0, t = t_prev = 0 and abs_e_prev = 0 make both terms
  // exactly +0) and the peak, the first sample of the extreme in the step direction.
  // The time grid is the same for every candidate: t_k and the trapezoid weights 0.5·(t_k − t_{k−1})
  // come from tables, with the values the expressions 0.5·h·(…) would compute.
  const double* const time = time_.data();
  const double* const half_step = half_step_.data();
  double iae = 0.0, itae = 0.0, abs_e_prev = 0.0, t_abs_e_prev = 0.0;
  std::size_t peak_k = 0;
  double extreme = sign * y_init;
  const double* const reference = reference_.data();
  for (std::size_t k = 0; k < n; ++k) {
    const double y = y_of[k];
    const double abs_e = std::fabs(reference[k] - y);
    const double t_abs_e = time[k] * abs_e;
    iae += half_step[k] * (abs_e_prev + abs_e);
    itae += half_step[k] * (t_abs_e_prev + t_abs_e);
    abs_e_prev = abs_e;
    t_abs_e_prev = t_abs_e;
    if (sign * y > extreme) {
      extreme = sign * y;
      peak_k = k;
    }
  }
  // Hunting: reversals of the direction of motion in the second half, with their swings.
  int direction = 0;
  double anchor = 0.0, max_swing = 0.0;
  int reversals = 0;
  for (std::size_t k = hold_start + 1; k < n; ++k) {
    const double y_prev = y_of[k - 1];
    const double dy = y_of[k] - y_prev;
    if (dy == 0.0) continue;
    const int d = dy > 0.0 ? 1 : -1;
    if (direction == 0) {
      anchor = y_prev;
    } else if (d != direction) {
      const double swing = std::fabs(y_prev - anchor);
      if (swing >= threshold) {
        ++reversals;
        max_swing = std::max(max_swing, swing);
      }
      anchor = y_prev;
    }
    direction = d;
  }

  m.final_value = y_final;
  m.steady_state_error = r - y_final;
  m.iae = iae;
  m.itae = itae;
  m.effort = effort;
  m.max_abs_input = max_u;
  m.saturated_fraction = std::isfinite(u_limit) ? static_cast<double>(saturated) / static_cast<double>(n)
                                                : TuneMetrics::kNaN;  // no limit: undefined, as metrics.hpp
  // A velocity loop keeps moving: friction cannot make it stick and slip, and the ripple of a
  // velocity estimated from counts is judged by the noise figures instead.
  if (velocity_loop) reversals = 0, max_swing = 0.0;
  m.hold_reversals = reversals;
  m.hold_swing = max_swing;
  m.hunting = reversals >= 2;
  if (move_samples_ > 0 && path_.judge_tracking) {
    m.tracking_run = true;
    double largest = 0.0;
    for (std::size_t k = 0; k < move_samples_; ++k) largest = std::max(largest, std::fabs(reference[k] - y_of[k]));
    m.tracking_error = largest;
  }
  if (!(std::fabs(delta) > 1e-9 * std::max(1.0, std::fabs(r)))) return true;  // never rises: NaN figures

  // First crossing of a level: the first sample at or beyond it, interpolated with the one before.
  auto first_crossing = [&](double level) {
    for (std::size_t k = 0; k < n; ++k) {
      if (!(sign * y_of[k] >= sign * level)) continue;
      if (k == 0) return 0.0;
      const double t = static_cast<double>(k) * Ts;
      return crossing(t - Ts, y_of[k - 1], y_of[k], Ts, level);
    }
    return TuneMetrics::kNaN;
  };
  const double t10 = first_crossing(y_init + 0.1 * delta);
  const double t90 = first_crossing(y_init + 0.9 * delta);
  m.rise_time = t90 - t10;
  m.peak = y_of[peak_k];
  m.peak_time = static_cast<double>(peak_k) * Ts;
  m.overshoot_percent = 100.0 * std::max(0.0, (m.peak - y_final) * sign) / std::fabs(delta);

  // Last exit from the band: the last sample outside it, interpolated on the edge it left by. A profile
  // run: the band ±max_steady_state_error around the distance, timed from the move's end.
  const bool profile = move_samples_ > 0;
  const double band = profile ? spec_.max_steady_state_error : spec_.settling_band * std::fabs(delta);
  const double centre = profile ? r : y_final;
  const double high = centre + band;
  const double low = centre - band;
  std::size_t last = n;
  while (last > 0 && y_of[last - 1] <= high && y_of[last - 1] >= low) --last;
  if (last == 0) {
    m.settling_time = 0.0;
  } else if (last == n || last - 1 >= final_start) {
    // Outside at the last sample, or inside the window that defines y_final (as metrics.hpp: a
    // settling time there would be an artefact of where the run stops).
    m.settling_time = TuneMetrics::kNaN;
  } else {
    const std::size_t j = last - 1;
    const double edge = y_of[j] > high ? high : low;
    m.settling_time = crossing(static_cast<double>(j) * Ts, y_of[j], y_of[j + 1], Ts, edge);
  }
  if (profile && std::isfinite(m.settling_time))
    m.settling_time = std::max(0.0, m.settling_time - time[move_samples_ - 1]);
  return true;
}

template <typename Law>
bool CandidateEvaluator::run_disturbance(const Law& law, TuneMetrics& m) {
  SimulationOptions options;
  options.duration = spec_.disturbance_time + effective_horizon(spec_);
  options.disturbance.time = spec_.disturbance_time;
  options.disturbance.amplitude = spec_.disturbance_amplitude;
  const double Ts = spec_.sample_time;
  SampledPlant plant(plant_, Ts, options);
  // A step (no profile): the load recovery of the loop at rest at the set point.
  Law stepped = law;
  stepped.tables = Tables{};
  stepped.tables.constant = spec_.step;
  auto controller = stepped.start(false);
  const double r = spec_.step;
  const double T = spec_.disturbance_time;
  const double bound = kDivergence * (std::fabs(r) + 1.0);
  const double band = spec_.settling_band * std::fabs(r);
  double peak = 0.0, iae = 0.0, abs_e_prev = 0.0;
  bool started = false;
  double out_t = TuneMetrics::kNaN, out_e = 0.0, next_e = TuneMetrics::kNaN;
  bool any_out = false;
  const std::size_t simulated = plant.run(disturbance_samples_, [&](std::size_t k, double y) {
    if (!(std::fabs(y) <= bound)) return TuneMetrics::kNaN;
    const double u = controller(k, y);
    if (!std::isfinite(u)) return TuneMetrics::kNaN;
    const double t = static_cast<double>(k) * Ts;
    const double abs_e = std::fabs(r - y);
    // The load step acts from T; the first sample at or after T is the first that can show it.
    if (t + kTimeTolerance >= T) {
      if (started) iae += 0.5 * Ts * (abs_e_prev + abs_e);
      started = true;
      peak = std::max(peak, abs_e);
      if (abs_e > band) {
        any_out = true;
        out_t = t;
        out_e = abs_e;
        next_e = TuneMetrics::kNaN;
      } else if (any_out && std::isnan(next_e)) {
        next_e = abs_e;
      }
    }
    abs_e_prev = abs_e;
    return u;
  });
  if (simulated < disturbance_samples_) return false;
  m.disturbance_run = true;
  m.disturbance_peak = peak;
  m.disturbance_iae = iae;
  if (!any_out) m.recovery_time = 0.0;
  else if (std::isnan(next_e)) m.recovery_time = TuneMetrics::kNaN;
  else m.recovery_time = crossing(out_t, out_e, next_e, Ts, band) - T;
  return true;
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

CascadeGains make_cascade(const TuneSpec& spec, const PlantModel& plant, double position_p, double velocity_i,
                          double velocity_p, double velocity_filter_tf) {
  CascadeGains c;
  c.position_p = position_p;
  c.velocity_i = velocity_i;
  c.velocity_p = velocity_p;
  c.velocity_filter_tf = velocity_filter_tf;
  c.Ts = spec.sample_time;
  c.output_limit = effective_u_max(spec, plant);
  c.velocity_limit = spec.velocity_limit;
  c.output_ramp = spec.output_ramp;
  c.integral = spec.cascade_integral;
  return c;
}

CascadeGains velocity_loop_controller(const TuneSpec& spec, const PidGains& gains) {
  CascadeGains c;
  c.velocity_p = gains.kp;
  c.velocity_i = gains.ki;
  c.velocity_d = gains.kd;
  c.velocity_filter_tf = gains.Tf;
  c.Ts = gains.Ts;
  c.output_limit = gains.u_max;
  c.output_ramp = spec.output_ramp;
  c.integral = spec.cascade_integral;
  return c;
}

PidGains velocity_loop_margin_equivalent(const PidGains& gains) {
  PidGains g = gains;
  g.kp = gains.ki;
  g.ki = 0.0;
  g.kd = gains.kp;
  return g;
}

bool needs_margins(const TuneSpec& spec) {
  return spec.min_phase_margin > 0.0 || std::isfinite(spec.max_sensitivity);
}

LoopMargins sampled_margins(const PlantModel& plant, const PidGains& gains) {
  return loop_margins(plant, gains, 0.5 * gains.Ts);
}

LoopMargins spec_margins(const PlantModel& plant, const PidGains& gains, const TuneSpec& spec) {
  const double unmodelled = spec.unmodelled ? spec.extra_delay + spec.actuator_lag : 0.0;
  const double held = spec.measurement_refresh > gains.Ts ? 0.5 * spec.measurement_refresh : 0.0;
  const double extra = 0.5 * gains.Ts + (std::isfinite(unmodelled) ? unmodelled : 0.0) + held;
  // Up to the Nyquist frequency π/Ts: the sampled loop's continuous model (hold = Ts/2 of delay) holds
  // only well below it, so a margin found beyond it would be an artefact. There the delay's phase moves
  // by at most ω_N·T·(10^{1/p} − 1) per grid point; p is chosen to keep that under 0.3 rad.
  MarginGrid grid;
  const double nyquist = kPi / gains.Ts;
  if (nyquist < grid.omega_max) {
    grid.omega_max = nyquist;
    const double total_delay = plant.delay + extra;
    const double needed = nyquist * total_delay * std::log(10.0) / kMaxPhaseStep;
    grid.points_per_decade = static_cast<int>(std::clamp(std::ceil(needed), 40.0, 200.0));
  }
  return loop_margins(plant, gains, extra, grid);
}

Score score(const TuneSpec& spec, const TuneMetrics& m, const LoopMargins* margins) {
  Score s;
  if (m.unstable) {
    s.objective = kUnstableCost;
    s.penalty = 0.0;
    s.cost = kUnstableCost;
    return s;
  }
  const double step = std::fabs(spec.step);
  const double u_ref = std::isfinite(spec.u_max) ? spec.u_max : 1.0;
  s.objective = spec.weight_iae * m.iae / step + spec.weight_itae * m.itae / step +
                spec.weight_effort * m.effort / (u_ref * u_ref);
  if (m.disturbance_run) s.objective += spec.weight_iae * m.disturbance_iae / step;
  Item items[kMaxItems];
  const int count = collect(spec, m, needs_margins(spec) ? margins : nullptr, items);
  bool all_met = true;
  for (int i = 0; i < count; ++i) {
    s.penalty += items[i].violation;
    all_met = all_met && items[i].met;
  }
  // A spec that constrains margins cannot be judged without them.
  if (needs_margins(spec) && margins == nullptr) all_met = false;
  s.cost = s.objective + spec.penalty_weight * s.penalty;
  if (!std::isfinite(s.cost)) s.cost = kUnstableCost;
  s.satisfied = all_met;
  return s;
}

std::vector<Requirement> check_requirements(const TuneSpec& spec, const TuneMetrics& metrics,
                                            const LoopMargins& margins) {
  Item items[kMaxItems];
  const int count = collect(spec, metrics, &margins, items);
  std::vector<Requirement> out;
  if (metrics.unstable) {
    out.push_back({"stable", "-", 0.0, 1.0, 1.0, false});
  }
  for (int i = 0; i < count; ++i) {
    const Item& it = items[i];
    out.push_back({it.name, it.unit, it.limit, it.achieved, it.miss, it.met && !metrics.unstable});
  }
  return out;
}

}  // namespace motortune
