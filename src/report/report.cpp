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

/// j[key], or null when j is not an object or lacks the key (so absent and null read alike).
const json& at(const json& j, const char* key) {
  static const json kNull;
  return j.is_object() && j.contains(key) ? j[key] : kNull;
}

/// A figure in a table cell, in red when it misses its limit.
std::string limit_cell(double v, bool miss, int digits = 3) {
  return miss ? "<span class=\"miss\">" + num(v, digits) + "</span>" : num(v, digits);
}
/// v misses an upper limit (NaN misses a finite limit: a figure that does not exist cannot meet it).
bool exceeds(double v, double limit) { return std::isfinite(limit) && !(v <= limit); }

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

/// The page body. Sections are numbered in the order they appear (a section whose keys are absent is
/// left out, and the numbers and the navigation bar follow).
struct Html {
  std::ostringstream s;
  std::vector<std::pair<std::string, std::string>> sections;  ///< (id, navigation label) in order
  void h2(const std::string& id, const std::string& title, const std::string& nav) {
    sections.emplace_back(id, nav);
    s << "<h2 id=\"" << id << "\">" << sections.size() << ". " << title << "</h2>\n";
  }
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
  h.h2("data", "Data", "data");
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

/// The sensor identify recorded (model.json "measurement"): quantum and noise with how each was found.
/// A model without the record (written before identify kept it, or by hand) gets one sentence on the
/// plant's counts_per_unit, which is all the simulations use.
void measurement_table(Html& h, const json& md, const PlantModel& plant, const io::Units& u) {
  const json& m = at(md, "measurement");
  const std::string out = escape(u.output);
  const std::string simulated =
      plant.counts_per_unit > 0
          ? "The simulations below quantize with the plant's counts_per_unit " + num(plant.counts_per_unit, 6) + " counts/" +
                out + " (q = " + num(1.0 / plant.counts_per_unit, 4) + " " + out + ")."
          : "The plant's counts_per_unit is 0: the simulations below do not quantize.";
  if (!m.is_object()) {
    h.p("Sensor: the model file has no <code>measurement</code> record. " + simulated);
    return;
  }
  auto text = [&](const char* key) {
    const json& v = at(m, key);
    return v.is_string() ? escape(v.get<std::string>()) : std::string("—");
  };
  auto detected = [&](const char* key) {
    const double v = jnum(m, key);
    return std::isnan(v) ? std::string("not detected") : num(v, 4) + " " + escape(u.time);
  };
  const double q = jnum(m, "quantum"), counts = jnum(m, "counts_per_unit"), sigma = jnum(m, "noise_stddev");
  const std::string quantum = q > 0 ? num(q, 6) + " " + out + " (" + num(counts, 6) + " counts/" + out + ")" : "none detected";
  // What the controller sees: noise and quantization error add in variance (q²/12 for a uniform error).
  const double seen = std::sqrt((std::isnan(sigma) ? 0.0 : sigma * sigma) + (q > 0 ? q * q / 12.0 : 0.0));
  h.p("Measurement (the sensor as the log shows it; <code>measurement</code> in the model file):");
  h.raw(table({"sensor", "value", "how it was found"},
              {{"quantum q (counts per unit)", quantum, text("quantum_method")},
               {"noise σ", std::isnan(sigma) ? "—" : num(sigma, 4) + " " + out, text("noise_method")},
               {"σ the controller sees √(σ² + q²/12)", num(seen, 4) + " " + out, "noise and quantization error"},
               {"refresh period (the sensor's update interval)", detected("refresh_period"), "—"},
               {"velocity lag (a filtered velocity behind the angle)", detected("velocity_lag"), "—"}}));
  h.p(simulated);
}

void model_section(Html& h, const ReportInputs& in, const io::Units& u) {
  const json& md = in.model.document;
  const json& plant_json = md["plant"];
  h.h2("model", "Identified model", "model");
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
                                 {"u_max", "u_max (given)", u.input}};
  std::vector<std::vector<std::string>> cells;
  for (const Row& r : rows) {
    const double value = jnum(plant_json, r.key);
    const double sigma = jnum(stddev, r.key);
    std::string shown = plant_json.contains(r.key) && plant_json[r.key].is_null() ? "none" : num(value, 6);
    // The saturation is never fitted: identify takes it from --u-max (a hand-written model states it).
    const bool given = std::string(r.key) == "u_max" && std::isnan(sigma);
    cells.push_back({r.name, shown, given ? "given, not fitted" : std::isnan(sigma) ? "—" : "± " + num(sigma, 2),
                     std::isnan(sigma) || value == 0 ? "—" : num(100 * sigma / std::fabs(value), 2) + " %",
                     escape(r.unit)});
  }
  h.raw(table({"parameter", "value", "σ", "σ / value", "unit"}, cells));
  measurement_table(h, md, in.model.plant, u);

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
    for (const auto& w : md["warnings"]) {
      // Typed warnings {"kind", …, "message"}; plain strings in files from before them.
      const bool typed = w.is_object() && w.contains("message") && w["message"].is_string();
      h.raw("<li>⚠ " + escape(w.is_string() ? w.get<std::string>() : typed ? w["message"].get<std::string>() : w.dump()) +
            "</li>");
    }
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
  h.h2("controller", "Tuned controller", "controller");
  const bool satisfied = gd.contains("satisfied") && gd["satisfied"].is_boolean() && gd["satisfied"].get<bool>();
  if (gd.contains("satisfied"))
    h.p(satisfied ? "<span class=\"ok\">✔ The tuned controller meets every requirement of the spec on the identified nonlinear plant.</span>"
                  : "<span class=\"miss\">✘ The spec cannot be met; this is the best compromise found (misses below).</span>");
  // Tune's notes (gains that ended on a search bound) qualify the gains themselves: shown before them.
  const json& notes = at(gd, "notes");
  if (notes.is_array() && !notes.empty()) {
    h.raw("<div class=\"notes\"><b>Notes from the tuner</b><ul>");
    for (const auto& n : notes) h.raw("<li>" + escape(n.is_string() ? n.get<std::string>() : n.dump()) + "</li>");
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

// --- what the actuator will see ------------------------------------------------------------------------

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
std::pair<double, std::string> report_noise(const ReportInputs& in) {
  const double identified = jnum(at(in.model.document, "measurement"), "noise_stddev");
  if (identified >= 0.0) return {identified, "<code>measurement.noise_stddev</code> of <code>" + escape(in.model_source) + "</code>"};
  const double tuned = jnum(at(in.gains.document, "spec"), "noise_stddev");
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

void actuator_section(Html& h, const ReportInputs& in, const io::Units& u, const TuneSpec& spec) {
  const json& gd = in.gains.document;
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
  const json& spec_json = at(gd, "spec");
  const json& limit_json = at(spec_json, "max_input_noise");
  const double limit = limit_json.is_number() ? limit_json.get<double>() : kNaN;
  const std::string limit_text = limit_json.is_number() ? num(limit) + " " + iu
                                 : spec_json.is_object() && spec_json.contains("max_input_noise") ? "none"
                                                                                                 : "not in " + escape(in.gains_source);
  const double rail_limit = jnum(spec_json, "max_rail_fraction");
  const json& standstill = at(at(gd, "metrics"), "standstill");
  const double predicted = jnum(standstill, "input_noise_predicted");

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
  const std::string realizations = spec_json.contains("noise_realizations")
                                       ? ", worst of " + num(jnum(spec_json, "noise_realizations"), 6) + " noise realizations"
                                       : "";
  const std::vector<std::vector<std::string>> rows = {
      {"σ<sub>u</sub> [" + iu + "] (moving: about the trend)", limit_cell(still.stddev, exceeds(still.stddev, limit), 4),
       num(moving.stddev, 4), limit_cell(jnum(standstill, "input_stddev"), exceeds(jnum(standstill, "input_stddev"), limit), 4), limit_text},
      {"predicted σ<sub>u</sub> at standstill, linear sampled loop [" + iu + "]", "—", "—",
       limit_cell(predicted, exceeds(predicted, limit), 4), limit_text},
      {"total variation of u [" + iu + "/" + tu + "]", num(still.total_variation, 4), num(moving.total_variation, 4),
       num(jnum(standstill, "input_total_variation"), 4), "—"},
      {"samples at ±u_max [%]", limit_cell(pct(still.rail_fraction), exceeds(still.rail_fraction, rail_limit)),
       num(pct(moving.rail_fraction), 3), limit_cell(pct(jnum(standstill, "rail_fraction")), exceeds(jnum(standstill, "rail_fraction"), rail_limit)),
       std::isnan(rail_limit) ? "—" : num(pct(rail_limit), 3) + " %"},
      {"mean u [" + iu + "]", num(still.mean, 4), num(moving.mean, 4), "—", "—"}};
  h.raw(table({"", "standstill (re-simulated)", "moving, " + num(speed, 3) + " " + ou + "/" + tu + " (re-simulated)",
               "standstill, tuner (<code>" + escape(in.gains_source) + "</code>" + realizations + ")", "limit"},
              rows));
  if (standstill.is_object()) {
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

void tradeoff_section(Html& h, const ReportInputs& in, const io::Units& u) {
  const json& front = at(in.gains.document, "tradeoff");
  if (!front.is_array() || front.empty()) return;
  const std::string iu = escape(u.input), tu = escape(u.time);
  h.h2("tradeoff", "Speed against actuator noise", "trade-off");
  Plot p;
  p.title = "Settling time against the predicted standstill noise of u";
  p.x_label = "predicted σ_u at standstill [" + u.input + "]";
  p.y_label = "settling time [" + u.time + "]";
  std::vector<std::pair<double, double>> line;
  std::vector<std::vector<std::string>> rows;
  bool labelled_met = false, labelled_missed = false;
  const bool held = std::any_of(front.begin(), front.end(), [](const json& q) { return q.is_object() && q.contains("hold_input_stddev"); });
  double chosen_limit = kNaN;
  for (const auto& q : front) {
    const double limit = jnum(q, "max_input_noise"), x = jnum(q, "input_noise"), y = jnum(q, "settling_time");
    const bool met = at(q, "satisfied").is_boolean() && q["satisfied"].get<bool>();
    const bool chosen = at(q, "chosen").is_boolean() && q["chosen"].get<bool>();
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
    std::vector<std::string> row = {std::isnan(limit) ? "none" : num(limit, 4), num(jnum(q, "kp"), 4), num(jnum(q, "ki"), 4),
                                    num(jnum(q, "kd"), 4), num(jnum(q, "Tf"), 3), num(y, 4), num(jnum(q, "overshoot"), 3),
                                    num(x, 4)};
    if (held) row.push_back(num(jnum(q, "hold_input_stddev"), 4));
    row.push_back(num(jnum(q, "ms"), 3));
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

void baselines_section(Html& h, const ReportInputs& in, const io::Units& u, const TuneSpec& spec) {
  const json& gd = in.gains.document;
  if (!gd.contains("baselines") || !gd["baselines"].is_array() || gd["baselines"].empty()) return;
  h.h2("baselines", "Baselines", "baselines");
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
  const auto cell = [](double v, bool miss) { return limit_cell(v, miss); };
  const auto over = exceeds;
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

/// The unmodelled-dynamics set the tuner judged the gains on (gains.json "uncertainty_set"): one row per
/// plant, the nominal model first; a figure over its limit and the missed requirements in red.
void uncertainty_table(Html& h, const ReportInputs& in, const io::Units& u, const TuneSpec& spec) {
  const json& gd = in.gains.document;
  const json& set = at(gd, "uncertainty_set");
  if (!set.is_array() || set.empty()) return;
  const double sse_limit = effective_steady_state_error(spec);
  auto figures = [&](const json& m, std::vector<std::string>& row) {
    const double os = jnum(m, "overshoot"), settle = jnum(m, "settling_time"), sse = jnum(m, "steady_state_error");
    row.push_back(limit_cell(os, exceeds(os, spec.max_overshoot)));
    row.push_back(limit_cell(settle, exceeds(settle, spec.max_settling_time)));
    row.push_back(limit_cell(sse, exceeds(std::fabs(sse), sse_limit)));
  };
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> nominal = {"<b>nominal model</b>", num(in.model.plant.K, 4), num(in.model.plant.tau, 4),
                                      num(in.model.plant.delay, 3), "0"};
  figures(at(gd, "metrics"), nominal);
  std::string nominal_misses;
  for (const auto& r : at(gd, "requirements"))
    if (r.is_object() && !r.value("met", true)) nominal_misses += (nominal_misses.empty() ? "" : ", ") + escape(requirement_label(r.value("name", "")));
  nominal.push_back(nominal_misses.empty() ? "<span class=\"ok\">met</span>" : "<span class=\"miss\">missed: " + nominal_misses + "</span>");
  rows.push_back(nominal);
  for (const auto& member : set) {
    if (!member.is_object()) continue;
    std::vector<std::string> row = {escape(member.value("name", "?")), num(jnum(member, "K"), 4), num(jnum(member, "tau"), 4),
                                    num(jnum(member, "delay"), 3), num(jnum(member, "actuator_lag"), 3)};
    figures(at(member, "metrics"), row);
    std::string misses;
    for (const auto& name : at(member, "missed"))
      if (name.is_string()) misses += (misses.empty() ? "" : ", ") + escape(requirement_label(name.get<std::string>()));
    const bool met = at(member, "satisfied").is_boolean() && member["satisfied"].get<bool>();
    row.push_back(met && misses.empty() ? "<span class=\"ok\">met</span>"
                                        : "<span class=\"miss\">missed" + (misses.empty() ? std::string() : ": " + misses) + "</span>");
    rows.push_back(row);
  }
  const json& range = at(at(gd, "spec"), "uncertainty");
  std::string what = "the plants the tuner judged the gains on besides the model";
  if (range.is_object())
    what += ": K and τ ±" + num(100 * jnum(range, "K"), 3) + " % / ±" + num(100 * jnum(range, "tau"), 3) + " %, " +
            num(jnum(range, "delay"), 3) + " " + escape(u.time) + " more delay, an actuator lag of " + num(jnum(range, "lag"), 3) +
            " " + escape(u.time);
  h.p("Uncertainty set (" + what + "). The delay column is the plant's whole input delay; figures over a spec limit in red. "
      "The K/τ corners are simulated with one noise realization and without the standstill figures.");
  h.raw(table({"plant", "K", "τ [" + escape(u.time) + "]", "delay [" + escape(u.time) + "]", "lag [" + escape(u.time) + "]",
               "overshoot [%]", "settling [" + escape(u.time) + "]", "ss error [" + escape(u.output) + "]", "spec"},
              rows));
}

void robustness_section(Html& h, const ReportInputs& in, const io::Units& u, const TuneSpec& spec) {
  const json& gd = in.gains.document;
  const PidGains& g = in.gains.controller;
  h.h2("robustness", "Robustness", "robustness");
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
  uncertainty_table(h, in, u, spec);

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
  h.h2("convergence", "Optimizer convergence", "convergence");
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
div.notes{border-left:4px solid #E69F00;background:#fff6e0;padding:.3em .9em;margin:.8em 0}div.notes ul{margin:.3em 0}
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
  data_section(h, in, u);
  model_section(h, in, u);
  controller_section(h, in, u, spec);
  actuator_section(h, in, u, spec);
  tradeoff_section(h, in, u);
  baselines_section(h, in, u, spec);
  robustness_section(h, in, u, spec);
  convergence_section(h, in);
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
