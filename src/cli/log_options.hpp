// motortune CLI — the options that describe logged runs, shared by identify, report and autotune.
//
//   FILE...                 one or more CSV logs (fitted jointly)
//   --time COL              time column (name or 1-based index)             default "time"
//   --input COL             input column                                     default "input"
//   --output COL            output column                                    default "output"
//   --output-kind KIND      position | velocity                              default position
//   --input-scale F         input unit conversion (e.g. 12/255 for 8-bit PWM → V)
//   --output-scale F        output conversion (e.g. 0.0174533 for degrees → rad)
//   --time-scale F          time conversion to seconds (e.g. 1e-6 for microseconds)
//   --sample-time TS        no time column: t = row · TS [s]
//   --segment COL           text/number column whose value labels separate experiments in one file
//   --long T,K,V            long-format CSV (timestamp,key,value): --input and --output name keys
//   --output-file FILE      the output column is in this second CSV (its own --time column): joined
//   --input-signal SPEC     no input column: the input is this signal (simulate's language), e.g.
//                           step:amplitude=6,time=1 (time=auto: the onset of motion in the output);
//                           its clock starts at each run's first sample
// Scales are arithmetic: 2*pi/400, 1e-6, 12/255 (io/scale_expr.hpp). What is read, and how: the
// contract of io::read_logs (io/log_reader.hpp); these options only fill its io::LogSpec.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "motortune/experiment.hpp"
#include "motortune/io/log_reader.hpp"

namespace motortune::cli {

struct LogOptions {
  std::vector<std::string> files;
  std::string time = "time";
  std::string input = "input";
  std::string output = "output";
  std::string output_kind = "position";
  std::string input_scale = "1";
  std::string output_scale = "1";
  std::string time_scale = "1";
  double sample_time = 0.0;  ///< [s]; 0 = read the time column
  std::string segment;       ///< "" = one experiment per file
  std::string long_columns;  ///< "timestamp,key,value" selectors of a long-format CSV; "" = wide CSV
  std::string output_file;   ///< second CSV holding the output (joined on time); "" = none
  std::string input_signal;  ///< signal spec of the input when the log has none; "" = read --input
};

/// Registers the options on `cmd`; `files_required` makes the positional FILE list mandatory.
void add_log_options(CLI::App& cmd, LogOptions& options, bool files_required = true);

/// Parses the output kind (InvalidArgument for an unknown name).
OutputKind log_output_kind(const LogOptions& options);

/// The io::LogSpec the options describe: the scales evaluated, the output kind and --long parsed
/// (InvalidArgument naming the option); the other fields are checked by io::validate_log_spec.
io::LogSpec log_spec(const LogOptions& options);

/// Checks every option (log_spec, then io::validate_log_spec: InvalidArgument); reads nothing.
void validate_log_options(const LogOptions& options);

/// io::read_logs of the options' files, or of other files with the same column options (e.g.
/// --validate). Throws DataError with FILE:LINE:COLUMN, InvalidArgument for bad option values.
std::vector<Experiment> read_experiments(const LogOptions& options);
std::vector<Experiment> read_experiments(const LogOptions& options, const std::vector<std::string>& files);

}  // namespace motortune::cli
