#include "log_options.hpp"

#include <algorithm>

#include "motortune/error.hpp"
#include "motortune/io/files.hpp"
#include "motortune/io/scale_expr.hpp"

namespace motortune::cli {
namespace {

/// The three selectors of --long (InvalidArgument unless exactly three non-empty names).
std::vector<std::string> long_selectors(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    parts.push_back(text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  if (parts.size() != 3 || std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); }))
    throw InvalidArgument("--long: '" + io::quote_for_message(text) +
                          "' must name three columns TIMESTAMP,KEY,VALUE (e.g. --long timestamp,key,value)");
  return parts;
}

}  // namespace

void add_log_options(CLI::App& cmd, LogOptions& o, bool files_required) {
  auto* files = cmd.add_option("files", o.files, "CSV log(s); several files are fitted jointly");
  if (files_required) files->required();
  cmd.add_option("--time", o.time, "time column (name or 1-based index)")->capture_default_str();
  cmd.add_option("--input", o.input, "input column (e.g. voltage)")->capture_default_str();
  cmd.add_option("--output", o.output, "output column (angle, or velocity with --output-kind velocity)")
      ->capture_default_str();
  cmd.add_option("--output-kind", o.output_kind, "position | velocity")->capture_default_str();
  cmd.add_option("--input-scale", o.input_scale, "factor applied to the input (e.g. 12/255: PWM → V)")
      ->capture_default_str();
  cmd.add_option("--output-scale", o.output_scale, "factor applied to the output (e.g. 0.0174533: deg → rad)")
      ->capture_default_str();
  cmd.add_option("--time-scale", o.time_scale, "factor converting the time column to seconds (1e-6 for µs)")
      ->capture_default_str();
  cmd.add_option("--sample-time", o.sample_time, "no time column: sample i is at i·TS [s]");
  cmd.add_option("--segment", o.segment, "column whose values label separate experiments in one file");
  cmd.add_option("--long", o.long_columns,
                 "long-format CSV: the TIMESTAMP,KEY,VALUE columns (--input/--output then name keys)");
  cmd.add_option("--output-file", o.output_file,
                 "second CSV holding the --output column (with its own --time column), joined on time");
  cmd.add_option("--input-signal", o.input_signal,
                 "no input column: the input as a signal spec, e.g. step:amplitude=6,time=1 (time=auto: "
                 "the onset of motion)");
}

OutputKind log_output_kind(const LogOptions& o) {
  OutputKind kind;
  if (!parse_output_kind(o.output_kind, kind))
    throw InvalidArgument("--output-kind: '" + o.output_kind + "' is not position or velocity");
  return kind;
}

io::LogSpec log_spec(const LogOptions& o) {
  io::LogSpec spec;
  spec.time = o.time;
  spec.input = o.input;
  spec.output = o.output;
  spec.input_scale = io::parse_scale_expression(o.input_scale, "--input-scale");  // 2*pi/400, 1e-6, 12/255
  spec.output_scale = io::parse_scale_expression(o.output_scale, "--output-scale");
  spec.time_scale = io::parse_scale_expression(o.time_scale, "--time-scale");
  spec.output_kind = log_output_kind(o);
  spec.sample_time = o.sample_time;
  spec.segment = o.segment;
  if (!o.long_columns.empty()) {
    const std::vector<std::string> columns = long_selectors(o.long_columns);
    spec.long_format = io::LongColumns{columns[0], columns[1], columns[2]};
  }
  spec.output_file = o.output_file;
  spec.input_signal = o.input_signal;
  return spec;
}

void validate_log_options(const LogOptions& o) { io::validate_log_spec(log_spec(o)); }

std::vector<Experiment> read_experiments(const LogOptions& o) { return read_experiments(o, o.files); }

std::vector<Experiment> read_experiments(const LogOptions& o, const std::vector<std::string>& files) {
  return io::read_logs(log_spec(o), files);
}

}  // namespace motortune::cli
