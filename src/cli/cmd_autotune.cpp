// motortune autotune — one command from a logged CSV to model.json, gains.json and report.html:
// identify → tune → report. Everything is computed before anything is written, and the three files are
// written as one set (io::OutputSet), so a failure at any stage leaves no partial set of outputs.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "cli_common.hpp"
#include "identify_options.hpp"
#include "log_options.hpp"
#include "motortune/error.hpp"
#include "motortune/io/files.hpp"
#include "motortune/io/gain_export.hpp"
#include "motortune/io/identify_json.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/io/tune_json.hpp"
#include "motortune/report/report.hpp"
#include "report_analysis.hpp"
#include "tune_options.hpp"

namespace motortune::cli {
namespace {

struct AutotuneArgs {
  LogOptions log;
  IdentifyFlags identify;
  TuneFlags tune;
  std::vector<std::string> validate;  ///< --validate: held-out logs
  std::string out_dir;
  std::string title;
  bool quiet = false;
};

/// Progress on stderr unless --quiet: one line per stage; on a terminal also a live evaluation count
/// (a log file or a pipe gets the stage lines only, without control characters).
struct Progress {
  std::ostream* err = &std::cerr;
  bool enabled = false;
  bool terminal = false;
  void stage(const std::string& text) const {
    if (enabled) *err << (terminal ? "\r\033[K" : "") << "[autotune] " << text << "\n";
  }
  static void on_tune(void* user, int evaluations, double best_cost) {
    const auto* self = static_cast<const Progress*>(user);
    if (!self->enabled || !self->terminal) return;
    char line[128];
    std::snprintf(line, sizeof line, "\r\033[K[autotune] tuning: %d evaluations, best cost %.6g", evaluations,
                  best_cost);
    *self->err << line << std::flush;
  }
};

bool follow_needed(const TuneFlags& flags, const TuneResult& result) { return !result.satisfied || flags.tradeoff > 0; }

void run(AutotuneArgs& a, Context& context) {
  Progress progress;
  progress.err = &context.err();
  progress.enabled = !a.quiet;
  // The live count only on the process's own terminal (a caller's stream gets the stage lines).
  progress.terminal = &context.err() == &std::cerr && ::isatty(STDERR_FILENO) == 1;
  namespace fs = std::filesystem;
  const fs::path dir(a.out_dir);
  // The non-throwing status: a path the system refuses (too long, no permission) is the user's to fix,
  // not an internal error; "missing" is fine (created at the end).
  std::error_code status_error;
  const fs::file_status status = fs::status(dir, status_error);
  if (status.type() == fs::file_type::none)
    throw InvalidArgument("--out: cannot use '" + a.out_dir + "': " + status_error.message());
  if (fs::exists(status) && !fs::is_directory(status))
    throw InvalidArgument("--out: '" + a.out_dir + "' is not a folder");
  const std::string model_path = (dir / "model.json").string();
  const std::string gains_path = (dir / "gains.json").string();
  const std::string report_path = (dir / "report.html").string();

  // One --u-max serves both stages: the supply limit recorded in the model is the controller's limit;
  // so do --counts-per-unit and --noise (recorded as the model's measurement, simulated by tuning).
  for (const TuneFlags::NumberFlag& flag : a.tune.numbers) {
    if (flag.option->count() == 0) continue;
    if (flag.field == &TuneSpec::u_max) a.identify.values.u_max = flag.value;
    if (flag.field == &TuneSpec::counts_per_unit) a.identify.measurement.counts_per_unit = flag.value;
    if (flag.field == &TuneSpec::noise_stddev) a.identify.measurement.noise_stddev = flag.value;
  }
  // Options first, so a usage error costs no computation.
  const IdentifyOptions identify_opts = identify_options(a.identify, a.log);
  TuneSpec spec = build_spec(a.tune, !context.parse_only);
  if (context.parse_only) {
    validate_log_options(a.log);      // what read_experiments checks before it opens a file
    validate_robust_flag(a.tune);     // the rest of prepare_robust needs the identified model
    return;
  }
  // Before the work, not after it: the folder, each of the three files in it (DIR/report.html a
  // folder fails here, not after model.json is written), and none of them one of the inputs.
  io::check_output_folder(a.out_dir);
  std::vector<io::NamedPath> input_paths;
  for (const std::string& f : a.log.files) input_paths.push_back({"the log", f});
  for (const std::string& f : a.validate) input_paths.push_back({"the --validate log", f});
  input_paths.push_back({"--spec", a.tune.spec_path});
  io::check_distinct_paths(input_paths, {{"--out's model.json", model_path},
                                    {"--out's gains.json", gains_path},
                                    {"--out's report.html", report_path}});
  std::error_code folder_error;
  if (fs::is_directory(dir, folder_error))
    for (const std::string& path : {model_path, gains_path, report_path}) io::check_output_path(path);

  progress.stage("reading " + std::to_string(a.log.files.size()) + " log file(s)");
  const std::vector<Experiment> experiments = read_experiments(a.log);
  std::vector<Experiment> held_out;
  if (!a.validate.empty()) held_out = read_experiments(a.log, a.validate);
  // The supply limit is needed by tuning; without it the identification would be wasted work.
  if (!std::isfinite(a.identify.values.u_max) && !std::isfinite(spec.u_max))
    throw InvalidArgument("u_max: autotune needs the controller output limit (the supply voltage, or a current or torque "
                          "drive's limit, in the model's input unit): give --u-max, "
                          "e.g. --u-max 12; gains tuned for an unlimited actuator saturate on a real one");

  progress.stage("identifying the plant (Ceres)");
  ValidationFigures validation;
  const IdentifyResult identified = identify_validated(experiments, held_out, identify_opts, a.identify, validation);
  if (identified.status == IdentifyStatus::kFailed)
    throw Error("identification failed: " + identified.termination + " (nothing written)");
  std::vector<std::string> sources;
  for (const Experiment& e : experiments) sources.push_back(e.source);
  const ValidationFigures* validated = held_out.empty() ? nullptr : &validation;
  const MeasurementModel measurement = identify_measurement(experiments, identified, a.identify.measurement);
  const std::string model_text = io::dump_json_checked(
      identified_model_json(identified, measurement, identify_units(a.identify), sources, validated), model_path);
  const io::ModelDocument model = io::parse_model_json(model_text, model_path);
  if (!a.quiet) {
    print_identify_summary(context.out(), identified, validated);
    print_measurement_summary(context.out(), measurement, identify_units(a.identify));
  }

  std::string notes;
  apply_model_measurement(a.tune, model, spec, model_path, notes);
  const bool correlated = prepare_robust(a.tune, model, model_path, notes);
  progress.stage("tuning the controller (NLopt) on the identified nonlinear plant");
  a.tune.options.progress = &Progress::on_tune;
  a.tune.options.progress_user = &progress;
  const PlantModel plant = tuning_plant(a.tune, model.plant, notes);
  context.err() << notes;
  const TuneResult tuned = tune(plant, spec, a.tune.options);
  if (progress.enabled && progress.terminal) context.err() << "\n";
  if (follow_needed(a.tune, tuned)) progress.stage("re-tuning: the binding trade-off / the trade-off front");
  const TuneFollowUp follow = follow_up(plant, spec, a.tune, tuned);
  nlohmann::json gains = tuned_gains_json(tuned, a.tune, correlated, follow);
  gains["feedforward"] =
      io::feedforward_to_json(model_feedforward(model, model_path), model.units.input, model.units.output);
  const std::string gains_text = io::dump_json_checked(gains, gains_path);
  if (!a.quiet) {
    context.out() << "\n";
    print_tune_summary(context.out(), model_path, model, tuned);
  }

  progress.stage("writing the report");
  report::ReportInputs inputs;
  inputs.log_files = a.log.files;
  inputs.experiments = experiments;
  inputs.validation = held_out;
  inputs.model = model;
  inputs.gains = io::parse_gains_json(gains_text, gains_path);
  inputs.model_source = model_path;
  inputs.gains_source = gains_path;
  inputs.title = a.title.empty() ? "motortune report: " + a.log.files.front() : a.title;
  // The fit traces as `report` computes them from model.json (identify's own differ in the last digits:
  // the report of autotune and that of `motortune report` on its files are the same page), and the
  // plants the robust tuning drew.
  inputs.fit_traces = report_fit_traces(experiments, model.plant, model.document, model_path);
  if (!held_out.empty()) inputs.validation_traces = report_fit_traces(held_out, model.plant, model.document, model_path);
  if (inputs.gains.document.contains("robust")) inputs.robust_plants = a.tune.options.robust_plants;
  const std::string html = report::render_report(inputs);

  flush_stdout(context);  // the summaries lost (a full disk): an error, and no files (not even the folder)
  std::error_code created;
  fs::create_directories(dir, created);
  if (created) throw DataError(a.out_dir + ": cannot write: cannot create the folder: " + created.message());
  // One set: all three temporaries written before the first rename, under a lock of the folder (a
  // concurrent autotune into the same --out waits, so the set is one run's); a failure puts back the
  // files that were there.
  io::OutputSet outputs;
  outputs.add(model_path, model_text);
  outputs.add(gains_path, gains_text);
  outputs.add(report_path, html);
  outputs.commit();
  context.out() << "\nwrote " << model_path << ", " << gains_path << " and " << report_path << "\n";
  if (const int code = report_infeasible(context.err(), tuned, model.units, follow.diagnosis); code != kExitOk) context.exit_code = code;
}

}  // namespace

void add_autotune_command(CLI::App& app, Context& context) {
  auto args = std::make_shared<AutotuneArgs>();
  CLI::App* cmd = app.add_subcommand(
      "autotune",
      "Identify the plant from a log, tune the PID controller on the identified nonlinear plant and write "
      "DIR/model.json, DIR/gains.json and DIR/report.html. Exit code 3: the spec cannot be met (all three "
      "files are still written, \"satisfied\": false).");
  add_log_options(*cmd, args->log);
  add_identify_flags(*cmd, args->identify, false);
  add_tune_flags(*cmd, args->tune, true);
  cmd->add_option("--validate", args->validate,
                  "held-out log(s): predict them with the identified model (as identify --validate); model.json "
                  "and the report give the figures");
  cmd->add_option("--out", args->out_dir, "output folder (created if missing)")->required();
  cmd->add_option("--title", args->title, "report title");
  cmd->add_flag("-q,--quiet", args->quiet, "no progress and no summary");
  cmd->callback([args, &context] { run(*args, context); });
}

}  // namespace motortune::cli
