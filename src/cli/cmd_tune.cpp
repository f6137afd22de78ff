// placeholder: the tune command is being written
#include "cli_common.hpp"
namespace motortune::cli {
void add_tune_command(CLI::App& app, Context& /*context*/) { app.add_subcommand("tune", "(not yet available)"); }
}  // namespace motortune::cli
