// motortune CLI — the whole command line as a function, so main() and the option-parsing fuzzer
// (tests/fuzz/fuzz_cli.cpp) run the same code.
#pragma once

#include <ostream>

namespace motortune::cli {

/// Parses `argv` (argv[0] = program name), runs the chosen command and maps errors to the exit codes
/// of cli_common.hpp. `out` receives the commands' results and summaries and CLI11's --help/--version
/// text; `err` their notes, warnings and progress, usage text and the "motortune: error: …" line.
/// Nothing else is written to std::cout or std::cerr.
/// With `parse_only` every command stops right after parsing and validating its options (flags
/// converted into the library's option structs, signal specs parsed): it reads no file, writes none,
/// never touches stdin and computes nothing, so the exit code is 0 or 2 (usage error).
int run_cli(int argc, const char* const* argv, std::ostream& out, std::ostream& err, bool parse_only = false);

}  // namespace motortune::cli
