// motortune report — one self-contained HTML file from a log, its model and its gains.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "log_options.hpp"
#include "report_analysis.hpp"
#include "motortune/error.hpp"
#include "motortune/io/files.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/report/report.hpp"

namespace motortune::cli {
namespace {

struct ReportArgs {
  LogOptions log;
  std::vector<std::string> log_flag;  // --log, same as the positional files
  std::string model_path;
  std::string gains_path;
  std::vector<std::string> validate;
  std::string title = "motortune report";
  std::string output_path;
};

void run(ReportArgs& a, const Context& context) {
  a.log.files.insert(a.log.files.end(), a.log_flag.begin(), a.log_flag.end());
  if (a.log.files.empty()) throw InvalidArgument("give the log with --log LOG.csv");
  if (context.parse_only) {
    validate_log_options(a.log);  // what read_experiments checks before it opens a file
    return;
  }
  // Before the work, not after it; the report must not replace any of the files it reports on.
  std::vector<io::NamedPath> inputs = {{"--model", a.model_path}, {"--gains", a.gains_path}};
  for (const std::string& f : a.log.files) inputs.push_back({"the log", f});
  for (const std::string& f : a.validate) inputs.push_back({"the --validate log", f});
  io::check_distinct_paths(inputs, {{"--html", a.output_path}});
  io::check_output_path(a.output_path);
  report::ReportInputs in;
  in.log_files = a.log.files;
  in.model = io::read_model_file(a.model_path);
  in.gains = io::read_gains_file(a.gains_path);
  in.model_source = a.model_path;
  in.gains_source = a.gains_path;
  in.title = a.title;
  in.experiments = read_experiments(a.log);
  if (!a.validate.empty()) in.validation = read_experiments(a.log, a.validate);
  add_report_analysis(in);  // the fit traces and sampled plants the report plots
  // Rendered completely before anything is written: a failure leaves no report behind.
  const std::string html = report::render_report(in);
  io::write_file_atomic(a.output_path, html);
  context.out() << "wrote " << a.output_path << " (" << html.size() / 1024 << " KiB)\n";
}

}  // namespace

void add_report_command(CLI::App& app, Context& context) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "report", "Write a self-contained HTML report (inline SVG plots, nothing fetched) of a log, the model "
                "identified from it and the tuned gains.");
  add_log_options(*cmd, args->log, false);
  cmd->add_option("--log", args->log_flag, "the CSV log(s) the model was identified from");
  cmd->add_option("--model", args->model_path, "model.json (motortune.model/1)")->required();
  cmd->add_option("--gains", args->gains_path, "gains.json (motortune.gains/1)")->required();
  cmd->add_option("--validate", args->validate, "held-out log(s) to show the model's fit on");
  cmd->add_option("--title", args->title, "report title")->capture_default_str();
  cmd->add_option("-o,--html", args->output_path, "the report to write (report.html)")->required();
  cmd->callback([args, &context] { run(*args, context); });
}

}  // namespace motortune::cli
