// Candidate evaluation for tuning: online step figures on the nonlinear plant, requirements, score.
// No NLopt here (see search.cpp).
#include <algorithm>
#include <cmath>
#include <string>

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
constexpr int kMaxItems = 9;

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

}  // namespace

TuneSpec resolve_spec(const TuneSpec& spec, const PlantModel& plant) {
  TuneSpec s = spec;
  if (std::isnan(s.max_settling_time)) s.max_settling_time = 5.0 * plant.tau + 10.0 * plant.delay;
  s.max_steady_state_error = effective_steady_state_error(s);
  s.horizon = effective_horizon(s);
  s.hunting_threshold = effective_hunting_threshold(s);
  s.u_max = effective_u_max(s, plant);
  return s;
}

double effective_horizon(const TuneSpec& spec) {
  if (spec.horizon > 0.0) return spec.horizon;
  return std::isfinite(spec.max_settling_time) ? 10.0 * spec.max_settling_time : 2.0;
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
}

CandidateEvaluator::CandidateEvaluator(const PlantModel& plant, const TuneSpec& spec) : plant_(plant) {
  const std::string problem = plant_model_problem(plant);
  require(problem.empty(), "plant model: " + problem);
  validate_spec(spec);
  spec_ = resolve_spec(spec, plant);
  samples_ = sample_count(spec_.horizon, spec_.sample_time);
  if (std::isfinite(spec_.disturbance_time))
    disturbance_samples_ = sample_count(spec_.disturbance_time + spec_.horizon, spec_.sample_time);
  rise_records_.resize(samples_);
  fall_records_.resize(samples_);
  upper_records_.resize(samples_);
  lower_records_.resize(samples_);
}

TuneMetrics CandidateEvaluator::evaluate(const PidGains& gains) {
  TuneMetrics m;
  if (pid_gains_problem(gains)[0] != '\0' || gains.Ts != spec_.sample_time) {
    m.unstable = true;
    return m;
  }
  if (!run_step(gains, m)) {
    m.unstable = true;
    return m;
  }
  if (disturbance_samples_ > 0 && !run_disturbance(gains, m)) m.unstable = true;
  return m;
}

bool CandidateEvaluator::run_step(const PidGains& gains, TuneMetrics& m) {
  SimulationOptions options;
  options.duration = effective_horizon(spec_);
  SampledPlant plant(plant_, gains.Ts, options);
  PidController controller(gains);
  const double r = spec_.step;
  const double Ts = gains.Ts;
  const std::size_t n = samples_;
  const std::size_t final_start = n - final_count(n);
  const std::size_t hold_start = n / 2;
  const double bound = kDivergence * (std::fabs(r) + 1.0);
  const double u_limit = gains.u_max;
  const double threshold = effective_hunting_threshold(spec_);

  Record* rise = rise_records_.data();
  Record* fall = fall_records_.data();
  Record* upper = upper_records_.data();
  Record* lower = lower_records_.data();
  std::size_t rise_n = 0, fall_n = 0, upper_n = 0, lower_n = 0;
  double iae = 0.0, itae = 0.0, effort = 0.0, max_u = 0.0, final_sum = 0.0;
  std::size_t saturated = 0;
  double y_prev = 0.0, abs_e_prev = 0.0, t_prev = 0.0;
  int direction = 0;
  double anchor = 0.0, max_swing = 0.0;
  int reversals = 0;

  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * Ts;
    const double y = plant.measure();
    if (!(std::fabs(y) <= bound)) return false;  // also catches NaN
    const double u = controller.update(r, y);
    if (!std::isfinite(u)) return false;
    const double abs_e = std::fabs(r - y);
    if (k > 0) {
      const double h = t - t_prev;
      iae += 0.5 * h * (abs_e_prev + abs_e);
      itae += 0.5 * h * (t_prev * abs_e_prev + t * abs_e);
    }
    effort += u * u * Ts;
    max_u = std::max(max_u, std::fabs(u));
    if (std::fabs(u) >= u_limit) ++saturated;
    // Prefix extremum records: the first crossing of any level lies on one of them.
    if (rise_n == 0 || y > rise[rise_n - 1].y) rise[rise_n++] = {t, y, k > 0 ? y_prev : y};
    if (fall_n == 0 || y < fall[fall_n - 1].y) fall[fall_n++] = {t, y, k > 0 ? y_prev : y};
    // Suffix extremum stacks: the last sample above (below) any level stays on them.
    if (upper_n > 0) upper[upper_n - 1].neighbour = y;
    while (upper_n > 0 && upper[upper_n - 1].y <= y) --upper_n;
    upper[upper_n++] = {t, y, TuneMetrics::kNaN};
    if (lower_n > 0) lower[lower_n - 1].neighbour = y;
    while (lower_n > 0 && lower[lower_n - 1].y >= y) --lower_n;
    lower[lower_n++] = {t, y, TuneMetrics::kNaN};
    if (k >= final_start) final_sum += y;
    if (k > hold_start) {
      const double dy = y - y_prev;
      if (dy != 0.0) {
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
    }
    plant.apply(u);
    y_prev = y;
    abs_e_prev = abs_e;
    t_prev = t;
  }

  const double y_init = rise[0].y;
  const double y_final = final_sum / static_cast<double>(n - final_start);
  const double delta = y_final - y_init;
  m.final_value = y_final;
  m.steady_state_error = r - y_final;
  m.iae = iae;
  m.itae = itae;
  m.effort = effort;
  m.max_abs_input = max_u;
  m.saturated_fraction = std::isfinite(u_limit) ? static_cast<double>(saturated) / static_cast<double>(n)
                                                : TuneMetrics::kNaN;  // no limit: undefined, as metrics.hpp
  m.hold_reversals = reversals;
  m.hold_swing = max_swing;
  m.hunting = reversals >= 2;
  if (!(std::fabs(delta) > 1e-9 * std::max(1.0, std::fabs(r)))) return true;  // never rises: NaN figures

  const bool rising = delta > 0.0;
  const Record* records = rising ? rise : fall;
  const std::size_t records_n = rising ? rise_n : fall_n;
  // First crossing of a level: the first record at or beyond it (records are monotone).
  auto first_crossing = [&](double level) {
    const Record* end = records + records_n;
    const Record* hit = rising ? std::partition_point(records, end, [&](const Record& e) { return e.y < level; })
                               : std::partition_point(records, end, [&](const Record& e) { return e.y > level; });
    if (hit == end) return TuneMetrics::kNaN;
    if (hit == records) return hit->t;
    return crossing(hit->t - Ts, hit->neighbour, hit->y, Ts, level);
  };
  const double t10 = first_crossing(y_init + 0.1 * delta);
  const double t90 = first_crossing(y_init + 0.9 * delta);
  m.rise_time = t90 - t10;
  const Record& peak = records[records_n - 1];
  m.peak = peak.y;
  m.peak_time = peak.t;
  m.overshoot_percent = 100.0 * std::max(0.0, (peak.y - y_final) * (rising ? 1.0 : -1.0)) / std::fabs(delta);

  // Last exit from the band: upper stack values decrease from bottom to top, lower ones increase, so
  // the samples beyond each edge are a prefix of the stack; its last element is the latest such sample.
  const double band = spec_.settling_band * std::fabs(delta);
  const double high = y_final + band;
  const double low = y_final - band;
  const Record* up_end = std::partition_point(upper, upper + upper_n, [&](const Record& e) { return e.y > high; });
  const Record* low_end = std::partition_point(lower, lower + lower_n, [&](const Record& e) { return e.y < low; });
  const Record* up_last = up_end == upper ? nullptr : up_end - 1;
  const Record* low_last = low_end == lower ? nullptr : low_end - 1;
  const Record* last = up_last;
  double edge = high;
  if (low_last != nullptr && (last == nullptr || low_last->t > last->t)) {
    last = low_last;
    edge = low;
  }
  if (last == nullptr) {
    m.settling_time = 0.0;
  } else if (std::isnan(last->neighbour) || std::nearbyint(last->t / Ts) >= static_cast<double>(final_start)) {
    // Outside at the last sample, or inside the window that defines y_final (as metrics.hpp: a
    // settling time there would be an artefact of where the run stops).
    m.settling_time = TuneMetrics::kNaN;
  } else {
    m.settling_time = crossing(last->t, last->y, last->neighbour, Ts, edge);
  }
  return true;
}

bool CandidateEvaluator::run_disturbance(const PidGains& gains, TuneMetrics& m) {
  SimulationOptions options;
  options.duration = spec_.disturbance_time + effective_horizon(spec_);
  options.disturbance.time = spec_.disturbance_time;
  options.disturbance.amplitude = spec_.disturbance_amplitude;
  SampledPlant plant(plant_, gains.Ts, options);
  PidController controller(gains);
  const double r = spec_.step;
  const double Ts = gains.Ts;
  const double T = spec_.disturbance_time;
  const double bound = kDivergence * (std::fabs(r) + 1.0);
  const double band = spec_.settling_band * std::fabs(r);
  double peak = 0.0, iae = 0.0, abs_e_prev = 0.0;
  bool started = false;
  double out_t = TuneMetrics::kNaN, out_e = 0.0, next_e = TuneMetrics::kNaN;
  bool any_out = false;
  for (std::size_t k = 0; k < disturbance_samples_; ++k) {
    const double t = static_cast<double>(k) * Ts;
    const double y = plant.measure();
    if (!(std::fabs(y) <= bound)) return false;
    const double u = controller.update(r, y);
    if (!std::isfinite(u)) return false;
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
    plant.apply(u);
    abs_e_prev = abs_e;
  }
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
  return g;
}

bool needs_margins(const TuneSpec& spec) {
  return spec.min_phase_margin > 0.0 || std::isfinite(spec.max_sensitivity);
}

LoopMargins sampled_margins(const PlantModel& plant, const PidGains& gains) {
  return loop_margins(plant, gains, 0.5 * gains.Ts);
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
