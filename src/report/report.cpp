#include "motortune/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "motortune/design.hpp"
#include "motortune/error.hpp"
#include "motortune/io/gain_export.hpp"
#include "motortune/report/svg_plot.hpp"
#include "motortune/simulation.hpp"
#include "report_internal.hpp"

namespace motortune::report {
namespace detail {
namespace {

/// The unmodelled-dynamics set the tuner judged the gains on (gains.json "uncertainty_set"): one row per
/// plant, the nominal model first; a figure over its limit and the missed requirements in red.
void uncertainty_table(Html& h, const Inputs& in, const io::Units& u, const TuneSpec& spec) {
  const io::GainsSections& gs = in.gains_sections;
  if (gs.uncertainty_set.empty()) return;
  const double sse_limit = effective_steady_state_error(spec);
  auto figures = [&](const std::optional<io::StepFigures>& m, std::vector<std::string>& row) {
    const double os = m ? m->overshoot : kNaN, settle = m ? m->settling_time : kNaN, sse = m ? m->steady_state_error : kNaN;
    row.push_back(limit_cell(os, exceeds(os, spec.max_overshoot)));
    row.push_back(limit_cell(settle, exceeds(settle, spec.max_settling_time)));
    row.push_back(limit_cell(sse, exceeds(std::fabs(sse), sse_limit)));
  };
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> nominal = {"<b>nominal model</b>", num(in.model.plant.K, 4), num(in.model.plant.tau, 4),
                                      num(in.model.plant.delay, 3), "0"};
  figures(gs.metrics, nominal);
  std::string nominal_misses;
  for (const io::RequirementEntry& r : gs.requirements)
    if (!r.met) nominal_misses += (nominal_misses.empty() ? "" : ", ") + escape(requirement_label(r.name));
  nominal.push_back(nominal_misses.empty() ? "<span class=\"ok\">met</span>" : "<span class=\"miss\">missed: " + nominal_misses + "</span>");
  rows.push_back(nominal);
  for (const io::SetMemberEntry& member : gs.uncertainty_set) {
    std::vector<std::string> row = {escape(member.name), num(member.K, 4), num(member.tau, 4), num(member.delay, 3),
                                    num(member.actuator_lag, 3)};
    figures(member.metrics, row);
    std::string misses;
    for (const std::string& name : member.missed) misses += (misses.empty() ? "" : ", ") + escape(requirement_label(name));
    row.push_back(member.satisfied && misses.empty()
                      ? "<span class=\"ok\">met</span>"
                      : "<span class=\"miss\">missed" + (misses.empty() ? std::string() : ": " + misses) + "</span>");
    rows.push_back(row);
  }
  std::string what = "the plants the tuner judged the gains on besides the model";
  if (gs.spec && gs.spec->uncertainty_written) {
    const io::SpecExtras& x = *gs.spec;
    what += ": K and τ ±" + num(100 * x.uncertainty_K, 3) + " % / ±" + num(100 * x.uncertainty_tau, 3) + " %, " +
            num(x.uncertainty_delay, 3) + " " + escape(u.time) + " more delay, an actuator lag of " + num(x.uncertainty_lag, 3) +
            " " + escape(u.time);
  }
  h.p("Uncertainty set (" + what + "). The delay column is the plant's whole input delay; figures over a spec limit in red. "
      "The K/τ corners are simulated with one noise realization and without the standstill figures.");
  h.raw(table({"plant", "K", "τ [" + escape(u.time) + "]", "delay [" + escape(u.time) + "]", "lag [" + escape(u.time) + "]",
               "overshoot [%]", "settling [" + escape(u.time) + "]", "ss error [" + escape(u.output) + "]", "spec"},
              rows));
}

}  // namespace

void controller_section(Html& h, const Inputs& in, const io::Units& u, const TuneSpec& spec) {
  const io::GainsSections& gs = in.gains_sections;
  const PidGains& g = in.gains.controller;
  h.h2("controller", "Tuned controller", "controller");
  const bool satisfied = gs.satisfied.value_or(false);
  if (gs.satisfied)
    h.p(satisfied ? "<span class=\"ok\">✔ The tuned controller meets every requirement of the spec on the identified nonlinear plant.</span>"
                  : "<span class=\"miss\">✘ The spec cannot be met; this is the best compromise found (misses below).</span>");
  // Tune's notes (gains that ended on a search bound) qualify the gains themselves: shown before them.
  if (!gs.notes.empty()) {
    h.raw("<div class=\"notes\"><b>Notes from the tuner</b><ul>");
    for (const std::string& n : gs.notes) h.raw("<li>" + escape(n) + "</li>");
    h.raw("</ul></div>\n");
  }
  const std::string e = u.input + "/" + u.output;
  h.raw(table({"form", "gains", "filter, limits"},
              {{"parallel: kp + ki/s + kd·s/(Tf·s + 1)",
                "kp " + num(g.kp, 6) + " " + escape(e) + "<br>ki " + num(g.ki, 6) + " " + escape(e) + "/" + escape(u.time) +
                    "<br>kd " + num(g.kd, 6) + " " + escape(e) + "·" + escape(u.time),
                "Tf " + num(g.Tf, 4) + " " + escape(u.time) + "<br>Ts " + num(g.Ts, 4) + " " + escape(u.time) +
                    "<br>u_max " + num(g.u_max, 4) + " " + escape(u.input)},
               {"standard: kp(1 + 1/(Ti·s) + Td·s)",
                "kp " + num(g.kp, 6) + "<br>Ti " + num(g.ki != 0 ? g.kp / g.ki : std::numeric_limits<double>::infinity(), 6) +
                    " " + escape(u.time) + "<br>Td " + num(g.kp != 0 ? g.kd / g.kp : kNaN, 6) + " " + escape(u.time),
                std::string("anti-windup ") + to_string(g.anti_windup) + "<br>derivative on " +
                    to_string(g.derivative_on) + "<br>set-point weight " + num(g.setpoint_weight, 4)}}));
  if (!gs.requirements.empty()) {
    std::vector<std::vector<std::string>> rows;
    for (const io::RequirementEntry& r : gs.requirements) {
      const bool met = r.met;
      // Requirement units are written generically ("out", "in"); show the log's own.
      std::string unit = r.unit;
      if (unit == "out") unit = u.output;
      else if (unit == "in") unit = u.input;
      else if (unit == "-") unit = "";
      rows.push_back({requirement_label(r.name), num(r.limit) + " " + escape(unit), num(r.achieved) + " " + escape(unit),
                      met ? "<span class=\"ok\">met</span>" : "<span class=\"miss\">missed by " + num(r.miss) + "</span>"});
    }
    h.p("Specification vs achieved (on the identified nonlinear plant, exact discrete controller):");
    h.raw(table({"requirement", "limit", "achieved", ""}, rows));
  }
  h.raw("<details open><summary>Ready-to-paste gains</summary>");
  for (const auto& [name, format] : {std::pair{"C header (firmware)", io::ExportFormat::kCHeader},
                                     std::pair{"ros2_control (control_toolbox) YAML", io::ExportFormat::kRos2Yaml},
                                     std::pair{"JSON", io::ExportFormat::kJson}}) {
    h.raw(std::string("<h4>") + name + "</h4><pre>" + escape(io::export_gains(g, format)) + "</pre>");
  }
  h.raw("</details>\n");

  const double span = plot_span(spec, gs.metrics);
  const Trajectory t = step_run(in.model.plant, g, spec, effective_horizon(spec), false);
  std::vector<double> time, y, r, uu;
  for (std::size_t k = 0; k < t.size() && t.time[k] <= span; ++k) {
    time.push_back(t.time[k]);
    y.push_back(t.output[k]);
    r.push_back(t.reference[k]);
    uu.push_back(t.input[k]);
  }
  Plot step;
  step.title = "Closed-loop step response with the spec envelope";
  step.x_label = "time [" + u.time + "]";
  step.y_label = position_label(u);
  step.series.push_back({"reference", time, r, "#555555", true, 1.2, true});
  step.series.push_back({"tuned controller", time, y, kTunedColor});
  const double a = spec.step;
  if (std::isfinite(spec.max_overshoot))
    step.hlines.push_back({a * (1 + spec.max_overshoot / 100.0), "overshoot limit " + num(spec.max_overshoot, 3) + " %", kLimitColor});
  step.bands.push_back({a - std::fabs(a) * spec.settling_band, a + std::fabs(a) * spec.settling_band,
                        "±" + num(100 * spec.settling_band, 2) + " % settling band", "#009E73"});
  const double sse = effective_steady_state_error(spec);
  if (std::isfinite(sse)) step.bands.push_back({a - sse, a + sse, "steady-state band ±" + num(sse, 3) + " " + u.output, "#E69F00"});
  if (std::isfinite(spec.max_rise_time)) step.vlines.push_back({spec.max_rise_time, "rise-time limit", "#56B4E9"});
  if (std::isfinite(spec.max_settling_time)) step.vlines.push_back({spec.max_settling_time, "settling-time limit", "#009E73"});
  h.raw(figure(step, "Re-simulation of <code>" + escape(in.gains_source) + "</code> on the identified plant: step of " +
                         num(a) + " " + escape(u.output) + ", " + num(span, 3) + " s shown of the " +
                         num(effective_horizon(spec), 3) + " s judged (the long hold detects friction hunting)."));
  Plot input;
  input.title = "Control input";
  input.x_label = step.x_label;
  input.y_label = "input [" + u.input + "]";
  input.series.push_back({"u (controller output)", time, uu, kTunedColor, false, 1.6, true});
  if (std::isfinite(g.u_max)) {
    input.hlines.push_back({g.u_max, "±u_max " + num(g.u_max, 4) + " " + u.input, kLimitColor});
    input.hlines.push_back({-g.u_max, "", kLimitColor});
  }
  input.height = 240;
  h.raw(figure(input, "Controller output, held for each sample (zero-order hold)."));

  if (std::isfinite(spec.disturbance_time) && spec.disturbance_amplitude != 0.0) {
    const double end = spec.disturbance_time + std::max(0.5 * effective_horizon(spec), 3.0 * span);
    const Trajectory d = step_run(in.model.plant, g, spec, end, true);
    std::vector<double> dt, dy, dr;
    for (std::size_t k = 0; k < d.size(); ++k) {
      if (d.time[k] < spec.disturbance_time - 0.2 * span) continue;
      dt.push_back(d.time[k]);
      dy.push_back(d.output[k]);
      dr.push_back(d.reference[k]);
    }
    Plot dist;
    dist.title = "Load-disturbance response";
    dist.x_label = step.x_label;
    dist.y_label = step.y_label;
    dist.series.push_back({"reference", dt, dr, "#555555", true, 1.2, true});
    dist.series.push_back({"tuned controller", dt, dy, kTunedColor});
    dist.vlines.push_back({spec.disturbance_time, "load step " + num(spec.disturbance_amplitude, 3) + " " + u.input, kLimitColor});
    const double peak = gs.metrics ? gs.metrics->disturbance_peak : kNaN;
    const double recovery = gs.metrics ? gs.metrics->disturbance_recovery_time : kNaN;
    h.raw(figure(dist, "Load step of " + num(spec.disturbance_amplitude) + " " + escape(u.input) + " (input-equivalent) at " +
                           num(spec.disturbance_time) + " s; peak deviation " + num(peak) + " " + escape(u.output) +
                           (recovery == 0.0 ? ", never outside the settling band."
                                            : ", recovery into the settling band " + num(recovery) + " s.")));
  }
}

void baselines_section(Html& h, const Inputs& in, const io::Units& u, const TuneSpec& spec) {
  const io::GainsSections& gs = in.gains_sections;
  if (gs.baselines.empty()) return;
  h.h2("baselines", "Baselines", "baselines");
  const double span = plot_span(spec, gs.metrics);
  Plot overlay;
  overlay.title = "Step responses: tuned vs the lab's designs and the rule-based tuning";
  overlay.x_label = "time [" + u.time + "]";
  overlay.y_label = position_label(u);
  const char* palette[] = {"#E69F00", "#56B4E9", "#009E73", "#F0E442", "#CC79A7", "#D55E00", "#999999"};
  std::vector<std::vector<std::string>> rows;
  // A figure that misses its spec limit is marked in red, so the table shows where each design fails.
  const double sse_limit = effective_steady_state_error(spec);
  const auto cell = [](double v, bool miss) { return limit_cell(v, miss); };
  const auto over = exceeds;
  auto metric_cells = [&](const std::optional<io::StepFigures>& figures) {
    const io::StepFigures none{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, false, std::nullopt, false, kNaN, kNaN};
    const io::StepFigures& m = figures ? *figures : none;
    const double os = m.overshoot, rise = m.rise_time, settle = m.settling_time, sse = m.steady_state_error;
    return std::vector<std::string>{cell(os, over(os, spec.max_overshoot)), cell(rise, over(rise, spec.max_rise_time)),
                                    cell(settle, over(settle, spec.max_settling_time)),
                                    cell(sse, over(std::fabs(sse), sse_limit)), num(m.iae, 3), num(m.max_abs_input, 3),
                                    m.hunting ? "<span class=\"miss\">yes</span>" : "no"};
  };
  std::size_t colour = 0;
  for (const io::BaselineEntry& b : gs.baselines) {
    const std::string& name = b.name;
    const double kp = b.kp, ki = b.ki, kd = b.kd;
    std::vector<std::string> row = {escape(name), num(kp, 4), num(ki, 4), num(kd, 4)};
    const auto cells = metric_cells(b.metrics);
    row.insert(row.end(), cells.begin(), cells.end());
    const bool ok = b.satisfied;
    row.push_back(ok ? "<span class=\"ok\">yes</span>" : "<span class=\"miss\">no</span>");
    rows.push_back(row);
    if (!std::isfinite(kp) || kp == 0.0) continue;  // not applicable to this plant (note in the JSON)
    const PidGains bg = make_controller(spec, in.model.plant, kp, std::isfinite(ki) ? ki : 0.0, std::isfinite(kd) ? kd : 0.0, spec.Tf);
    const Trajectory t = step_run(in.model.plant, bg, spec, span, false);
    overlay.series.push_back({name, t.time, t.output, palette[colour++ % 7], false, 1.2});
  }
  const PidGains& g = in.gains.controller;
  const Trajectory tuned = step_run(in.model.plant, g, spec, span, false);
  overlay.series.push_back({"tuned", tuned.time, tuned.output, kTunedColor, false, 2.4});
  if (std::isfinite(spec.max_overshoot))
    overlay.hlines.push_back({spec.step * (1 + spec.max_overshoot / 100.0), "overshoot limit", kLimitColor});
  std::vector<std::string> tuned_row = {"<b>tuned</b>", num(g.kp, 4), num(g.ki, 4), num(g.kd, 4)};
  const auto cells = metric_cells(gs.metrics);
  tuned_row.insert(tuned_row.end(), cells.begin(), cells.end());
  tuned_row.push_back(gs.satisfied.value_or(false) ? "<span class=\"ok\">yes</span>" : "<span class=\"miss\">no</span>");
  rows.insert(rows.begin(), tuned_row);
  h.raw(figure(overlay, "Every controller simulated on the same identified nonlinear plant and judged by the same spec."));
  h.raw(table({"controller", "kp", "ki", "kd", "overshoot [%]", "rise [s]", "settling [s]", "ss error [" + escape(u.output) + "]",
               "IAE", "max |u| [" + escape(u.input) + "]", "hunting", "meets spec"},
              rows));
}

void robustness_section(Html& h, const Inputs& in, const io::Units& u, const TuneSpec& spec) {
  const io::GainsSections& gs = in.gains_sections;
  const PidGains& g = in.gains.controller;
  h.h2("robustness", "Robustness", "robustness");
  LoopMargins margins = loop_margins(in.model.plant, g, g.Ts / 2);
  if (gs.margins) {  // a margin that does not exist (null) is unlimited (design.hpp)
    const auto margin = [](double v) { return std::isnan(v) ? std::numeric_limits<double>::infinity() : v; };
    margins.gain_margin = margin(gs.margins->gain_margin);
    margins.phase_margin = margin(gs.margins->phase_margin);
    margins.crossover = margin(gs.margins->crossover);
    margins.phase_crossover = margin(gs.margins->phase_crossover);
    margins.ms = margin(gs.margins->ms);
  }
  const double w_lo = 0.1, w_hi = std::min(1e4, kPi / g.Ts);
  std::vector<double> w, mag, phase;
  double unwrap = 0.0, previous = 0.0;
  for (int i = 0; i <= 400; ++i) {
    const double omega = w_lo * std::pow(w_hi / w_lo, i / 400.0);
    const std::complex<double> l = loop_response(in.model.plant, g, omega, g.Ts / 2);
    double ph = std::arg(l) * 180.0 / kPi;
    if (i > 0) {
      while (ph + unwrap - previous > 180.0) unwrap -= 360.0;
      while (ph + unwrap - previous < -180.0) unwrap += 360.0;
    }
    previous = ph + unwrap;
    w.push_back(omega);
    mag.push_back(20 * std::log10(std::abs(l)));
    phase.push_back(previous);
  }
  Plot bm;
  bm.title = "Loop gain |L(jω)| (linearized plant, controller, hold delay Ts/2)";
  bm.log_x = true;
  bm.x_label = "frequency [rad/s]";
  bm.y_label = "magnitude [dB]";
  bm.series.push_back({"|L|", w, mag, kTunedColor});
  bm.hlines.push_back({0.0, "0 dB", "#555555"});
  if (std::isfinite(margins.crossover)) bm.vlines.push_back({margins.crossover, "gain crossover " + num(margins.crossover, 3) + " rad/s", "#009E73"});
  if (std::isfinite(margins.phase_crossover) && margins.phase_crossover <= w_hi)
    bm.vlines.push_back({margins.phase_crossover, "phase crossover (GM " + num(margins.gain_margin, 3) + ")", kLimitColor});
  bm.height = 260;
  Plot bp = bm;
  bp.title = "Loop phase arg L(jω)";
  bp.y_label = "phase [deg]";
  bp.series = {{"arg L", w, phase, kTunedColor}};
  bp.hlines = {{-180.0, "−180°", "#555555"}};
  if (std::isfinite(margins.crossover) && std::isfinite(margins.phase_margin))
    bp.markers.push_back({margins.crossover, -180.0 + margins.phase_margin, "phase margin " + num(margins.phase_margin, 3) + "°", "#009E73"});
  h.raw(figure(bm, "Gain margin " + num(margins.gain_margin, 4) + " (" +
                       num(std::isfinite(margins.gain_margin) ? 20 * std::log10(margins.gain_margin) : margins.gain_margin, 3) +
                       " dB), peak sensitivity Ms " + num(margins.ms, 4) + ". The friction plant is nonlinear; these are the "
                       "margins of its linear part."));
  h.raw(figure(bp, "Phase margin " + num(margins.phase_margin, 4) + "° at " + num(margins.crossover, 4) + " rad/s."));
  uncertainty_table(h, in, u, spec);

  if (gs.robust) {
    const std::vector<PlantModel>& plants = in.robust_plants;
    if (!plants.empty()) {
      const double span = plot_span(spec, gs.metrics);
      Plot spread;
      spread.title = "Step responses over " + std::to_string(plants.size()) + " plants drawn from the model's uncertainty";
      spread.x_label = "time [" + u.time + "]";
      spread.y_label = position_label(u);
      for (std::size_t i = 0; i < plants.size(); ++i) {
        const Trajectory t = step_run(plants[i], g, spec, span, false);
        spread.series.push_back({i == 0 ? "sampled plants" : "", t.time, t.output, "#999999", false, 0.8});
      }
      const Trajectory nominal = step_run(in.model.plant, g, spec, span, false);
      spread.series.push_back({"nominal plant", nominal.time, nominal.output, kTunedColor, false, 2.2});
      h.raw(figure(spread, num(100 * gs.robust_fraction_satisfied, 3) + " % of the sampled plants meet the spec."));
    }
  }
}

void convergence_section(Html& h, const Inputs& in) {
  const io::GainsSections& gs = in.gains_sections;
  if (gs.history.empty()) return;
  h.h2("convergence", "Optimizer convergence", "convergence");
  std::vector<double> e, best, cost;
  double b = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < gs.history.size(); ++i) {
    const double c = gs.history[i];
    if (std::isfinite(c)) b = std::min(b, c);
    e.push_back(static_cast<double>(i + 1));
    best.push_back(b);
    cost.push_back(c);
  }
  // Costs span decades (a diverging candidate costs 1e6): plot log10 so the best-so-far stays visible.
  auto log_cost = [](double c) { return c > 0 ? std::log10(c) : kNaN; };
  for (double& c : cost) c = log_cost(c);
  for (double& c : best) c = log_cost(c);
  Plot p;
  p.title = "Optimizer convergence: cost per evaluation and best so far";
  p.x_label = "evaluation [-]";
  p.y_label = "log10 cost [-]";
  p.series.push_back({"cost of each candidate", e, cost, "#BBBBBB", false, 0.8});
  p.series.push_back({"best so far", e, best, kTunedColor, false, 2.0});
  std::string search;
  if (gs.search)
    search = " Search: global " + escape(gs.search_algorithm) + ", local " + escape(gs.search_local_algorithm) + ", seed " +
             num(gs.search_seed, 20) + " (the same seed reproduces the gains).";
  h.raw(figure(p, num(gs.evaluations, 10) + " evaluations; final cost " + num(gs.cost, 6) + "." + search));
}

}  // namespace detail

namespace {
constexpr const char* kStyle = R"(
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;max-width:1100px;margin:2em auto;padding:0 1.5em;color:#222;line-height:1.45}
h1{font-size:1.7em;margin-bottom:.2em}h2{border-bottom:2px solid #0072B2;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.8em 0;font-size:.92em}th,td{border:1px solid #ccc;padding:.3em .6em;text-align:left;vertical-align:top}
th{background:#f0f4f8}table.compact td{text-align:right}figure.plot{margin:1.2em 0;break-inside:avoid;page-break-inside:avoid}
figcaption{font-size:.88em;color:#555;margin-top:.2em}pre{background:#f6f8fa;padding:.6em;overflow-x:auto;font-size:.85em}
div.notes{border-left:4px solid #E69F00;background:#fff6e0;padding:.3em .9em;margin:.8em 0}div.notes ul{margin:.3em 0}
.ok{color:#007a4d;font-weight:600}.miss{color:#c0392b;font-weight:600}ul.warnings{color:#8a5a00}nav a{margin-right:1em}
@media print{body{max-width:none;margin:0}nav{display:none}h2{break-after:avoid}details{display:block}}
)";

}  // namespace

std::string render_report(const ReportInputs& in) {
  using namespace detail;
  if (!in.model.document.is_object() || !in.model.document.contains("plant"))
    throw DataError(in.model_source + ": not a motortune model document (no \"plant\")");
  const Inputs full{in, io::model_sections_from_json(in.model.document, in.model_source),
                    io::gains_sections_from_json(in.gains.document, in.gains_source)};
  const io::Units& u = in.model.units;
  const TuneSpec spec = spec_of(full);
  Html h;
  data_section(h, full, u);
  model_section(h, full, u);
  controller_section(h, full, u, spec);
  tracking_section(h, full, u);
  actuator_section(h, full, u, spec);
  tradeoff_section(h, full, u);
  baselines_section(h, full, u, spec);
  robustness_section(h, full, u, spec);
  convergence_section(h, full);
  // The navigation bar lists the sections the page has, in their order.
  std::string nav;
  for (const auto& [id, label] : h.sections) nav += "<a href=\"#" + id + "\">" + label + "</a>";
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" "
         "content=\"width=device-width, initial-scale=1\"><title>" + escape(in.title) + "</title><style>" + kStyle +
         "</style></head><body>\n<h1>" + escape(in.title) + "</h1>\n<nav>" + nav + "</nav>\n" + h.s.str() +
         "<p class=\"footer\"><small>Generated by motortune 0.1.0. Tables quote the JSON files; plots re-simulate them "
         "with the exact nonlinear simulator.</small></p>\n</body></html>\n";
}

}  // namespace motortune::report