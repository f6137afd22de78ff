#include "app.hpp"

#include <cstring>
#include <exception>
#include <iostream>
#include <new>
#include <stdexcept>

#include "cli_common.hpp"
#include "motortune/error.hpp"

namespace motortune::cli {
namespace {
int (*stdout_check)() = nullptr;
}  // namespace

void set_stdout_check(int (*check)()) { stdout_check = check; }

void flush_stdout(const Context& context) {
  std::ostream& out = context.out();
  out.flush();
  // The process's stdout (main's stream) also reports write(2)'s errors, which its state cannot show.
  const int error = stdout_check != nullptr && &out == &std::cout ? stdout_check() : 0;
  if (error != 0) throw DataError(std::string("stdout: cannot write: ") + std::strerror(error));
  if (!out) throw DataError("stdout: cannot write");
}

int run_cli(int argc, const char* const* argv, std::ostream& out, std::ostream& err, bool parse_only) {
  CLI::App app{"motortune: identify a DC motor from a logged run, tune its PID controller, report."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "motortune 0.1.0");
  Context context;
  context.parse_only = parse_only;
  context.out_stream = &out;
  context.err_stream = &err;
  add_design_command(app, context);
  add_simulate_command(app, context);
  add_metrics_command(app, context);
  add_identify_command(app, context);
  add_tune_command(app, context);
  add_report_command(app, context);
  add_autotune_command(app, context);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RequiredError& e) {
    // "motortune fit log.csv": CLI11 only says a subcommand is required; name the word it did not know.
    if (app.get_subcommands().empty() && !app.remaining().empty()) {
      err << "motortune: error: unknown command '" << app.remaining().front()
          << "' (commands: design, simulate, metrics, identify, tune, report, autotune; see --help)\n";
      return kExitUsage;
    }
    return app.exit(e, out, err) == 0 ? kExitOk : kExitUsage;
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0 in CLI11.
    const int code = app.exit(e, out, err);
    return code == 0 ? kExitOk : kExitUsage;
  } catch (const InvalidArgument& e) {
    err << "motortune: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const Error& e) {
    err << "motortune: error: " << e.what() << "\n";
    return kExitDataError;
  } catch (const std::length_error&) {  // a container asked for more than it can ever hold
    err << "motortune: error: out of memory: the run asks for more memory than can be allocated; nothing written\n";
    return kExitDataError;
  } catch (const std::bad_alloc&) {
    // Limits on every option and input keep a run within memory; this is what is left (a machine
    // with little memory), said as what it is rather than as an internal error.
    err << "motortune: error: out of memory: the run needs more memory than is available (a shorter log, "
           "--duration or horizon, or fewer --max-evaluations / --robust plants needs less); nothing written\n";
    return kExitDataError;
  } catch (const std::exception& e) {
    err << "motortune: internal error: " << e.what() << "\n";
    return kExitDataError;
  }
  return context.exit_code;
}

}  // namespace motortune::cli
