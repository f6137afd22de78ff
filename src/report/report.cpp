#include "motortune/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <sstream>

#include "motortune/design.hpp"
#include "motortune/error.hpp"
#include "motortune/io/tune_json.hpp"
#include "motortune/report/svg_plot.hpp"
#include "motortune/simulation.hpp"
#include "motortune/tune.hpp"

namespace motortune::report {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;
constexpr const char* kTunedColor = "#0072B2";
constexpr const char* kMeasuredColor = "#000000";
constexpr const char* kLimitColor = "#D55E00";
constexpr std::size_t kMaxExperimentPlots = 4;  // more experiments are listed, not all plotted

std::string escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

/// A number as the report prints it: %.*g, "—" when it does not exist, "∞" when infinite.
std::string num(double v, int digits = 4) {
  if (std::isnan(v)) return "—";
  if (std::isinf(v)) return v > 0 ? "∞" : "−∞";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

/// A JSON number, NaN for null or absent (the documents write non-finite figures as null).
double jnum(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return kNaN;
  return j[key].get<double>();
}
/// Margins are ∞ when null (a margin that does not exist is unlimited, see design.hpp).
double jmargin(const json& j, const char* key) {
  const double v = jnum(j, key);
  return std::isnan(v) ? std::numeric_limits<double>::infinity() : v;
}

double median_interval(const std::vector<double>& t) {
  std::vector<double> d;
  for (std::size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  if (d.empty()) return kNaN;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

std::pair<double, double> range_of(const std::vector<double>& v) {
  if (v.empty()) return {kNaN, kNaN};
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return {*lo, *hi};
}

std::string figure(const Plot& plot, const std::string& caption) {
  return "<figure class=\"plot\">" + render_svg(plot) + "<figcaption>" + caption + "</figcaption></figure>\n";
}

struct Html {
  std::ostringstream s;
  void h2(const std::string& id, const std::string& title) { s << "<h2 id=\"" << id << "\">" << title << "</h2>\n"; }
  void p(const std::string& text) { s << "<p>" << text << "</p>\n"; }
  void raw(const std::string& text) { s << text; }
};

std::string table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                  const std::string& css_class = "") {
  std::ostringstream s;
  s << "<table" << (css_class.empty() ? "" : " class=\"" + css_class + "\"") << "><thead><tr>";
  for (const auto& h : header) s << "<th>" << h << "</th>";
  s << "</tr></thead><tbody>\n";
  for (const auto& row : rows) {
    s << "<tr>";
    for (const auto& cell : row) s << "<td>" << cell << "</td>";
    s << "</tr>\n";
  }
  s << "</tbody></table>\n";
  return s.str();
}

// --- sections ---------------------------------------------------------------------------------------

void data_section(Html& h, const ReportInputs& in, const io::Units& u) {
  h.h2("data", "1. Data");
  std::vector<std::vector<std::string>> rows;
  for (const Experiment& e : in.experiments) {
    const auto [t0, t1] = range_of(e.time);
    const auto [u0, u1] = range_of(e.input);
    const auto [y0, y1] = range_of(e.output);
    rows.push_back({escape(e.source), std::to_string(e.time.size()), num(median_interval(e.time) * 1e3) + " ms",
                    num(t0) + " … " + num(t1), num(u0) + " … " + num(u1), num(y0) + " … " + num(y1)});
  }
  h.p("Log file" + std::string(in.log_files.size() > 1 ? "s" : "") + ": " + [&] {
    std::string names;
    for (const auto& f : in.log_files) names += (names.empty() ? "" : ", ") + ("<code>" + escape(f) + "</code>");
    return names;
  }() + "; " + std::to_string(in.experiments.size()) + " experiment segment(s).");
  h.raw(table({"experiment", "samples", "sample time", "time [" + escape(u.time) + "]",
               "input [" + escape(u.input) + "]", "output [" + escape(u.output) + "]"},
              rows));
}

std::vector<FitTrace> fit_traces(const std::vector<Experiment>& experiments, const PlantModel& plant,
                                 const json& md, FitFigures& figures) {
  IdentifyOptions options;
  const json& id = md.contains("identification") ? md["identification"] : json::object();
  if (id.contains("output_kind") && id["output_kind"].is_string())
    parse_output_kind(id["output_kind"].get<std::string>(), options.output_kind);
  if (id.contains("friction") && id["friction"].is_string())
    parse_friction_model(id["friction"].get<std::string>(), options.friction);
  const double horizon = md.contains("fit") ? jnum(md["fit"], "horizon") : kNaN;
  if (std::isfinite(horizon) && horizon > 0) options.horizon = horizon;
  std::vector<FitTrace> traces;
  figures = evaluate_fit(plant, experiments, options, &traces);
  return traces;
}

void fit_plots(Html& h, const std::vector<FitTrace>& traces, const io::Units& u, const std::string& what) {
  for (std::size_t i = 0; i < traces.size() && i < kMaxExperimentPlots; ++i) {
    const FitTrace& t = traces[i];
    Plot fit;
    fit.title = what + ": measured vs model — " + t.source;
    fit.x_label = "time [" + u.time + "]";
    fit.y_label = "output [" + u.output + "]";
    fit.series.push_back({"measured", t.time, t.measured, kMeasuredColor});
    fit.series.push_back({"model", t.time, t.simulated, kTunedColor, true});
    h.raw(figure(fit, "Measured output and the identified model simulated from each shooting segment's fitted "
                      "initial state under the recorded input."));
    Plot residual;
    residual.title = what + ": residual — " + t.source;
    residual.x_label = fit.x_label;
    residual.y_label = "measured − model [" + u.output + "]";
    std::vector<double> r(t.time.size());
    for (std::size_t k = 0; k < r.size(); ++k) r[k] = t.measured[k] - t.simulated[k];
    residual.series.push_back({"residual", t.time, r, "#CC79A7"});
    residual.hlines.push_back({0.0, "", "#555555", false});
    residual.height = 220;
    h.raw(figure(residual, "Residuals; structure left in them is dynamics the model does not explain."));
  }
  if (traces.size() > kMaxExperimentPlots)
    h.p(std::to_string(traces.size() - kMaxExperimentPlots) + " further experiment(s) not plotted.");
}

void model_section(Html& h, const ReportInputs& in, const io::Units& u) {
  const json& md = in.model.document;
  const json& plant_json = md["plant"];
  h.h2("model", "2. Identified model");
  h.p("P(s) = K e<sup>−s·delay</sup> / (s (τ s + 1)) with Coulomb/static friction, input offset and saturation "
      "(model file <code>" + escape(in.model_source) + "</code>).");
  const json stddev = md.contains("stddev") ? md["stddev"] : json::object();
  struct Row { const char* key; const char* name; std::string unit; };
  const std::vector<Row> rows = {{"K", "K (velocity gain)", u.output + "/(" + u.input + "·" + u.time + ")"},
                                 {"tau", "τ (time constant)", u.time},
                                 {"coulomb", "Vc (Coulomb friction)", u.input},
                                 {"static", "Vs (static friction)", u.input},
                                 {"offset", "offset", u.input},
                                 {"delay", "input delay", u.time},
                                 {"u_max", "u_max (saturation)", u.input}};
  std::vector<std::vector<std::string>> cells;
  for (const Row& r : rows) {
    const double value = jnum(plant_json, r.key);
    const double sigma = jnum(stddev, r.key);
    std::string shown = plant_json.contains(r.key) && plant_json[r.key].is_null() ? "none" : num(value, 6);
    cells.push_back({r.name, shown, std::isnan(sigma) ? "—" : "± " + num(sigma, 2),
                     std::isnan(sigma) || value == 0 ? "—" : num(100 * sigma / std::fabs(value), 2) + " %",
                     escape(r.unit)});
  }
  h.raw(table({"parameter", "value", "σ", "σ / value", "unit"}, cells));

  if (md.contains("fit") && md["fit"].is_object()) {
    const json& f = md["fit"];
    h.p("Fit: <b>" + num(jnum(f, "nrmse_fit_percent"), 4) + " %</b> (NRMSE fit 100·(1 − ‖y − ŷ‖/‖y − ȳ‖)), RMSE " +
        num(jnum(f, "rmse")) + " " + escape(u.output) + ", " + num(jnum(f, "samples"), 10) + " samples in " +
        num(jnum(f, "segments"), 10) + " shooting segments of " + num(jnum(f, "horizon"), 3) + " s; " +
        num(jnum(f, "iterations"), 10) + " iterations, " +
        escape(f.contains("termination") && f["termination"].is_string() ? f["termination"].get<std::string>() : "") +
        ".");
  }
  if (md.contains("validation") && md["validation"].is_object()) {
    const json& v = md["validation"];
    h.p("Validation (held-out log): " + num(jnum(v, "nrmse_fit_percent"), 4) + " % fit, RMSE " + num(jnum(v, "rmse")) +
        " " + escape(u.output) + ".");
  }
  if (md.contains("correlation") && md["correlation"].is_object() && md["correlation"].contains("names")) {
    const json& c = md["correlation"];
    std::vector<std::string> header = {""};
    for (const auto& n : c["names"]) header.push_back(escape(n.get<std::string>()));
    std::vector<std::vector<std::string>> matrix;
    for (std::size_t i = 0; i < c["matrix"].size(); ++i) {
      std::vector<std::string> row = {header[i + 1]};
      for (const auto& value : c["matrix"][i]) {
        const double r = value.is_number() ? value.get<double>() : kNaN;
        const bool flagged = std::fabs(r) > 0.99 && row.size() != i + 1;
        row.push_back(flagged ? "<span class=\"miss\">" + num(r, 3) + "</span>" : num(r, 3));
      }
      matrix.push_back(row);
    }
    h.p("Parameter correlation (|ρ| &gt; 0.99 in red: the log cannot separate those parameters):");
    h.raw(table(header, matrix, "compact"));
  }
  if (md.contains("warnings") && md["warnings"].is_array() && !md["warnings"].empty()) {
    h.raw("<ul class=\"warnings\">");
    for (const auto& w : md["warnings"]) h.raw("<li>⚠ " + escape(w.is_string() ? w.get<std::string>() : w.dump()) + "</li>");
    h.raw("</ul>\n");
  }
  FitFigures figures;
  const auto traces = fit_traces(in.experiments, in.model.plant, md, figures);
  fit_plots(h, traces, u, "identification");
  if (!in.validation.empty()) {
    FitFigures validation;
    const auto v = fit_traces(in.validation, in.model.plant, md, validation);
    fit_plots(h, v, u, "validation");
  }
}

std::string requirement_label(const std::string& name) {
  std::string s = name;
  std::replace(s.begin(), s.end(), '_', ' ');
  return s;
}

TuneSpec spec_of(const ReportInputs& in) {
  const json& gd = in.gains.document;
  TuneSpec spec;
  if (gd.contains("spec") && gd["spec"].is_object()) spec = io::parse_tune_spec_json(gd["spec"].dump(), in.gains_source + " (spec)");
  else spec.sample_time = in.gains.controller.Ts;
  return resolve_spec(spec, in.model.plant);
}

Trajectory step_run(const PlantModel& plant, const PidGains& gains, const TuneSpec& spec, double duration,
                    bool with_disturbance) {
  SimulationOptions options;
  options.duration = duration;
  if (with_disturbance) options.disturbance = {spec.disturbance_time, spec.disturbance_amplitude};
  return simulate_closed_loop(plant, gains, make_step(spec.step), options);
}

double plot_span(const TuneSpec& spec, const json& metrics) {
  const double settle = std::isfinite(spec.max_settling_time) ? spec.max_settling_time : jnum(metrics, "settling_time");
  const double horizon = effective_horizon(spec);
  return std::isfinite(settle) ? std::min(horizon, std::max(3.0 * settle, 0.2)) : horizon;
}

void controller_section(Html& h, const ReportInputs& in, const io::Units& u, const TuneSpec& spec) {
  const json& gd = in.gains.document;
  const PidGains& g = in.gains.controller;
  h.h2("controller", "3. Tuned controller");
  const bool satisfied = gd.contains("satisfied") && gd["satisfied"].is_boolean() && gd["satisfied"].get<bool>();
  if (gd.contains("satisfied"))
    h.p(satisfied ? "<span class=\"ok\">✔ The tuned controller meets every requirement of the spec on the identified nonlinear plant.</span>"
                  : "<span class=\"miss\">✘ The spec cannot be met; this is the best compromise found (misses below).</span>");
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
  if (gd.contains("requirements") && gd["requirements"].is_array() && !gd["requirements"].empty()) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& r : gd["requirements"]) {
      const bool met = r.value("met", false);
      // Requirement units are written generically ("out", "in"); show the log's own.
      std::string unit = r.value("unit", "");
      if (unit == "out") unit = u.output;
      else if (unit == "in") unit = u.input;
      else if (unit == "-") unit = "";
      rows.push_back({requirement_label(r.value("name", "")), num(jnum(r, "limit")) + " " + escape(unit),
                      num(jnum(r, "achieved")) + " " + escape(unit),
                      met ? "<span class=\"ok\">met</span>" : "<span class=\"miss\">missed by " + num(jnum(r, "miss")) + "</span>"});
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

  const json metrics = gd.contains("metrics") ? gd["metrics"] : json::object();
  const double span = plot_span(spec, metrics);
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
  step.y_label = "angle [" + u.output + "]";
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
    const json dm = metrics.contains("disturbance") ? metrics["disturbance"] : json();
    h.raw(figure(dist, "Load step of " + num(spec.disturbance_amplitude) + " " + escape(u.input) + " (input-equivalent) at " +
                           num(spec.disturbance_time) + " s; peak deviation " + num(jnum(dm, "peak")) + " " +
                           escape(u.output) + (jnum(dm, "recovery_time") == 0.0
                                                   ? ", never outside the settling band."
                                                   : ", recovery into the settling band " + num(jnum(dm, "recovery_time")) + " s.")));
  }
}

void baselines_section(Html& h, const ReportInputs& in, const io::Units& u, const TuneSpec& spec) {
  const json& gd = in.gains.document;
  if (!gd.contains("baselines") || !gd["baselines"].is_array() || gd["baselines"].empty()) return;
  h.h2("baselines", "4. Baselines");
  const json metrics = gd.contains("metrics") ? gd["metrics"] : json::object();
  const double span = plot_span(spec, metrics);
  Plot overlay;
  overlay.title = "Step responses: tuned vs the lab's designs and the rule-based tuning";
  overlay.x_label = "time [" + u.time + "]";
  overlay.y_label = "angle [" + u.output + "]";
  const char* palette[] = {"#E69F00", "#56B4E9", "#009E73", "#F0E442", "#CC79A7", "#D55E00", "#999999"};
  std::vector<std::vector<std::string>> rows;
  // A figure that misses its spec limit is marked in red, so the table shows where each design fails.
  const double sse_limit = effective_steady_state_error(spec);
  auto cell = [](double v, bool miss) {
    return miss ? "<span class=\"miss\">" + num(v, 3) + "</span>" : num(v, 3);
  };
  auto over = [](double v, double limit) { return std::isfinite(limit) && !(v <= limit); };  // NaN misses
  auto metric_cells = [&](const json& m) {
    const double os = jnum(m, "overshoot"), rise = jnum(m, "rise_time"), settle = jnum(m, "settling_time");
    const double sse = jnum(m, "steady_state_error");
    const bool hunting = m.is_object() && m.value("hunting", false);
    return std::vector<std::string>{cell(os, over(os, spec.max_overshoot)), cell(rise, over(rise, spec.max_rise_time)),
                                    cell(settle, over(settle, spec.max_settling_time)),
                                    cell(sse, over(std::fabs(sse), sse_limit)), num(jnum(m, "iae"), 3),
                                    num(jnum(m, "max_abs_input"), 3),
                                    hunting ? "<span class=\"miss\">yes</span>" : "no"};
  };
  std::size_t colour = 0;
  for (const auto& b : gd["baselines"]) {
    const std::string name = b.value("name", "baseline");
    const double kp = jnum(b, "kp"), ki = jnum(b, "ki"), kd = jnum(b, "kd");
    std::vector<std::string> row = {escape(name), num(kp, 4), num(ki, 4), num(kd, 4)};
    const auto cells = metric_cells(b.contains("metrics") ? b["metrics"] : json());
    row.insert(row.end(), cells.begin(), cells.end());
    const bool ok = b.value("satisfied", false);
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
  const auto cells = metric_cells(metrics);
  tuned_row.insert(tuned_row.end(), cells.begin(), cells.end());
  tuned_row.push_back(gd.value("satisfied", false) ? "<span class=\"ok\">yes</span>" : "<span class=\"miss\">no</span>");
  rows.insert(rows.begin(), tuned_row);
  h.raw(figure(overlay, "Every controller simulated on the same identified nonlinear plant and judged by the same spec."));
  h.raw(table({"controller", "kp", "ki", "kd", "overshoot [%]", "rise [s]", "settling [s]", "ss error [" + escape(u.output) + "]",
               "IAE", "max |u| [" + escape(u.input) + "]", "hunting", "meets spec"},
              rows));
}

void robustness_section(Html& h, const ReportInputs& in, const io::Units& u, const TuneSpec& spec) {
  const json& gd = in.gains.document;
  const PidGains& g = in.gains.controller;
  h.h2("robustness", "5. Robustness");
  const json m = gd.contains("margins") ? gd["margins"] : json::object();
  LoopMargins margins = loop_margins(in.model.plant, g, g.Ts / 2);
  if (gd.contains("margins")) {
    margins.gain_margin = jmargin(m, "gain_margin");
    margins.phase_margin = jmargin(m, "phase_margin");
    margins.crossover = jmargin(m, "crossover");
    margins.phase_crossover = jmargin(m, "phase_crossover");
    margins.ms = jmargin(m, "ms");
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

  if (gd.contains("robust") && gd["robust"].is_object()) {
    const json& r = gd["robust"];
    const int count = r.value("plants", 0);
    PlantUncertainty uncertainty;
    bool correlated = false;
    if (count > 0 && io::read_plant_uncertainty(in.model.document, in.model_source, uncertainty, correlated)) {
      const std::uint64_t seed = gd.contains("search") ? gd["search"].value("seed", std::uint64_t{1}) : 1;
      const auto plants = sample_plants(in.model.plant, uncertainty, count, seed);
      const double span = plot_span(spec, gd.contains("metrics") ? gd["metrics"] : json::object());
      Plot spread;
      spread.title = "Step responses over " + std::to_string(plants.size()) + " plants drawn from the model's uncertainty";
      spread.x_label = "time [" + u.time + "]";
      spread.y_label = "angle [" + u.output + "]";
      for (std::size_t i = 0; i < plants.size(); ++i) {
        const Trajectory t = step_run(plants[i], g, spec, span, false);
        spread.series.push_back({i == 0 ? "sampled plants" : "", t.time, t.output, "#999999", false, 0.8});
      }
      const Trajectory nominal = step_run(in.model.plant, g, spec, span, false);
      spread.series.push_back({"nominal plant", nominal.time, nominal.output, kTunedColor, false, 2.2});
      h.raw(figure(spread, num(100 * jnum(r, "fraction_satisfied"), 3) + " % of the sampled plants meet the spec."));
    }
  }
}

void convergence_section(Html& h, const ReportInputs& in) {
  const json& gd = in.gains.document;
  if (!gd.contains("history") || !gd["history"].is_array() || gd["history"].empty()) return;
  h.h2("convergence", "6. Optimizer convergence");
  std::vector<double> e, best, cost;
  double b = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < gd["history"].size(); ++i) {
    const double c = gd["history"][i].is_number() ? gd["history"][i].get<double>() : kNaN;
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
  if (gd.contains("search") && gd["search"].is_object()) {
    const json& sj = gd["search"];
    search = " Search: global " + escape(sj.value("algorithm", "?")) + ", local " + escape(sj.value("local_algorithm", "?")) +
             ", seed " + num(jnum(sj, "seed"), 20) + " (the same seed reproduces the gains).";
  }
  h.raw(figure(p, num(jnum(gd, "evaluations"), 10) + " evaluations; final cost " + num(jnum(gd, "cost"), 6) + "." + search));
}

constexpr const char* kStyle = R"(
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;max-width:1100px;margin:2em auto;padding:0 1.5em;color:#222;line-height:1.45}
h1{font-size:1.7em;margin-bottom:.2em}h2{border-bottom:2px solid #0072B2;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.8em 0;font-size:.92em}th,td{border:1px solid #ccc;padding:.3em .6em;text-align:left;vertical-align:top}
th{background:#f0f4f8}table.compact td{text-align:right}figure.plot{margin:1.2em 0;break-inside:avoid;page-break-inside:avoid}
figcaption{font-size:.88em;color:#555;margin-top:.2em}pre{background:#f6f8fa;padding:.6em;overflow-x:auto;font-size:.85em}
.ok{color:#007a4d;font-weight:600}.miss{color:#c0392b;font-weight:600}ul.warnings{color:#8a5a00}nav a{margin-right:1em}
@media print{body{max-width:none;margin:0}nav{display:none}h2{break-after:avoid}details{display:block}}
)";

}  // namespace

std::string render_report(const ReportInputs& in) {
  if (!in.model.document.is_object() || !in.model.document.contains("plant"))
    throw DataError(in.model_source + ": not a motortune model document (no \"plant\")");
  const io::Units& u = in.model.units;
  const TuneSpec spec = spec_of(in);
  Html h;
  h.raw("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" "
        "content=\"width=device-width, initial-scale=1\"><title>" + escape(in.title) + "</title><style>" + kStyle +
        "</style></head><body>\n");
  h.raw("<h1>" + escape(in.title) + "</h1>\n<nav><a href=\"#data\">data</a><a href=\"#model\">model</a><a "
        "href=\"#controller\">controller</a><a href=\"#baselines\">baselines</a><a href=\"#robustness\">robustness</a><a "
        "href=\"#convergence\">convergence</a></nav>\n");
  data_section(h, in, u);
  model_section(h, in, u);
  controller_section(h, in, u, spec);
  baselines_section(h, in, u, spec);
  robustness_section(h, in, u, spec);
  convergence_section(h, in);
  h.raw("<p class=\"footer\"><small>Generated by motortune 0.1.0. Tables quote the JSON files; plots re-simulate them "
        "with the exact nonlinear simulator.</small></p>\n</body></html>\n");
  return h.s.str();
}

}  // namespace motortune::report
