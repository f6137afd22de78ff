// motortune tune — searches PID gains that meet a step-response spec on the identified nonlinear plant.
//
// Exit codes (cli_common.hpp): 0 the spec is met; 3 it cannot be met — the best compromise is still
// written with "satisfied": false and the summary says which requirement misses and by how much;
// 1/2 data or usage errors.
#include <iostream>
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
  bool quiet = false;
};

void run(TuneArgs& a, Context& context) {
  // parse_only: neither the model nor --spec FILE is read; the flags are validated on the defaults.
  const io::ModelDocument model = context.parse_only ? io::ModelDocument{} : io::read_model_file(a.model_path);
  TuneSpec spec = build_spec(a.flags, !context.parse_only);
  io::ExportFormat format = io::ExportFormat::kJson;
  if (!a.export_format.empty() && !io::parse_export_format(a.export_format, format))
    throw InvalidArgument("--export must be c-header, ros2-yaml or json, got '" + a.export_format + "'");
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

  const TuneResult result = tune(model.plant, spec, a.flags.options);
  const TuneFollowUp follow = follow_up(model.plant, spec, a.flags, result);
  const std::string gains_text =
      a.output_path.empty()
          ? std::string()
          : io::dump_json_checked(tuned_gains_json(result, a.flags, correlated, follow), a.output_path);
  const std::string export_text = a.export_format.empty() ? std::string() : io::export_gains(result.gains, format);
  // The export on stdout first: if it cannot be written (a full disk), no gains.json appears either.
  if (export_to_stdout) {
    std::cout << export_text;
    flush_stdout();
  }
  // With the export on stdout the summary would corrupt it: it goes to stderr instead. It is printed
  // (and stdout checked) before the files are written: a lost summary is an error that writes nothing.
  std::ostream& summary = export_to_stdout ? std::cerr : std::cout;
  std::cerr << notes;  // warnings go to stderr even with --quiet
  if (!a.quiet) print_tune_summary(summary, a.model_path, model, result);
  flush_stdout();
  io::OutputSet outputs;
  if (!a.output_path.empty()) outputs.add(a.output_path, gains_text);
  if (!a.export_format.empty() && !export_to_stdout) outputs.add(a.export_path, export_text);
  outputs.commit();
  if (!a.quiet) {
    if (!a.output_path.empty()) summary << "\nwrote " << a.output_path << "\n";
    if (!a.export_format.empty() && !export_to_stdout) summary << "wrote " << a.export_path << "\n";
  }
  if (const int code = report_infeasible(result, model.units, follow.diagnosis); code != kExitOk) context.exit_code = code;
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
  cmd->add_option("--export", args->export_format, "also write the gains as c-header | ros2-yaml | json");
  cmd->add_option("--export-file", args->export_path, "file for --export ('-' = stdout, summary to stderr)")
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "no summary");
  cmd->callback([args, &context] { run(*args, context); });
}

}  // namespace motortune::cli
