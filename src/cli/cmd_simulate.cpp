// placeholder: the simulate command is being written
#include "cli_common.hpp"
namespace motortune::cli {
void add_simulate_command(CLI::App& app, Context& /*context*/) { app.add_subcommand("simulate", "(not yet available)"); }
}  // namespace motortune::cli
