// Scoring a candidate against the spec (objective + penalty) and the requirement table, with the loop
// margins they need. Pure numerics (no NLopt).
#include <algorithm>
#include <cmath>
#include <vector>

#include "motortune/design.hpp"
#include "motortune/tune.hpp"

namespace motortune {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxPhaseStep = 0.3;  // [rad] largest phase change of the delay between margin-grid points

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


}  // namespace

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
