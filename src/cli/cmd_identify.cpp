// motortune identify — fit the plant to logged runs and write model.json.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "log_options.hpp"
#include "motortune/error.hpp"
#include "motortune/identify.hpp"
#include "motortune/io/files.hpp"
#include "motortune/io/identify_json.hpp"
#include "motortune/io/json_files.hpp"

namespace motortune::cli {
namespace {

struct IdentifyArgs {
  LogOptions log;
  std::string friction = "coulomb";
  bool no_offset = false;
  int max_delay = 10;
  int delay = -1;
  double horizon = 0.0;
  double huber = 0.0;
  std::vector<double> window;
  double u_max = std::numeric_limits<double>::infinity();
  std::string input_unit = "V", output_unit = "rad";
  std::string model_path;
  std::vector<std::string> validate;
  std::string fit_data_path;
};

std::string format(const char* spec, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, spec, value);
  return buffer;
}

void print_summary(const IdentifyResult& r, const FitFigures* validation) {
  std::cout << "identified (" << to_string(r.friction) << " friction, " << to_string(r.output_kind)
            << " output, " << r.fit.samples << " samples, " << r.fit.segments << " segments of "
            << format("%.3g", r.fit.horizon) << " s): " << to_string(r.status) << "\n";
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    std::cout << "  " << r.names[i] << " = " << format("%.6g", r.values[i]);
    if (std::isfinite(r.stddev[i])) std::cout << " ± " << format("%.2g", r.stddev[i]);
    std::cout << "\n";
  }
  std::cout << "  delay = " << format("%.6g", r.plant.delay) << " s (" << r.delay_samples << " samples)\n";
  std::cout << "fit: " << format("%.2f", r.fit.nrmse_fit_percent) << " % (rmse " << format("%.4g", r.fit.rmse)
            << ", " << r.iterations << " iterations)\n";
  if (validation)
    std::cout << "validation: " << format("%.2f", validation->nrmse_fit_percent) << " % (rmse "
              << format("%.4g", validation->rmse) << ", " << validation->samples << " samples)\n";
  for (const std::string& w : r.warnings) std::cout << "warning: " << w << "\n";
}

void run(const IdentifyArgs& a) {
  IdentifyOptions options;
  if (!parse_friction_model(a.friction, options.friction))
    throw InvalidArgument("--friction: '" + a.friction + "' is not none, coulomb, stiction or asymmetric");
  options.output_kind = log_output_kind(a.log);
  options.fit_offset = !a.no_offset;
  options.max_delay_samples = a.max_delay;
  options.delay_samples = a.delay;
  options.horizon = a.horizon;
  options.huber_scale = a.huber;
  options.u_max = a.u_max;
  if (!a.window.empty()) {
    if (a.window.size() != 2) throw InvalidArgument("--window takes START,END [s]");
    options.window_start = a.window[0];
    options.window_end = a.window[1];
  }
  // Everything is read and computed before anything is written: a failure leaves no model file.
  const std::vector<Experiment> experiments = read_experiments(a.log);
  std::vector<Experiment> held_out;
  if (!a.validate.empty()) held_out = read_experiments(a.log, a.validate);
  const IdentifyResult result = identify(experiments, options);
  if (result.status == IdentifyStatus::kFailed)
    throw Error("identification failed: " + result.termination + " (no model written)");
  FitFigures validation;
  std::vector<FitTrace> validation_traces;
  if (!held_out.empty()) {
    IdentifyOptions validation_options = options;
    validation_options.horizon = result.fit.horizon;
    validation = evaluate_fit(result.plant, held_out, validation_options, &validation_traces);
  }
  print_summary(result, held_out.empty() ? nullptr : &validation);
  io::Units units;
  units.input = a.input_unit;
  units.output = a.output_unit;
  std::string fit_csv;
  if (!a.fit_data_path.empty()) fit_csv = io::fit_traces_to_csv(result.traces);
  if (!a.model_path.empty()) {
    std::vector<std::string> sources;
    for (const Experiment& e : experiments) sources.push_back(e.source);
    const nlohmann::json doc =
        io::identify_result_to_json(result, units, sources, held_out.empty() ? nullptr : &validation);
    io::write_file_atomic(a.model_path, io::dump_json(doc));
    std::cout << "wrote " << a.model_path << "\n";
  }
  if (!a.fit_data_path.empty()) {
    io::write_file_atomic(a.fit_data_path, fit_csv);
    std::cout << "wrote " << a.fit_data_path << "\n";
  }
}

}  // namespace

void add_identify_command(CLI::App& app, Context& /*context*/) {
  auto args = std::make_shared<IdentifyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "identify",
      "Fit the DC-motor plant (K, tau, friction, offset, delay) to logged runs by output-error least "
      "squares (multiple shooting, Ceres) and write model.json with uncertainties and fit figures.");
  add_log_options(*cmd, args->log);
  cmd->add_option("--friction", args->friction, "none | coulomb | stiction | asymmetric")->capture_default_str();
  cmd->add_flag("--no-offset", args->no_offset, "do not fit an input offset");
  cmd->add_option("--max-delay", args->max_delay, "largest input delay searched [samples]")->capture_default_str();
  cmd->add_option("--delay", args->delay, "fixed input delay [samples] (no search)");
  cmd->add_option("--horizon", args->horizon, "multiple-shooting segment length [s] (default ≈ 5 tau)");
  cmd->add_option("--huber", args->huber, "robust (Huber) loss scale [output units]; 0 = least squares");
  cmd->add_option("--window", args->window, "fit only START,END [s]")->delimiter(',')->expected(2);
  cmd->add_option("--u-max", args->u_max, "input saturation to record in the model [input units]");
  cmd->add_option("--input-unit", args->input_unit, "unit name of the (scaled) input")->capture_default_str();
  cmd->add_option("--output-unit", args->output_unit, "unit name of the (scaled) output")->capture_default_str();
  cmd->add_option("-o,--model-out", args->model_path, "write the model here (model.json)");
  cmd->add_option("--validate", args->validate, "held-out log(s): report the fit figures there too");
  cmd->add_option("--fit-data", args->fit_data_path, "write experiment,time,measured,simulated,residual CSV");
  cmd->callback([args] { run(*args); });
}

}  // namespace motortune::cli
