// Candidate evaluation for tuning: the nonlinear plant and its sensor, simulated with the exact discrete
// controller; the step figures are read off the run by step_figures.cpp, scored by score.cpp.
// No NLopt here (see search.cpp).
#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>

#include "motortune/error.hpp"
#include "motortune/simulation.hpp"
#include "motortune/tune.hpp"
#include "tune_internal.hpp"

namespace motortune {
namespace {

using tune_detail::crossing;
using tune_detail::kMaxRealizations;
using tune_detail::kTimeTolerance;
using tune_detail::profile_run;
using tune_detail::require;
using tune_detail::sample_count;

// A position this many step amplitudes away has diverged (saturated plants cannot get here, linear
// unstable ones get here fast).
constexpr double kDivergence = 1e3;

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

// What a run reads: the profile's tables, or the constant set point of a step.
Tables run_tables(const TuneSpec& spec, const std::vector<double>& reference, const std::vector<double>& velocity,
                  const std::vector<double>& feedforward) {
  Tables tables;
  tables.constant = spec.step;
  if (profile_run(spec)) {
    tables.reference = reference.data();
    tables.velocity = velocity.data();
    tables.feedforward = feedforward.empty() ? nullptr : feedforward.data();
  }
  return tables;
}

}  // namespace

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
  const Tables tables = run_tables(spec_, reference_, reference_velocity_, feedforward_);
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
  const Tables tables = run_tables(spec_, reference_, reference_velocity_, feedforward_);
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
  tune_detail::StepTrace trace;
  trace.y = y_of;
  trace.u = u_of;
  trace.time = time_.data();
  trace.half_step = half_step_.data();
  trace.reference = reference_.data();
  trace.n = n;
  trace.move_samples = move_samples_;
  trace.Ts = Ts;
  trace.step = r;
  trace.u_limit = u_limit;
  trace.hunting_threshold = threshold;
  trace.settling_band = spec_.settling_band;
  trace.profile_band = spec_.max_steady_state_error;
  trace.velocity_loop = velocity_loop;
  trace.judge_tracking = path_.judge_tracking;
  tune_detail::read_step_figures(trace, m);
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

}  // namespace motortune
