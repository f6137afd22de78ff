// placeholder: the identify command is being written
#include "cli_common.hpp"
namespace motortune::cli {
void add_identify_command(CLI::App& app, Context& /*context*/) { app.add_subcommand("identify", "(not yet available)"); }
}  // namespace motortune::cli
