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
// Scales are arithmetic: 2*pi/400, 1e-6, 12/255 (io/scale_expr.hpp).
// The file's format is told from its first bytes: "WPILOG" is a WPILib data log (--input/--output
// name entries, µs timestamps read as seconds), a JSON object with SysId keys is a legacy SysId file
// (its four tests become four runs; the output is its position, or its velocity with --output-kind
// velocity), anything else is CSV. Signals logged at their own instants (WPILog entries, long-format
// keys, --output-file) are joined at the output's timestamps with the input held (io/join.hpp).
// In a CSV, a blank input cell holds the input's previous value and a row with a blank output cell is
// dropped (the output is only known where it was sampled); rows before the input's first value are
// dropped; a blank time cell is an error.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "motortune/identify.hpp"
#include "motortune/io/csv.hpp"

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

/// Checks the scales, --sample-time and --output-kind (InvalidArgument); reads nothing.
void validate_log_options(const LogOptions& options);

/// The CSV columns the options select: time (unless --sample-time), input (unless --input-signal),
/// output; --segment as text. Blank cells: time refused, input held, output rows dropped.
io::CsvRequest log_csv_request(const LogOptions& options);

/// Appends the experiments of one parsed file (`data` read with log_csv_request(options); `path` names
/// it in Experiment::source), one per --segment label. The options must have passed validate_log_options.
void append_experiments(const LogOptions& options, const std::string& path, const io::CsvData& data,
                        std::vector<Experiment>& experiments);

/// Reads the files into experiments (one per file, or per segment label). Throws DataError with
/// FILE:LINE:COLUMN, InvalidArgument for bad option values.
std::vector<Experiment> read_experiments(const LogOptions& options);

/// Reads other files with the same column options (e.g. --validate).
std::vector<Experiment> read_experiments(const LogOptions& options, const std::vector<std::string>& files);

}  // namespace motortune::cli
