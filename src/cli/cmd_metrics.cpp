// placeholder: the metrics command is being written
#include "cli_common.hpp"
namespace motortune::cli {
void add_metrics_command(CLI::App& app, Context& /*context*/) { app.add_subcommand("metrics", "(not yet available)"); }
}  // namespace motortune::cli
