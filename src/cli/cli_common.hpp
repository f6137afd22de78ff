// motortune CLI — shared conventions of the thin command-line layer.
//
// Every subcommand lives in its own cmd_*.cpp and registers itself through an add_*_command()
// function. Callbacks do their work by calling the library and printing; errors travel as the
// library's exceptions and run_cli() (app.hpp) maps them to exit codes:
//   0  success
//   1  data or runtime error (unreadable/malformed file, an output or stdout that cannot be written,
//      failed computation, out of memory)                                          DataError, Error
//   2  usage error (unknown option, missing argument, a parameter out of its domain, an output that is
//      an input or another output: io::check_distinct_paths)                       CLI11, InvalidArgument
//   3  tune: the specification cannot be met (best compromise written, "satisfied": false)
// Files are written through io::OutputSet / io::write_file_atomic (files.hpp), after every path was
// checked; what goes to stdout is checked with flush_stdout() before the files, and again at exit.
#pragma once

#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

namespace motortune::cli {

enum ExitCode : int { kExitOk = 0, kExitDataError = 1, kExitUsage = 2, kExitInfeasible = 3 };

/// State shared by the commands of one invocation.
struct Context {
  int exit_code = kExitOk;  ///< a command sets this for a non-error outcome such as kExitInfeasible
  std::ostream* out_stream = &std::cout;  ///< run_cli's `out`: results and summaries
  std::ostream* err_stream = &std::cerr;  ///< run_cli's `err`: notes, warnings, progress
  std::ostream& out() const { return *out_stream; }
  std::ostream& err() const { return *err_stream; }
  /// Stop after parsing and validating the options: read no file, write none, compute nothing (the
  /// option-parsing fuzzer). Checks that need a file's content are skipped.
  bool parse_only = false;
};

/// Pushes out what the command has printed on context.out() and throws DataError "stdout: cannot
/// write: …" when it could not be written (a full disk, a closed stdout). A command whose result goes
/// to stdout calls it before it writes its files, so a lost result leaves no files; main() checks
/// again at exit.
void flush_stdout(const Context& context);

/// Installed by main(): writes out the process's stdout buffer and returns the first write error
/// (errno), 0 if none. Without it (the fuzzer's streams) flush_stdout only looks at std::cout's state.
void set_stdout_check(int (*check)());

void add_design_command(CLI::App& app, Context& context);
void add_simulate_command(CLI::App& app, Context& context);
void add_metrics_command(CLI::App& app, Context& context);
void add_identify_command(CLI::App& app, Context& context);
void add_tune_command(CLI::App& app, Context& context);
void add_report_command(CLI::App& app, Context& context);
void add_autotune_command(CLI::App& app, Context& context);

}  // namespace motortune::cli
