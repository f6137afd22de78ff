// motortune report — what the actuator will see (the gains re-simulated through the sensor) and the
// noise/settling trade-off front.
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "report_internal.hpp"

namespace motortune::report::detail {
namespace {


/// Figures of the controller output u_k over samples [begin, end): its mean, σ about the mean (or, with
/// detrend, about the least-squares line in time), total variation Σ|u_k − u_{k−1}| per second and the
/// fraction of samples with |u| ≥ u_max — the tuner's standstill figures (tune.hpp TuneMetrics).
struct InputFigures {
  double mean = kNaN;             ///< [in]
  double slope = 0.0;             ///< of the fitted line (detrend) [in/s]
  double stddev = kNaN;           ///< [in]
  double total_variation = kNaN;  ///< [in/s]
  double rail_fraction = kNaN;    ///< [-]
};

InputFigures input_figures(const Trajectory& t, std::size_t begin, std::size_t end, double u_max, double Ts, bool detrend) {
  InputFigures f;
  if (end <= begin + 1) return f;
  const double count = static_cast<double>(end - begin);
  double mean_t = 0.0, mean_u = 0.0;
  for (std::size_t k = begin; k < end; ++k) {
    mean_t += t.time[k];
    mean_u += t.input[k];
  }
  mean_t /= count;
  mean_u /= count;
  if (detrend) {
    double stt = 0.0, stu = 0.0;
    for (std::size_t k = begin; k < end; ++k) {
      stt += (t.time[k] - mean_t) * (t.time[k] - mean_t);
      stu += (t.time[k] - mean_t) * (t.input[k] - mean_u);
    }
    f.slope = stt > 0.0 ? stu / stt : 0.0;
  }
  double square = 0.0, variation = 0.0;
  std::size_t rails = 0;
  for (std::size_t k = begin; k < end; ++k) {
    const double residual = t.input[k] - mean_u - f.slope * (t.time[k] - mean_t);
    square += residual * residual;
    if (k > begin) variation += std::fabs(t.input[k] - t.input[k - 1]);
    if (std::fabs(t.input[k]) >= u_max) ++rails;
  }
  f.mean = mean_u;
  f.stddev = std::sqrt(square / count);
  f.total_variation = variation / ((count - 1.0) * Ts);
  f.rail_fraction = static_cast<double>(rails) / count;
  return f;
}

/// The sensor noise the report re-simulates with: model.json's measurement, else the tuned spec's.
std::pair<double, std::string> report_noise(const Inputs& in) {
  const double identified = in.model_sections.measurement ? in.model_sections.measurement->noise_stddev : kNaN;
  if (identified >= 0.0) return {identified, "<code>measurement.noise_stddev</code> of <code>" + escape(in.model_source) + "</code>"};
  const double tuned = in.gains_sections.spec ? in.gains_sections.spec->noise_stddev : kNaN;
  if (tuned >= 0.0) return {tuned, "<code>spec.noise_stddev</code> of <code>" + escape(in.gains_source) + "</code>"};
  return {0.0, "none recorded in either file: a noise-free sensor"};
}

/// Samples of a run judged like the tuner's (t_k < duration; the closing sample at t = duration is not
/// one of the controller's).
std::size_t judged_samples(const Trajectory& t, double duration, double Ts) {
  std::size_t n = 0;
  while (n < t.size() && t.time[n] < duration - 0.5 * Ts) ++n;
  return n;
}

/// The `seconds` (at least 50 samples) of [begin, end) in which u varies most (largest Σ|u_k − u_{k−1}|,
/// the earliest such window), as time and input series: at standstill a quantized sensor flips a count
/// only now and then, and a window chosen blindly may show none of the flips the figures count.
void busiest_window(const Trajectory& t, std::size_t begin, std::size_t end, double seconds, double Ts,
                    std::vector<double>& time, std::vector<double>& input) {
  const std::size_t length = std::min(std::max<std::size_t>(50, static_cast<std::size_t>(std::lround(seconds / Ts))), end - begin);
  if (length == 0) return;
  auto step = [&](std::size_t k) { return k > begin ? std::fabs(t.input[k] - t.input[k - 1]) : 0.0; };
  double variation = 0.0;
  for (std::size_t k = begin + 1; k < begin + length; ++k) variation += step(k);
  double best = variation;
  std::size_t first = begin;
  for (std::size_t start = begin + 1; start + length <= end; ++start) {
    variation += step(start + length - 1) - step(start);  // the window's first step leaves
    if (variation > best * (1 + 1e-12) + 1e-300) {
      best = variation;
      first = start;
    }
  }
  for (std::size_t k = first; k < first + length; ++k) {
    time.push_back(t.time[k]);
    input.push_back(t.input[k]);
  }
}


}  // namespace

void actuator_section(Html& h, const Inputs& in, const io::Units& u, const TuneSpec& spec) {
  const io::GainsSections& gs = in.gains_sections;
  const PidGains& g = in.gains.controller;
  const PlantModel& plant = in.model.plant;
  const std::string iu = escape(u.input), ou = escape(u.output), tu = escape(u.time);
  h.h2("actuator", "What the actuator will see", "actuator");
  const auto [sigma, sigma_source] = report_noise(in);
  SimulationOptions options;
  options.duration = effective_horizon(spec);
  options.measurement.noise_stddev = sigma;
  options.measurement.seed = 1;  // counts_per_unit 0: the plant's
  const std::string sensor =
      "noise σ " + num(sigma, 4) + " " + ou + " (" + sigma_source + "), " +
      (plant.counts_per_unit > 0 ? "quantum " + num(1.0 / plant.counts_per_unit, 4) + " " + ou + " (plant.counts_per_unit)"
                                 : "no quantization (plant.counts_per_unit 0)") +
      ", noise seed 1";
  h.p("The tuned gains re-simulated on the identified nonlinear plant through the identified sensor (" + sensor +
      "): the controller output u at standstill and while moving. A derivative (or a large kp) turns every count "
      "and every noise sample into a voltage step the driver and the motor's windings see.");
  const double Ts = g.Ts;
  const double duration = options.duration;

  // a. Standstill: the step, then the hold (second half of the run, the tuner's hold).
  const Trajectory hold_run = simulate_closed_loop(plant, g, make_step(spec.step), options);
  const std::size_t n = judged_samples(hold_run, duration, Ts);
  const std::size_t hold_start = n / 2;
  const InputFigures still = input_figures(hold_run, hold_start, n, g.u_max, Ts, false);

  // b. Moving: a ramp at a moderate speed, sampled as the controller sees it (r_k = v·t_k).
  const double top_speed = std::fabs(plant.K) * plant.u_max;  // no-load speed at full input [out/s]
  const double speed = std::isfinite(top_speed) && 0.2 * top_speed < 2.0 ? 0.2 * top_speed : 2.0;
  const double direction = spec.step < 0 ? -1.0 : 1.0;
  std::vector<double> ramp;
  for (std::size_t k = 0; static_cast<double>(k) * Ts < duration; ++k) ramp.push_back(direction * speed * static_cast<double>(k) * Ts);
  const Trajectory ramp_run = simulate_closed_loop(plant, g, make_staircase(ramp, Ts), options);
  const std::size_t m = judged_samples(ramp_run, duration, Ts);
  const InputFigures moving = input_figures(ramp_run, m / 2, m, g.u_max, Ts, true);

  // The limits as gains.json states them (null = none); absent from older files.
  const io::SpecExtras none_written{false, kNaN, kNaN, kNaN, false, kNaN, false, kNaN, kNaN, kNaN, kNaN};
  const io::SpecExtras& spec_json = gs.spec ? *gs.spec : none_written;
  const double limit = spec_json.max_input_noise;
  const std::string limit_text = !std::isnan(limit)                 ? num(limit) + " " + iu
                                 : spec_json.max_input_noise_written ? "none"
                                                                     : "not in " + escape(in.gains_source);
  const double rail_limit = spec_json.max_rail_fraction;
  const std::optional<io::StandstillFigures> standstill = gs.metrics ? gs.metrics->standstill : std::nullopt;
  const io::StandstillFigures tuner = standstill.value_or(io::StandstillFigures{kNaN, kNaN, kNaN, kNaN});
  const double predicted = tuner.input_noise_predicted;

  Plot still_plot;
  still_plot.title = "Controller output at standstill (the hold after the step)";
  still_plot.x_label = "time [" + u.time + "]";
  still_plot.y_label = "input [" + u.input + "]";
  std::vector<double> st, su;
  busiest_window(hold_run, hold_start, n, 0.5, Ts, st, su);
  still_plot.series.push_back({"u (controller output)", st, su, kTunedColor, false, 1.2, true});
  still_plot.bands.push_back({still.mean - still.stddev, still.mean + still.stddev, "mean ± σ_u (simulated)", kTunedColor});
  double swing = 0.0;
  for (double v : su) swing = std::max(swing, std::fabs(v - still.mean));
  // The limit is drawn when it keeps the trace readable (within 3× its swing); the table always has it.
  if (std::isfinite(limit) && limit <= 3.0 * std::max(swing, still.stddev)) {
    still_plot.hlines.push_back({still.mean + limit, "mean ± limit " + num(limit, 3) + " " + u.input, kLimitColor});
    still_plot.hlines.push_back({still.mean - limit, "", kLimitColor});
  }
  if (still.rail_fraction > 0.0 && std::isfinite(g.u_max)) {
    still_plot.hlines.push_back({g.u_max, "±u_max", "#555555", false});
    still_plot.hlines.push_back({-g.u_max, "", "#555555", false});
  }
  still_plot.height = 240;
  h.raw(figure(still_plot, "Step of " + num(spec.step) + " " + ou + ", " + num(duration, 3) + " " + tu + " run: the " +
                               num(st.empty() ? 0.0 : st.back() - st.front() + Ts, 3) + " " + tu +
                               " of the hold in which u varies most, held for each sample. The figures below are taken over the whole hold, the run's "
                               "second half from " + num(hold_run.time[hold_start], 4) + " " + tu + " (as the tuner takes them)."));

  Plot move_plot;
  move_plot.title = "Controller output while moving (ramp reference)";
  move_plot.x_label = still_plot.x_label;
  move_plot.y_label = still_plot.y_label;
  std::vector<double> mt, mu;
  busiest_window(ramp_run, m / 2, m, 0.5, Ts, mt, mu);
  std::vector<double> trend(mt.size());
  double mean_t = 0.0;
  for (std::size_t k = m / 2; k < m; ++k) mean_t += ramp_run.time[k];
  mean_t /= static_cast<double>(std::max<std::size_t>(m - m / 2, 1));
  for (std::size_t k = 0; k < mt.size(); ++k) trend[k] = moving.mean + moving.slope * (mt[k] - mean_t);
  move_plot.series.push_back({"u (controller output)", mt, mu, kTunedColor, false, 1.2, true});
  move_plot.series.push_back({"linear trend", mt, trend, "#555555", true, 1.2});
  move_plot.height = 240;
  const std::string speed_choice =
      std::isfinite(top_speed) ? (speed < 2.0 ? "20 % of the no-load speed K·u_max = " + num(top_speed, 3) + " " + ou + "/" + tu +
                                                    ", which is below 2 " + ou + "/" + tu
                                              : "2 " + ou + "/" + tu + ", below 20 % of the no-load speed K·u_max = " +
                                                    num(top_speed, 3) + " " + ou + "/" + tu)
                               : "2 " + ou + "/" + tu + " (the plant has no u_max)";
  h.raw(figure(move_plot, "Ramp reference r = " + num(direction * speed, 3) + " " + ou + "/" + tu + " · t from rest (" + speed_choice +
                              "), " + num(duration, 3) + " " + tu + "; the " +
                              num(mt.empty() ? 0.0 : mt.back() - mt.front() + Ts, 3) + " " + tu +
                              " of the run's second half in which u varies most. σ_u is taken about the least-squares line over the second half of the run."));

  // The numbers: both re-simulations beside the tuner's own figures and the spec's limits.
  const auto pct = [](double v) { return std::isnan(v) ? kNaN : 100.0 * v; };
  const std::string realizations = spec_json.noise_realizations_written
                                       ? ", worst of " + num(spec_json.noise_realizations, 6) + " noise realizations"
                                       : "";
  const std::vector<std::vector<std::string>> rows = {
      {"σ<sub>u</sub> [" + iu + "] (moving: about the trend)", limit_cell(still.stddev, exceeds(still.stddev, limit), 4),
       num(moving.stddev, 4), limit_cell(tuner.input_stddev, exceeds(tuner.input_stddev, limit), 4), limit_text},
      {"predicted σ<sub>u</sub> at standstill, linear sampled loop [" + iu + "]", "—", "—",
       limit_cell(predicted, exceeds(predicted, limit), 4), limit_text},
      {"total variation of u [" + iu + "/" + tu + "]", num(still.total_variation, 4), num(moving.total_variation, 4),
       num(tuner.input_total_variation, 4), "—"},
      {"samples at ±u_max [%]", limit_cell(pct(still.rail_fraction), exceeds(still.rail_fraction, rail_limit)),
       num(pct(moving.rail_fraction), 3), limit_cell(pct(tuner.rail_fraction), exceeds(tuner.rail_fraction, rail_limit)),
       std::isnan(rail_limit) ? "—" : num(pct(rail_limit), 3) + " %"},
      {"mean u [" + iu + "]", num(still.mean, 4), num(moving.mean, 4), "—", "—"}};
  h.raw(table({"", "standstill (re-simulated)", "moving, " + num(speed, 3) + " " + ou + "/" + tu + " (re-simulated)",
               "standstill, tuner (<code>" + escape(in.gains_source) + "</code>" + realizations + ")", "limit"},
              rows));
  if (standstill) {
    const bool within = !exceeds(predicted, limit);
    h.p("Predicted σ<sub>u</sub> at standstill (the linear sampled loop's noise gain times the σ the controller sees, the "
        "figure the tuner limits): <b>" + num(predicted, 4) + " " + iu + "</b> against the limit " + limit_text +
        (std::isfinite(limit) ? (within ? " — <span class=\"ok\">within</span>." : " — <span class=\"miss\">over the limit</span>.")
                              : "."));
  } else {
    h.p("<code>" + escape(in.gains_source) + "</code> has no standstill figures (tuned without the measurement path, or "
        "written before tune computed them); the re-simulations above are the report's own.");
  }
}

// --- the noise/settling trade-off ---------------------------------------------------------------------

void tradeoff_section(Html& h, const Inputs& in, const io::Units& u) {
  const std::vector<io::TradeoffEntry>& front = in.gains_sections.tradeoff;
  if (front.empty()) return;
  const std::string iu = escape(u.input), tu = escape(u.time);
  h.h2("tradeoff", "Speed against actuator noise", "trade-off");
  Plot p;
  p.title = "Settling time against the predicted standstill noise of u";
  p.x_label = "predicted σ_u at standstill [" + u.input + "]";
  p.y_label = "settling time [" + u.time + "]";
  std::vector<std::pair<double, double>> line;
  std::vector<std::vector<std::string>> rows;
  bool labelled_met = false, labelled_missed = false;
  const bool held = std::any_of(front.begin(), front.end(), [](const io::TradeoffEntry& q) { return q.has_hold_input_stddev; });
  double chosen_limit = kNaN;
  for (const io::TradeoffEntry& q : front) {
    const double limit = q.max_input_noise, x = q.input_noise, y = q.settling_time;
    const bool met = q.satisfied;
    const bool chosen = q.chosen;
    if (chosen) chosen_limit = limit;
    if (std::isfinite(x) && std::isfinite(y)) {
      line.emplace_back(x, y);
      Marker marker{x, y, "", met ? kTunedColor : "#999999"};
      if (chosen) {
        marker.label = "chosen (limit " + num(limit, 3) + " " + u.input + ")";
        marker.color = kLimitColor;
      } else if (met && !labelled_met) {
        marker.label = "spec met";
        labelled_met = true;
      } else if (!met && !labelled_missed) {
        marker.label = "spec missed";
        labelled_missed = true;
      }
      p.markers.push_back(marker);
    }
    std::vector<std::string> row = {std::isnan(limit) ? "none" : num(limit, 4), num(q.kp, 4), num(q.ki, 4), num(q.kd, 4),
                                    num(q.Tf, 3), num(y, 4), num(q.overshoot, 3), num(x, 4)};
    if (held) row.push_back(num(q.hold_input_stddev, 4));
    row.push_back(num(q.ms, 3));
    row.push_back(met ? "<span class=\"ok\">yes</span>" : "<span class=\"miss\">no</span>");
    row.push_back(chosen ? "<b>◀ chosen</b>" : "");
    if (chosen) row[0] = "<b>" + row[0] + "</b>";
    rows.push_back(row);
  }
  const std::string rerun = "To take another point, re-run <code>motortune tune</code> (or <code>autotune</code>) with "
                            "<code>--max-input-noise L</code>, L the point's limit; the gains may differ from the table's "
                            "where your settling-time limit binds, and the full budget may improve on them.";
  if (!line.empty()) {
    std::sort(line.begin(), line.end());
    Series s{"front", {}, {}, "#999999", false, 1.0};
    for (const auto& [x, y] : line) {
      s.x.push_back(x);
      s.y.push_back(y);
    }
    p.series.push_back(s);
    if (std::isfinite(chosen_limit)) p.vlines.push_back({chosen_limit, "chosen limit " + num(chosen_limit, 3) + " " + u.input, kLimitColor});
    // From 0, with room beyond the last point so no marker sits on the frame (noise and times are ≥ 0).
    double x_hi = std::isfinite(chosen_limit) ? chosen_limit : 0.0, y_hi = 0.0;
    for (const auto& [x, y] : line) {
      x_hi = std::max(x_hi, x);
      y_hi = std::max(y_hi, y);
    }
    if (x_hi > 0.0) p.x_min = 0.0, p.x_max = 1.08 * x_hi;
    if (y_hi > 0.0) p.y_min = 0.0, p.y_max = 1.1 * y_hi;
    p.height = 300;
    h.raw(figure(p, std::to_string(front.size()) + " points over the standstill noise limit L: each is the spec re-tuned "
                    "with that L and no settling- or rise-time limit (half the search budget), so its settling time "
                    "shows what that noise level buys; the chosen point is the tuned result itself. " + rerun));
  } else {
    h.p("No point of the front has both a settling time and a predicted σ<sub>u</sub> to plot. " + rerun);
  }
  std::vector<std::string> header = {"limit L [" + iu + "]", "kp", "ki", "kd", "Tf [" + tu + "]", "settling [" + tu + "]",
                                     "overshoot [%]", "predicted σ<sub>u</sub> [" + iu + "]"};
  if (held) header.push_back("simulated σ<sub>u</sub> [" + iu + "]");
  header.insert(header.end(), {"Ms", "meets spec", ""});
  h.raw(table(header, rows));
}

}  // namespace motortune::report::detail
