// motortune identify — fit the plant to logged runs and write model.json.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "identify_options.hpp"
#include "log_options.hpp"
#include "motortune/error.hpp"
#include "motortune/identify.hpp"
#include "motortune/io/files.hpp"
#include "motortune/io/identify_json.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/io/sampling.hpp"
#include "motortune/io/scale_expr.hpp"

namespace motortune::cli {
namespace {

struct IdentifyArgs {
  LogOptions log;
  IdentifyFlags flags;
  std::string model_path;
  std::vector<std::string> validate;
  std::string fit_data_path;
};

void run(const IdentifyArgs& a, const Context& context) {
  const IdentifyOptions options = identify_options(a.flags, a.log);
  if (context.parse_only) {
    validate_log_options(a.log);  // what read_experiments checks before it opens a file
    return;
  }
  // Everything is read and computed before anything is written: a failure leaves no model file.
  // Both outputs are checked first (neither may be a log), and written as one set, so an unwritable
  // --fit-data cannot leave a model.json behind.
  std::vector<io::NamedPath> inputs;
  for (const std::string& f : a.log.files) inputs.push_back({"the log", f});
  for (const std::string& f : a.validate) inputs.push_back({"the --validate log", f});
  io::check_distinct_paths(inputs, {{"--model-out", a.model_path}, {"--fit-data", a.fit_data_path}});
  if (!a.model_path.empty()) io::check_output_path(a.model_path);
  if (!a.fit_data_path.empty()) io::check_output_path(a.fit_data_path);
  const std::vector<Experiment> experiments = read_experiments(a.log);
  std::vector<Experiment> held_out;
  if (!a.validate.empty()) held_out = read_experiments(a.log, a.validate);
  ValidationFigures validation;
  const IdentifyResult result = identify_validated(experiments, held_out, options, a.flags, validation);
  if (result.status == IdentifyStatus::kFailed)
    throw Error("identification failed: " + result.termination + " (no model written)");
  print_identify_summary(context.out(), result, held_out.empty() ? nullptr : &validation);
  {
    // The sampling told as it is (median, range), and hints when a constant is absurd in the units.
    std::vector<const std::vector<double>*> times;
    io::FitSanityInput sanity;
    for (const Experiment& e : experiments) {
      times.push_back(&e.time);
      if (!e.time.empty()) sanity.duration = std::max(sanity.duration, e.time.back() - e.time.front());
    }
    const io::SamplingSummary sampling = io::describe_sampling(times);
    context.out() << "sampling: " << sampling.description << "\n";
    sanity.K = result.plant.K;
    sanity.tau = result.plant.tau;
    sanity.median_dt = sampling.median;
    sanity.time_scale = io::parse_scale_expression(a.log.time_scale, "--time-scale");
    sanity.output_unit = a.flags.output_unit;
    for (const std::string& hint : io::sanity_hints(sanity)) context.out() << "hint: " << hint << "\n";
  }
  const MeasurementModel measurement = identify_measurement(experiments, result, a.flags.measurement);
  print_measurement_summary(context.out(), measurement, identify_units(a.flags));
  io::OutputSet outputs;
  if (!a.model_path.empty()) {
    std::vector<std::string> sources;
    for (const Experiment& e : experiments) sources.push_back(e.source);
    const nlohmann::json doc = identified_model_json(result, measurement, identify_units(a.flags), sources,
                                                     held_out.empty() ? nullptr : &validation);
    outputs.add(a.model_path, io::dump_json_checked(doc, a.model_path));
  }
  if (!a.fit_data_path.empty()) outputs.add(a.fit_data_path, io::fit_traces_to_csv(result.traces));
  flush_stdout(context);  // the summary lost (a full disk): an error, and no files
  outputs.commit();
  if (!a.model_path.empty()) context.out() << "wrote " << a.model_path << "\n";
  if (!a.fit_data_path.empty()) context.out() << "wrote " << a.fit_data_path << "\n";
}

}  // namespace

void add_identify_command(CLI::App& app, Context& context) {
  auto args = std::make_shared<IdentifyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "identify",
      "Fit the DC-motor plant (K, tau, friction, offset, delay) to logged runs by output-error least "
      "squares (multiple shooting, Ceres) and write model.json with uncertainties and fit figures.");
  add_log_options(*cmd, args->log);
  add_identify_flags(*cmd, args->flags);
  cmd->add_option("-o,--model-out", args->model_path, "write the model here (model.json)");
  cmd->add_option("--validate", args->validate, "held-out log(s): predict them open loop (state from a short leading window, nothing refitted), "
                  "with the fit figures and a residual whiteness test");
  cmd->add_option("--fit-data", args->fit_data_path, "write experiment,time,measured,simulated,residual CSV");
  cmd->callback([args, &context] { run(*args, context); });
}

}  // namespace motortune::cli
