// motortune — the self-contained HTML report of an identification and a tuning.
//
// One HTML file, nothing fetched from the network: CSS inline, every plot an inline <svg> drawn by
// svg_plot.hpp, each in its own <figure class="plot">. Sections:
//   1. data        per experiment: source, samples, median sample time, time/input/output ranges;
//   2. model       parameters ± σ, correlation matrix (|ρ| > 0.99 flagged), warnings, fit % and RMSE;
//                  measured vs simulated output and residuals (exact model on the identification's
//                  shooting segments, identify.hpp evaluate_fit), and the validation logs if given;
//   3. controller  gains in parallel and standard form (Ti = kp/ki, Td = kd/kp), export snippets;
//                  closed-loop step with the spec envelope (overshoot bound, ±band around the final
//                  value, steady-state band around r, rise/settling limits), control input with ±u_max,
//                  the load-disturbance response when the spec has one;
//   4. baselines   overlay of every applicable baseline's step with the tuned one, table of metrics,
//                  spec misses marked;
//   5. robustness  Bode magnitude and phase of L(jω)·e^{−jωTs/2} with the margins marked; with a robust
//                  tuning, the step responses of the sampled plants;
//   6. convergence best cost vs evaluation.
// Every figure printed in a table is read from the model and gains documents (the JSON files), so the
// report and the files agree by construction; the plots are re-simulations of those documents with
// the library's simulator (the same step, horizon and controller).
#pragma once

#include <string>
#include <vector>

#include "motortune/identify.hpp"
#include "motortune/io/json_files.hpp"

namespace motortune::report {

struct ReportInputs {
  std::vector<std::string> log_files;     ///< the logs, as the user named them
  std::vector<Experiment> experiments;    ///< the logs' experiments (identification data)
  std::vector<Experiment> validation;     ///< held-out experiments (optional)
  io::ModelDocument model;                ///< model.json (with identify's stddev/fit keys if present)
  io::GainsDocument gains;                ///< gains.json (with tune's metrics/baselines keys if present)
  std::string model_source = "model.json";  ///< file name shown in the report
  std::string gains_source = "gains.json";  ///< file name shown in the report
  std::string title = "motortune report";
};

/// Renders the whole report. Throws DataError when a document lacks what the report needs.
std::string render_report(const ReportInputs& inputs);

}  // namespace motortune::report
