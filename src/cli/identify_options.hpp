// motortune CLI — the identification flags, shared by `identify` and `autotune`.
#pragma once

#include <limits>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "log_options.hpp"
#include "motortune/identify.hpp"
#include "motortune/identify_fields.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/measurement_model.hpp"

namespace motortune::cli {

struct IdentifyFlags {
  std::string friction = "auto";
  bool no_offset = false;
  /// The options that are rows of the field table (identify_fields.hpp) and have a flag: --max-delay,
  /// --delay, --horizon (autotune: --fit-horizon), --huber, --u-max; IdentifyOptions{}'s defaults.
  IdentifyOptions values;
  std::vector<std::pair<const IdentifyField*, CLI::Option*>> registered;  ///< the row of each flag added
  double validate_horizon = 1.0;  ///< --validate-horizon [s]
  std::vector<double> window;
  std::string input_unit = "V";
  std::string output_unit = "rad";
  MeasurementOverrides measurement;  ///< --counts-per-unit, --noise (NaN: estimated from the log)
};

/// Registers --friction, --no-offset, --max-delay, --delay, --horizon, --huber, --window,
/// --validate-horizon, --input-unit, --output-unit and, with `with_u_max`, --u-max on `cmd`. Without (autotune: one --u-max serves
/// tuning too) --horizon is named --fit-horizon.
void add_identify_flags(CLI::App& cmd, IdentifyFlags& flags, bool with_u_max = true);

/// The options the flags describe (InvalidArgument for bad values); the output kind from the log flags.
IdentifyOptions identify_options(const IdentifyFlags& flags, const LogOptions& log);

/// Units named by the flags.
io::Units identify_units(const IdentifyFlags& flags);

/// The sensor of the logs (quantum, noise), with the flags' overrides.
MeasurementModel identify_measurement(const std::vector<Experiment>& experiments, const IdentifyResult& result,
                                      const MeasurementOverrides& overrides);

/// model.json for an identification: the result with the measurement recorded (plant.counts_per_unit
/// for a position output, and the "measurement" section).
nlohmann::json identified_model_json(const IdentifyResult& result, const MeasurementModel& measurement,
                                     const io::Units& units, const std::vector<std::string>& sources,
                                     const ValidationFigures* validation);

/// One line: the measurement as identified.
void print_measurement_summary(std::ostream& out, const MeasurementModel& measurement, const io::Units& units);

/// Parameter ± σ, delay, fit figures and warnings.
void print_identify_summary(std::ostream& out, const IdentifyResult& result, const ValidationFigures* validation);

/// identify(), validated on the held-out logs of --validate when there are any (at the fit's horizon
/// and --validate-horizon; with --friction auto the candidates are then compared there).
IdentifyResult identify_validated(const std::vector<Experiment>& experiments, const std::vector<Experiment>& held_out,
                                  const IdentifyOptions& options, const IdentifyFlags& flags,
                                  ValidationFigures& validation);

}  // namespace motortune::cli
