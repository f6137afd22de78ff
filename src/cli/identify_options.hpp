// motortune CLI — the identification flags, shared by `identify` and `autotune`.
#pragma once

#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "log_options.hpp"
#include "motortune/identify.hpp"
#include "motortune/io/json_files.hpp"

namespace motortune::cli {

struct IdentifyFlags {
  std::string friction = "coulomb";
  bool no_offset = false;
  int max_delay = 10;
  int delay = -1;
  double horizon = 0.0;
  double huber = 0.0;
  std::vector<double> window;
  double u_max = std::numeric_limits<double>::infinity();
  std::string input_unit = "V";
  std::string output_unit = "rad";
};

/// Registers --friction, --no-offset, --max-delay, --delay, --horizon, --huber, --window, --input-unit,
/// --output-unit and, with `with_u_max`, --u-max on `cmd`. Without (autotune: one --u-max serves
/// tuning too) --horizon is named --fit-horizon.
void add_identify_flags(CLI::App& cmd, IdentifyFlags& flags, bool with_u_max = true);

/// The options the flags describe (InvalidArgument for bad values); the output kind from the log flags.
IdentifyOptions identify_options(const IdentifyFlags& flags, const LogOptions& log);

/// Units named by the flags.
io::Units identify_units(const IdentifyFlags& flags);

/// Parameter ± σ, delay, fit figures and warnings.
void print_identify_summary(std::ostream& out, const IdentifyResult& result, const FitFigures* validation);

}  // namespace motortune::cli
