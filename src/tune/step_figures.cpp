// The step figures of one simulated run, read off the stored output and controller output after the
// simulation (so the loop around the plant's dependency chain stays short). Pure numerics, no
// allocation: the tuner calls this for every candidate and realization.
#include <algorithm>
#include <cmath>

#include "tune_internal.hpp"

namespace motortune::tune_detail {
namespace {

// Effort, the largest input, the saturated fraction, and the hold's input figures (second half: what
// the actuator sees at standstill; two passes, so a large mean voltage costs no precision).
void input_figures(const StepTrace& tr, TuneMetrics& m) {
  const double* const u_of = tr.u;
  const std::size_t n = tr.n;
  double effort = 0.0, max_u = 0.0;
  std::size_t saturated = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double u = u_of[k];
    effort += u * u * tr.Ts;
    max_u = std::max(max_u, std::fabs(u));
    if (std::fabs(u) >= tr.u_limit) ++saturated;
  }
  m.effort = effort;
  m.max_abs_input = max_u;
  m.saturated_fraction = std::isfinite(tr.u_limit) ? static_cast<double>(saturated) / static_cast<double>(n)
                                                   : TuneMetrics::kNaN;  // no limit: undefined, as metrics.hpp
  const std::size_t hold_start = n / 2;
  const double count = static_cast<double>(n - hold_start);
  double sum = 0.0, square = 0.0, variation = 0.0;
  std::size_t rails = 0;
  for (std::size_t k = hold_start; k < n; ++k) sum += u_of[k];
  const double mean_u = sum / count;
  for (std::size_t k = hold_start; k < n; ++k) {
    square += (u_of[k] - mean_u) * (u_of[k] - mean_u);
    if (k > hold_start) variation += std::fabs(u_of[k] - u_of[k - 1]);
    if (std::fabs(u_of[k]) >= tr.u_limit) ++rails;
  }
  m.hold_input_stddev = std::sqrt(square / count);
  m.hold_total_variation = variation / (std::max(count - 1.0, 1.0) * tr.Ts);
  m.hold_rail_fraction = static_cast<double>(rails) / count;
}

// IAE and ITAE (trapezoidal; at k = 0, t = t_prev = 0 and abs_e_prev = 0 make both terms exactly +0),
// and the peak: the first sample of the extreme in the step direction (sign). The time grid is the
// same for every candidate: t_k and the trapezoid weights come from tables, with the values the
// expressions 0.5·h·(…) would compute. Returns the peak's sample.
std::size_t error_integrals(const StepTrace& tr, double sign, TuneMetrics& m) {
  double iae = 0.0, itae = 0.0, abs_e_prev = 0.0, t_abs_e_prev = 0.0;
  std::size_t peak_k = 0;
  double extreme = sign * tr.y[0];
  for (std::size_t k = 0; k < tr.n; ++k) {
    const double y = tr.y[k];
    const double abs_e = std::fabs(tr.reference[k] - y);
    const double t_abs_e = tr.time[k] * abs_e;
    iae += tr.half_step[k] * (abs_e_prev + abs_e);
    itae += tr.half_step[k] * (t_abs_e_prev + t_abs_e);
    abs_e_prev = abs_e;
    t_abs_e_prev = t_abs_e;
    if (sign * y > extreme) {
      extreme = sign * y;
      peak_k = k;
    }
  }
  m.iae = iae;
  m.itae = itae;
  return peak_k;
}

// Hunting: reversals of the direction of motion in the second half, with their swings. A velocity loop
// keeps moving: friction cannot make it stick and slip, and the ripple of a velocity estimated from
// counts is judged by the noise figures instead.
void hunting_figures(const StepTrace& tr, TuneMetrics& m) {
  int direction = 0;
  double anchor = 0.0, max_swing = 0.0;
  int reversals = 0;
  for (std::size_t k = tr.n / 2 + 1; k < tr.n; ++k) {
    const double y_prev = tr.y[k - 1];
    const double dy = tr.y[k] - y_prev;
    if (dy == 0.0) continue;
    const int d = dy > 0.0 ? 1 : -1;
    if (direction == 0) {
      anchor = y_prev;
    } else if (d != direction) {
      const double swing = std::fabs(y_prev - anchor);
      if (swing >= tr.hunting_threshold) {
        ++reversals;
        max_swing = std::max(max_swing, swing);
      }
      anchor = y_prev;
    }
    direction = d;
  }
  if (tr.velocity_loop) reversals = 0, max_swing = 0.0;
  m.hold_reversals = reversals;
  m.hold_swing = max_swing;
  m.hunting = reversals >= 2;
}

// Rise time (10–90 %), overshoot and settling time of a run that moved by delta from y_init.
void shape_figures(const StepTrace& tr, double y_init, double y_final, std::size_t peak_k, TuneMetrics& m) {
  const std::size_t n = tr.n;
  const double* const y_of = tr.y;
  const double Ts = tr.Ts;
  const double delta = y_final - y_init;
  const double sign = delta > 0.0 ? 1.0 : -1.0;  // beyond a level = in the direction of the step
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
  const bool profile = tr.move_samples > 0;
  const double band = profile ? tr.profile_band : tr.settling_band * std::fabs(delta);
  const double centre = profile ? tr.step : y_final;
  const double high = centre + band;
  const double low = centre - band;
  const std::size_t final_start = n - final_count(n);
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
    m.settling_time = std::max(0.0, m.settling_time - tr.time[tr.move_samples - 1]);
}

}  // namespace

void read_step_figures(const StepTrace& tr, TuneMetrics& m) {
  const std::size_t n = tr.n;
  const std::size_t final_start = n - final_count(n);
  input_figures(tr, m);
  double final_sum = 0.0;
  for (std::size_t k = final_start; k < n; ++k) final_sum += tr.y[k];
  const double y_init = tr.y[0];
  const double y_final = final_sum / static_cast<double>(n - final_start);
  const double delta = y_final - y_init;
  const double sign = delta > 0.0 ? 1.0 : -1.0;
  const std::size_t peak_k = error_integrals(tr, sign, m);
  hunting_figures(tr, m);
  m.final_value = y_final;
  m.steady_state_error = tr.step - y_final;
  if (tr.move_samples > 0 && tr.judge_tracking) {
    m.tracking_run = true;
    double largest = 0.0;
    for (std::size_t k = 0; k < tr.move_samples; ++k)
      largest = std::max(largest, std::fabs(tr.reference[k] - tr.y[k]));
    m.tracking_error = largest;
  }
  if (!(std::fabs(delta) > 1e-9 * std::max(1.0, std::fabs(tr.step)))) return;  // never rises: NaN figures
  shape_figures(tr, y_init, y_final, peak_k, m);
}

}  // namespace motortune::tune_detail
