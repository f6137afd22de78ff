// placeholder: the design command is being written
#include "cli_common.hpp"
namespace motortune::cli {
void add_design_command(CLI::App& app, Context& /*context*/) { app.add_subcommand("design", "(not yet available)"); }
}  // namespace motortune::cli
