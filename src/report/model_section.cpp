// motortune report — the data and model sections: the logs, the identified parameters, the sensor,
// the fit plots.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "report_internal.hpp"

namespace motortune::report::detail {
namespace {


constexpr const char* kWindowColor = "#56B4E9";

/// The fit window as model.json records it (identify --window), when the model was fitted on part of
/// the log: shaded in the identification's time plots, the samples outside still drawn.
bool fit_window(const Inputs& in, XBand& band) {
  const double start = in.model.fit_window_start, end = in.model.fit_window_end;
  if (!std::isfinite(start) && !std::isfinite(end)) return false;
  band = {start, end, "fit window", kWindowColor};
  return true;
}

std::string window_text(const Inputs& in) {
  const double start = in.model.fit_window_start, end = in.model.fit_window_end;
  const std::string tu = escape(in.model.units.time);
  return (std::isfinite(start) ? num(start, 6) + " " + tu : "the log's start") + " to " +
         (std::isfinite(end) ? num(end, 6) + " " + tu : "the log's end");
}

void fit_plots(Html& h, const std::vector<FitTrace>& traces, const Inputs& in, const std::string& what,
               bool windowed) {
  const io::Units& u = in.model.units;
  XBand window;
  const bool shade = windowed && fit_window(in, window);
  const std::string shaded = shade ? " The shaded span is the fit window (" + window_text(in) +
                                         ", <code>fit_window</code> in the model file); the samples outside it were "
                                         "not fitted and are drawn as the model predicts them."
                                   : "";
  for (std::size_t i = 0; i < traces.size() && i < kMaxExperimentPlots; ++i) {
    const FitTrace& t = traces[i];
    Plot fit;
    fit.title = what + ": measured vs model — " + t.source;
    fit.x_label = "time [" + u.time + "]";
    fit.y_label = output_label(in);
    fit.series.push_back({"measured", t.time, t.measured, kMeasuredColor});
    fit.series.push_back({"model", t.time, t.simulated, kTunedColor, true});
    if (shade) fit.xbands.push_back(window);
    h.raw(figure(fit, "Measured output and the identified model simulated from each shooting segment's fitted "
                      "initial state under the recorded input." + shaded));
    Plot residual;
    residual.title = what + ": residual — " + t.source;
    residual.x_label = fit.x_label;
    residual.y_label = "measured − model [" + output_unit(in) + "]";
    if (shade) residual.xbands.push_back(window);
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
void measurement_table(Html& h, const std::optional<MeasurementModel>& record, const PlantModel& plant, const io::Units& u,
                       const std::string& measured) {
  const std::string out = escape(u.output), mu = escape(measured);
  const std::string simulated =
      plant.counts_per_unit > 0
          ? "The simulations below quantize with the plant's counts_per_unit " + num(plant.counts_per_unit, 6) + " counts/" +
                out + " (q = " + num(1.0 / plant.counts_per_unit, 4) + " " + out + ")."
          : "The plant's counts_per_unit is 0: the simulations below do not quantize.";
  if (!record) {
    h.p("Sensor: the model file has no <code>measurement</code> record. " + simulated);
    return;
  }
  const MeasurementModel& m = *record;
  auto text = [](const std::string& v) { return v.empty() ? std::string("—") : escape(v); };
  auto detected = [&](double v) { return std::isnan(v) ? std::string("not detected") : num(v, 4) + " " + escape(u.time); };
  const double q = m.quantum, counts = m.counts_per_unit, sigma = m.noise_stddev;
  // The lattice and the noise are in the logged output's unit (per time for a velocity log).
  const std::string per = mu.find('/') == std::string::npos ? mu : "(" + mu + ")";
  const std::string quantum = q > 0 ? num(q, 6) + " " + mu + " (" + num(counts, 6) + " counts/" + per + ")" : "none detected";
  // What the controller sees: noise and quantization error add in variance (q²/12 for a uniform error).
  const double seen = std::sqrt((std::isnan(sigma) ? 0.0 : sigma * sigma) + (q > 0 ? q * q / 12.0 : 0.0));
  h.p("Measurement (the sensor as the log shows it; <code>measurement</code> in the model file):");
  h.raw(table({"sensor", "value", "how it was found"},
              {{"quantum q (counts per unit)", quantum, text(m.quantum_method)},
               {"noise σ", std::isnan(sigma) ? "—" : num(sigma, 4) + " " + mu, text(m.noise_method)},
               {"σ the controller sees √(σ² + q²/12)", num(seen, 4) + " " + mu, "noise and quantization error"},
               {"refresh period (the sensor's update interval)", detected(m.refresh_period), "—"},
               {"velocity lag (a filtered velocity behind the angle)", detected(m.velocity_lag), "—"}}));
  h.p(simulated);
}

}  // namespace

void data_section(Html& h, const Inputs& in, const io::Units& u) {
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
  h.raw(table({"experiment", "samples", "median interval", "time [" + escape(u.time) + "]",
               "input [" + escape(u.input) + "]", "output: " + escape(output_label(in))},
              rows));
  sampling_table(h, in, u);
}

void model_section(Html& h, const Inputs& in, const io::Units& u) {
  const io::ModelSections& ms = in.model_sections;
  h.h2("model", "Identified model", "model");
  h.p("P(s) = K e<sup>−s·delay</sup> / (s (τ s + 1)) with Coulomb/static friction, input offset and saturation "
      "(model file <code>" + escape(in.model_source) + "</code>).");
  const bool has_given = ms.given_written;
  const auto given = [&](const std::string& key) {
    return std::find(in.model.given.begin(), in.model.given.end(), key) != in.model.given.end();
  };
  const auto written = [&](const std::string& key) {
    const auto it = ms.plant_written.find(key);
    return it == ms.plant_written.end() ? kNaN : it->second;
  };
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
    const std::string key = r.key;
    const double value = written(key);
    const bool sigma_written = ms.stddev && ms.stddev->count(key) > 0;
    const double sigma = sigma_written ? ms.stddev->at(key) : kNaN;
    std::string shown = ms.plant_written.count(key) > 0 && std::isnan(value) ? "none" : num(value, 6);
    // model.json "given" names what the user fixed (--u-max, --delay, --no-offset); a file without the
    // key (older, or hand-written) has the saturation given, as identify never fits it.
    const bool is_given = has_given ? given(key) : key == "u_max";
    const bool fitted = !is_given && sigma_written;
    std::string basis = "not fitted";
    if (is_given) basis = "<b>given</b>";
    else if (fitted) basis = "fitted";
    else if (key == "delay" && ms.identification) basis = "fitted (searched on a grid, no σ)";
    else if (key == "static" && written("static") == written("coulomb")) basis = "= Vc (no separate static friction)";
    const bool show_sigma = fitted && !std::isnan(sigma);
    cells.push_back({r.name, shown, basis, show_sigma ? "± " + num(sigma, 2) : fitted ? "unavailable" : "—",
                     show_sigma && value != 0 ? num(100 * sigma / std::fabs(value), 2) + " %" : "—", escape(r.unit)});
  }
  h.raw(table({"parameter", "value", "", "σ", "σ / value", "unit"}, cells));
  if (has_given || ms.stddev_written)
    h.p("<b>fitted</b>: identified from the log, ± one standard deviation; <b>given</b>: fixed by the user (<code>given</code> "
        "in the model file: --u-max, --delay, --no-offset), no σ.");
  measurement_table(h, ms.measurement, in.model.plant, u, output_unit(in));

  if (ms.fit) {
    const FitFigures& f = ms.fit->figures;
    h.p("Fit: <b>" + num(f.nrmse_fit_percent, 4) + " %</b> (NRMSE fit 100·(1 − ‖y − ŷ‖/‖y − ȳ‖)), RMSE " + num(f.rmse) + " " +
        escape(output_unit(in)) + ", " + num(static_cast<double>(f.samples), 10) + " samples in " +
        num(static_cast<double>(f.segments), 10) + " shooting segments of " + num(f.horizon, 3) + " s; " +
        num(ms.fit->iterations, 10) + " iterations, " + escape(ms.fit->termination) + ".");
  }
  if (const std::string c = model_choice_paragraph(ms); !c.empty()) h.p(c);
  if (const std::string v = validation_paragraph(ms, output_unit(in)); !v.empty()) h.p(v);
  if (ms.correlation) {
    const io::CorrelationSection& c = *ms.correlation;
    std::vector<std::string> header = {""};
    for (const std::string& n : c.names) header.push_back(escape(n));
    std::vector<std::vector<std::string>> matrix;
    for (std::size_t i = 0; i < c.matrix.size(); ++i) {
      std::vector<std::string> row = {header[i + 1]};
      for (const double r : c.matrix[i]) {
        const bool flagged = std::fabs(r) > 0.99 && row.size() != i + 1;
        row.push_back(flagged ? "<span class=\"miss\">" + num(r, 3) + "</span>" : num(r, 3));
      }
      matrix.push_back(row);
    }
    h.p("Parameter correlation (|ρ| &gt; 0.99 in red: the log cannot separate those parameters):");
    h.raw(table(header, matrix, "compact"));
  }
  if (!ms.warnings.empty()) {
    h.raw("<ul class=\"warnings\">");
    for (const Warning& w : ms.warnings) h.raw("<li>⚠ " + escape(w.message) + "</li>");
    h.raw("</ul>\n");
  }
  if (std::isfinite(in.model.fit_window_start) || std::isfinite(in.model.fit_window_end))
    h.p("Fit window: " + window_text(in) + " (<code>fit_window</code>); the fit figures above are over that span only.");
  fit_plots(h, in.fit_traces, in, "identification", true);
  if (!in.validation.empty()) fit_plots(h, in.validation_traces, in, "validation", false);
}

}  // namespace motortune::report::detail
