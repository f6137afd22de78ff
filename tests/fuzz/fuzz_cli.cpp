// Fuzz target: the option parsing and validation of every command (cli::run_cli in parse-only mode:
// no file is read or written, nothing is computed).
//
// Input → argv: the bytes after the first are split on '\n' and '\0' into arguments. The first byte
// picks the command, so that mutations keep reaching each one: (byte % 8) == 0 takes the arguments as
// they are (the command is then the first of them), 1..7 put design, simulate, metrics, identify,
// tune, report or autotune in front. Seeds start with a digit: "4--friction\nstiction\nrun.csv".
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "app.hpp"
#include "fuzz_check.hpp"

namespace {

constexpr const char* kCommands[] = {nullptr,    "design", "simulate", "metrics",
                                     "identify", "tune",   "report",   "autotune"};
constexpr std::size_t kMaxArguments = 64;  // more only repeats what CLI11 already does for 64

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  if (size == 0) return 0;
  std::vector<std::string> arguments = {"motortune"};
  if (const char* command = kCommands[bytes[0] % 8]) arguments.emplace_back(command);
  const std::string_view rest(reinterpret_cast<const char*>(bytes) + 1, size - 1);
  std::size_t begin = 0;
  while (begin <= rest.size() && arguments.size() < kMaxArguments) {
    std::size_t end = begin;
    while (end < rest.size() && rest[end] != '\n' && rest[end] != '\0') ++end;
    arguments.emplace_back(rest.substr(begin, end - begin));
    begin = end + 1;
  }
  std::vector<const char*> argv;
  for (const std::string& a : arguments) argv.push_back(a.c_str());
  argv.push_back(nullptr);

  std::ostringstream out;
  std::ostringstream err;
  const int code = motortune::cli::run_cli(static_cast<int>(arguments.size()), argv.data(), out, err, true);
  // Parse-only reads no file: success (0, e.g. --help) or a usage error (2); never a data error (1,
  // which also covers "internal error": an unexpected exception type).
  if (code != 0 && code != 2) {
    std::fprintf(stderr, "exit code %d, stderr: %s\n", code, err.str().c_str());
    FUZZ_CHECK(code == 0 || code == 2);
  }
  return 0;
}
