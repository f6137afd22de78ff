// motortune — command-line entry point: parses, dispatches, maps errors to exit codes.
#include <exception>
#include <iostream>

#if defined(MOTORTUNE_HAVE_GLOG)
#include <glog/logging.h>
#endif

#include "cli_common.hpp"
#include "motortune/error.hpp"

int main(int argc, char** argv) {
  using namespace motortune;
#if defined(MOTORTUNE_HAVE_GLOG)
  FLAGS_minloglevel = google::GLOG_FATAL;  // solver chatter would interleave with the command's output
#endif
  CLI::App app{"motortune: identify a DC motor from a logged run, tune its PID controller, report."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "motortune 0.1.0");
  cli::Context context;
  cli::add_design_command(app, context);
  cli::add_simulate_command(app, context);
  cli::add_metrics_command(app, context);
  cli::add_identify_command(app, context);
  cli::add_tune_command(app, context);
  cli::add_report_command(app, context);
  cli::add_autotune_command(app, context);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0 in CLI11.
    const int code = app.exit(e);
    return code == 0 ? cli::kExitOk : cli::kExitUsage;
  } catch (const InvalidArgument& e) {
    std::cerr << "motortune: error: " << e.what() << "\n";
    return cli::kExitUsage;
  } catch (const Error& e) {
    std::cerr << "motortune: error: " << e.what() << "\n";
    return cli::kExitDataError;
  } catch (const std::exception& e) {
    std::cerr << "motortune: internal error: " << e.what() << "\n";
    return cli::kExitDataError;
  }
  return context.exit_code;
}
