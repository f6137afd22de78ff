// motortune tune — searches PID gains that meet a step-response spec on the identified nonlinear plant.
//
// Exit codes (cli_common.hpp): 0 the spec is met; 3 it cannot be met — the best compromise is still
// written with "satisfied": false and the summary says which requirement misses and by how much;
// 1/2 data or usage errors.
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <string>

#include "cli_common.hpp"
#include "motortune/error.hpp"
#include "motortune/io/files.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/io/gain_export.hpp"
#include "motortune/io/tune_json.hpp"
#include "motortune/tune.hpp"
#include "tune_options.hpp"

namespace motortune::cli {
namespace {

struct TuneArgs {
  std::string model_path;
  std::string output_path;
  TuneFlags flags;
  std::string export_format;
  std::string export_path = "-";
  double torque_constant = std::numeric_limits<double>::quiet_NaN();  // [N·m/A], moteus' conversion
  double resistance = std::numeric_limits<double>::quiet_NaN();       // [Ω]
  double bus_voltage = 12.0;  // [V], the duty / PWM scaling of rev-sparkmax and arduino
  bool quiet = false;
};

void run(TuneArgs& a, Context& context) {
  // parse_only: neither the model nor --spec FILE is read; the flags are validated on the defaults.
  const io::ModelDocument model = context.parse_only ? io::ModelDocument{} : io::read_model_file(a.model_path);
  TuneSpec spec = build_spec(a.flags, !context.parse_only);
  io::ExportFormat format = io::ExportFormat::kJson;
  if (!a.export_format.empty() && !io::parse_export_format(a.export_format, format))
    throw InvalidArgument("--export must be one of " + io::export_format_names() + ", got '" + a.export_format + "'");
  if (!(a.bus_voltage > 0.0) || !std::isfinite(a.bus_voltage) || a.bus_voltage > 1e6)
    throw InvalidArgument("--bus-voltage must be finite and > 0 [V]");
  if (!std::isnan(a.torque_constant) && !(std::isfinite(a.torque_constant) && a.torque_constant > 0.0))
    throw InvalidArgument("--torque-constant must be finite and > 0 [N*m/A]");
  if (!std::isnan(a.resistance) && !(std::isfinite(a.resistance) && a.resistance > 0.0))
    throw InvalidArgument("--resistance must be finite and > 0 [ohm]");
  if (context.parse_only) {
    validate_robust_flag(a.flags);  // the rest of prepare_robust needs the model's uncertainty
    return;
  }
  std::string notes;
  apply_model_measurement(a.flags, model, spec, a.model_path, notes);
  const bool correlated = prepare_robust(a.flags, model, a.model_path, notes);
  const bool export_to_stdout = !a.export_format.empty() && a.export_path == "-";
  // Both outputs are checked before the search (neither may be an input, nor both one file) and
  // written as one set once both texts are made, so a failure leaves neither file.
  io::check_distinct_paths({{"the model", a.model_path}, {"--spec", a.flags.spec_path}},
                           {{"--output", a.output_path},
                            {"--export-file", a.export_format.empty() ? std::string() : a.export_path}});
  if (!a.output_path.empty()) io::check_output_path(a.output_path);
  if (!a.export_format.empty() && !export_to_stdout) io::check_output_path(a.export_path);

  const PlantModel plant = tuning_plant(a.flags, model.plant, notes);
  const Feedforward feedforward = model_feedforward(model, a.model_path);
  io::ExportContext export_context;
  export_context.feedforward = feedforward;
  export_context.input_unit = model.units.input;
  export_context.output_unit = model.units.output;
  export_context.plant_gain = model.plant.K;
  export_context.bus_voltage = a.bus_voltage;
  export_context.torque_constant = a.torque_constant;
  export_context.resistance = a.resistance;
  const io::InputQuantity input = io::input_kind(model.units.input).quantity;
  if (!std::isnan(a.resistance) && (input == io::InputQuantity::kCurrent || input == io::InputQuantity::kTorque))
    notes += "note: --resistance is not used: the model's input is '" + model.units.input +
             "', a current or torque drive's (the winding resistance converts a voltage model only)\n";
  // An export the target cannot take (a per-rotation target and an unknown unit, a volt target and a
  // current or torque model) fails before the search.
  if (!a.export_format.empty()) (void)io::export_gains(PidGains{}, format, export_context);

  const TuneResult result = tune(plant, spec, a.flags.options);
  // A tuned cascade is exported as it was tuned, not re-mapped from its PID equivalent.
  if (result.spec.structure == TuneSpec::Structure::kCascade) export_context.cascade = result.cascade;
  const TuneFollowUp follow = follow_up(plant, spec, a.flags, result);
  std::string gains_text;
  if (!a.output_path.empty()) {
    nlohmann::json gains = tuned_gains_json(result, a.flags, correlated, follow);
    gains["feedforward"] = io::feedforward_to_json(feedforward, model.units.input, model.units.output);
    gains_text = io::dump_json_checked(gains, a.output_path);
  }
  const std::string export_text =
      a.export_format.empty() ? std::string() : io::export_gains(result.gains, format, export_context);
  // The export on stdout first: if it cannot be written (a full disk), no gains.json appears either.
  if (export_to_stdout) {
    context.out() << export_text;
    flush_stdout(context);
  }
  // With the export on stdout the summary would corrupt it: it goes to stderr instead. It is printed
  // (and stdout checked) before the files are written: a lost summary is an error that writes nothing.
  std::ostream& summary = export_to_stdout ? context.err() : context.out();
  context.err() << notes;  // warnings go to stderr even with --quiet
  if (!a.quiet) print_tune_summary(summary, a.model_path, model, result);
  flush_stdout(context);
  io::OutputSet outputs;
  if (!a.output_path.empty()) outputs.add(a.output_path, gains_text);
  if (!a.export_format.empty() && !export_to_stdout) outputs.add(a.export_path, export_text);
  outputs.commit();
  if (!a.quiet) {
    if (!a.output_path.empty()) summary << "\nwrote " << a.output_path << "\n";
    if (!a.export_format.empty() && !export_to_stdout) summary << "wrote " << a.export_path << "\n";
  }
  if (const int code = report_infeasible(context.err(), result, model.units, follow.diagnosis); code != kExitOk) context.exit_code = code;
}

}  // namespace

void add_tune_command(CLI::App& app, Context& context) {
  auto args = std::make_shared<TuneArgs>();
  CLI::App* cmd = app.add_subcommand(
      "tune",
      "Search PID gains (NLopt) that meet overshoot, rise-time, settling, steady-state-error, disturbance and "
      "robustness limits on the identified nonlinear plant. Exit code 3: the spec cannot be met (the best "
      "compromise is still written, \"satisfied\": false).");
  cmd->add_option("model", args->model_path, "model.json (motortune.model/1)")->required();
  cmd->add_option("-o,--output", args->output_path, "write gains.json (controller, metrics, margins, baselines)");
  add_tune_flags(*cmd, args->flags);
  cmd->add_option("--export", args->export_format,
                  "also write the gains in a target's form and units: " + io::export_format_names());
  cmd->add_option("--torque-constant", args->torque_constant,
                  "motor torque constant [N*m/A]: --export moteus of a voltage (with --resistance) or current "
                  "model, odrive of a current model (N*m gains), simplefoc of a torque model");
  cmd->add_option("--resistance", args->resistance, "motor winding resistance [ohm], for --export moteus of a voltage model");
  cmd->add_option("--bus-voltage", args->bus_voltage,
                  "supply voltage the duty (rev-sparkmax) and PWM (arduino) exports scale by [V]")
      ->capture_default_str();
  cmd->add_option("--export-file", args->export_path, "file for --export ('-' = stdout, summary to stderr)")
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "no summary");
  cmd->callback([args, &context] { run(*args, context); });
}

}  // namespace motortune::cli
