// motortune — the self-contained HTML report of an identification and a tuning.
//
// One HTML file, nothing fetched from the network: CSS inline, every plot an inline <svg> drawn by
// svg_plot.hpp, each in its own <figure class="plot">. Sections, numbered in the order they appear (one
// whose keys are absent is left out; the navigation bar lists the sections present), each robust to the
// keys an older document lacks:
//   1. data        per experiment: source, samples, median row interval, time/input/output ranges (the
//                  output as "velocity [in/s]" for a velocity log, "angle [rad]" for an angular unit,
//                  "position [m]" otherwise); model.json "sampling": rows fitted, median interval, range,
//                  held-sample refresh period, gaps, and a histogram of the row intervals (bars);
//   2. model       parameters, each "fitted" (± σ) or "given" (model.json "given": --u-max, --delay,
//                  --no-offset; no σ; a file without the key: u_max given), correlation matrix
//                  (|ρ| > 0.99 flagged), warnings, fit % and RMSE; the sensor (model.json "measurement":
//                  quantum and counts per unit, noise σ, each with its method sentence, refresh period and
//                  velocity lag or "not detected"); measured vs simulated output and residuals over the
//                  whole log (ReportInputs::fit_traces: the caller's identify.hpp evaluate_fit, the exact
//                  model on the identification's shooting segments) with model.json "fit_window" shaded,
//                  and the validation logs if given (ReportInputs::validation_traces);
//                  RMSE and residuals in the logged output's unit (per second for a velocity log);
//   3. controller  the tuner's notes (gains on a search bound) first, gains in parallel and standard form
//                  (Ti = kp/ki, Td = kd/kp), requirements, export snippets; closed-loop step with the spec
//                  envelope (overshoot bound, ±band around the final value, steady-state band around r,
//                  rise/settling limits), control input with ±u_max, the load-disturbance response when
//                  the spec has one;
//   3b. tracking   with gains.json "tracking" (a --reference profile): the tracking error r − y with and
//                  without feedforward (two curves, the limit, the end of the move) and both largest
//                  errors during the move;
//   4. actuator    what the actuator will see: the gains re-simulated through the identified sensor (noise
//                  σ from model.json "measurement", else the spec's; quantization from plant.counts_per_unit;
//                  seed 1): u over the busiest 0.5 s of the standstill hold (second half of the step run,
//                  the tuner's hold) and of a ramp at min(2 out/s, 20 % of K·u_max); one table of σ_u (the
//                  ramp's about its linear trend), total variation per second and % of samples at ±u_max
//                  beside gains.json's metrics.standstill and the limits, and the predicted σ_u against
//                  spec.max_input_noise;
//   5. trade-off   with gains.json "tradeoff": settling time against the predicted standstill σ_u, one
//                  marker per point, the chosen one highlighted, and the table of every point;
//   6. baselines   overlay of every applicable baseline's step with the tuned one, table of metrics,
//                  spec misses marked;
//   7. robustness  Bode magnitude and phase of L(jω)·e^{−jωTs/2} with the margins marked; the
//                  uncertainty set (gains.json "uncertainty_set": K, τ, delay, lag, step figures, missed
//                  requirements in red); with a robust tuning, the step responses of the sampled plants
//                  (ReportInputs::robust_plants, drawn by the caller);
//   8. convergence best cost vs evaluation.
// Every figure printed in a table is read from the model and gains documents (the JSON files) through
// their typed readers (io/model_sections.hpp, io/gains_sections.hpp: an absent section is left out, a
// renamed or mistyped key is a DataError naming the file and the key), so the report and the files agree
// by construction — except the actuator table's columns headed
// "re-simulated", which the report computes itself; the plots are re-simulations of those documents
// with the core simulator (the same step, horizon and controller), and the fit traces and sampled plants
// the caller passes in. The report is analysis and rendering only: it links io and core, neither the
// identification (Ceres) nor the tuner (NLopt); the command line fills the inputs it cannot compute
// (src/cli/report_analysis.hpp), `report` and `autotune` alike.
#pragma once

#include <string>
#include <vector>

#include "motortune/identify_types.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/plant.hpp"

namespace motortune::report {

struct ReportInputs {
  std::vector<std::string> log_files;     ///< the logs, as the user named them
  std::vector<Experiment> experiments;    ///< the logs' experiments (identification data)
  std::vector<Experiment> validation;     ///< held-out experiments (optional)
  io::ModelDocument model;                ///< model.json (with identify's stddev/fit keys if present)
  io::GainsDocument gains;                ///< gains.json (with tune's metrics/baselines keys if present)
  // What the report shows but does not compute (it links neither the identification nor the tuner):
  // the caller fills these (the command line: cli/report_analysis.hpp). Empty: the plots are left out.
  /// The model on `experiments` (identify.hpp evaluate_fit with model.json's identification.friction,
  /// output_kind and fit.horizon), one trace per experiment: the fit plots.
  std::vector<FitTrace> fit_traces;
  /// The same on `validation`: the validation plots.
  std::vector<FitTrace> validation_traces;
  /// With gains.json "robust" {"plants": N}: the N plants tune drew (tune.hpp sample_plants of model.json's
  /// stddev/correlation with search.seed), whose step responses the robustness section plots.
  std::vector<PlantModel> robust_plants;
  std::string model_source = "model.json";  ///< file name shown in the report
  std::string gains_source = "gains.json";  ///< file name shown in the report
  std::string title = "motortune report";
};

/// Renders the whole report. Throws DataError when a document lacks what the report needs, or a section
/// of it has a key missing or of the wrong type ("gains.json: requirements[0].achieved: missing").
std::string render_report(const ReportInputs& inputs);

}  // namespace motortune::report
