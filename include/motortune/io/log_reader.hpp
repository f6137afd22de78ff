// motortune I/O — logged runs into Experiments: what columns of which files hold time, input and
// output, and how to read them (identify, report and autotune read their logs through this).
//
// The file's format is told from its first bytes: "WPILOG" is a WPILib data log (`input`/`output`
// name entries, µs timestamps read as seconds), a JSON object with SysId keys is a legacy SysId file
// (its four tests become four runs; the output is its position, or its velocity for
// OutputKind::kVelocity), anything else is CSV (io/csv.hpp), or a long-format CSV when
// LogSpec::long_format is set (io/long_csv.hpp). Signals logged at their own instants (WPILog entries,
// long-format keys, LogSpec::output_file) are joined at the output's timestamps with the input held
// (io/join.hpp).
// In a CSV, a blank input cell holds the input's previous value and a row with a blank output cell is
// dropped (the output is only known where it was sampled); rows before the input's first value are
// dropped; a blank time cell is an error.
// Experiments: one per file, or one per `segment` label (in order of first appearance, file order
// within a label), named "FILE" or "FILE [SEGMENT=LABEL]" in Experiment::source (joined files
// "FILE + OUTPUT_FILE", SysId runs "FILE [test=NAME]"), with the file line of each sample and the
// 1-based columns of a wide CSV for messages.
// Scales multiply the logged values (time, input, output) as read; `sample_time` and `input_signal`
// replace a column that is not logged. An input signal's clock starts at each run's first sample
// (a micros() log starts at power-up); "time=auto" in it is the onset of motion of each run's output.
//
// Errors: DataError for a file that cannot be read or is malformed, its message naming FILE:LINE:COLUMN
// (or "FILE: " for the whole file); InvalidArgument for a LogSpec field outside its domain or fields
// that cannot be combined. Messages name a field by its command-line flag (--sample-time for
// LogSpec::sample_time), the name a user gave it by. Thread-safe: no shared state.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "motortune/experiment.hpp"
#include "motortune/io/csv.hpp"

namespace motortune::io {

/// The columns of a long-format CSV: one row per sample of one signal (its timestamp, its name, its
/// value); `LogSpec::input`/`output` then name keys.
struct LongColumns {
  std::string time;   ///< timestamp column (name or 1-based index)
  std::string key;    ///< column naming the signal
  std::string value;  ///< column holding its value
};

/// Which columns of a log hold a run, and how to convert them. Selectors are a header name or a
/// 1-based index (io/csv.hpp); in a WPILog or a long-format CSV `input`/`output` name entries/keys.
struct LogSpec {
  std::string time = "time";      ///< time column
  std::string input = "input";    ///< input column (e.g. voltage)
  std::string output = "output";  ///< output column: θ, or ω for kVelocity
  OutputKind output_kind = OutputKind::kPosition;  ///< what the output measures (SysId: which series)
  double input_scale = 1.0;   ///< [in per logged unit], e.g. 12/255 for 8-bit PWM → V; finite, ≠ 0
  double output_scale = 1.0;  ///< [out per logged unit], e.g. π/180 for degrees → rad; finite, ≠ 0
  double time_scale = 1.0;    ///< [s per logged unit], e.g. 1e-6 for µs; finite, ≠ 0
  double sample_time = 0.0;   ///< [s] no time column: sample i is at i·sample_time; 0 = read `time`
  std::string segment;        ///< text column whose values label separate runs in one file; "" = none
  std::optional<LongColumns> long_format;  ///< set: a long-format CSV (no segment, no sample_time)
  std::string output_file;   ///< second CSV holding `output` with its own `time` column, joined; "" = none
  std::string input_signal;  ///< no input column: the input as a signal spec (io/signal_spec.hpp), e.g.
                             ///< "step:amplitude=6,time=1" or time=auto; "" = read `input`
};

/// Checks the fields that need no file (sample_time, input_signal's syntax, the combinations);
/// InvalidArgument. read_logs calls it first.
void validate_log_spec(const LogSpec& spec);

/// The CSV columns the spec selects: time (unless sample_time), input (unless input_signal), output;
/// the segment as text. Blank cells: time refused, input held, output rows dropped.
CsvRequest log_csv_request(const LogSpec& spec);

/// Appends the experiments of one parsed wide CSV (`data` read with log_csv_request(spec); `path`
/// names it in Experiment::source), one per segment label. The spec must have passed
/// validate_log_spec. Throws DataError (input_signal time=auto on an output that never moves).
void append_experiments(const LogSpec& spec, const std::string& path, const CsvData& data,
                        std::vector<Experiment>& experiments);

/// Reads the files into experiments (see above). InvalidArgument when `files` is empty.
std::vector<Experiment> read_logs(const LogSpec& spec, const std::vector<std::string>& files);

}  // namespace motortune::io
