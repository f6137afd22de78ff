// motortune I/O — model.json and gains.json.
//
//   model.json  {"format": "motortune.model/1",
//                "plant": {"K", "tau", "coulomb", "static", "offset", "delay", "u_max"},
//                "units": {"input": "V", "output": "rad", "time": "s"}, "parameter_units": {"K", …}, ...}
//               u_max null or absent = no saturation; "counts_per_unit" optional (0 = none);
//               optional "measurement": {"counts_per_unit", "quantum", "quantum_method", "noise_stddev",
//               "noise_method", "refresh_period", "velocity_lag"} (measurement.hpp; identify writes it);
//               optional "fit_window": {"start", "end"} (null = the whole log) and "given": [plant keys].
//   gains.json  {"format": "motortune.gains/1",
//                "controller": {"kp", "ki", "kd", "Tf", "Ts", "u_max", "anti_windup",
//                               "setpoint_weight", "derivative_on"}, ...}
//               anti_windup "none" | "clamping" | "back-calculation"; derivative_on "measurement" |
//               "error"; u_max null = no limit; "tracking_time" optional.
// Required: plant.K, plant.tau; controller.kp, .ki, .kd, .Ts. Other keys default to the PlantModel /
// PidGains defaults (no friction, offset, delay or limit; clamping, b = 1, derivative on measurement),
// except plant.static, which defaults to plant.coulomb (pure Coulomb friction).
// Later stages add keys (stddev, fit, metrics, …); readers ignore keys they do not know but reject an
// unknown "format", missing fields, wrong types and non-finite numbers with a DataError naming the
// file and the key (e.g. "model.json: plant.tau: must be a number > 0").
#pragma once

#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "motortune/pid.hpp"
#include "motortune/plant.hpp"

namespace motortune::io {

inline constexpr const char* kModelFormat = "motortune.model/1";
inline constexpr const char* kGainsFormat = "motortune.gains/1";

struct Units {
  std::string input = "V";     ///< of the input: V, A or Nm for a voltage, current or torque drive; absent = V
  std::string output = "rad";  ///< unit of the output column
  std::string time = "s";      ///< unit of time
};

struct ModelDocument {
  PlantModel plant;
  Units units;
  double noise_stddev = 0.0;     ///< measurement.noise_stddev [out]; 0 when absent
  double refresh_period = 0.0;   ///< measurement.refresh_period [s]; 0 when absent or null (not held)
  double log_sample_time = 0.0;  ///< identification.sample_time of the log [s]; 0 when absent
  /// "fit_window": {"start", "end"} [s], the span identify fitted (--window); ∓∞ for a side that is
  /// null or absent, and for a document without the key or with null (the whole log).
  double fit_window_start = -std::numeric_limits<double>::infinity();
  double fit_window_end = std::numeric_limits<double>::infinity();
  /// "given": plant keys the user fixed rather than identify fitted ("u_max", "delay", "offset");
  /// empty when absent (a file from before the key, or a hand-written model).
  std::vector<std::string> given;
  nlohmann::json document;  ///< the whole parsed file (extra keys for later stages)
};

struct GainsDocument {
  PidGains controller;
  nlohmann::json document;  ///< the whole parsed file
};

ModelDocument parse_model_json(std::string_view text, const std::string& source);
ModelDocument read_model_file(const std::string& path);
/// {"format", "plant", "units", "parameter_units" (K [out/(in·time)], …: not read back)}; callers add keys.
nlohmann::json model_to_json(const PlantModel& plant, const Units& units = {});

GainsDocument parse_gains_json(std::string_view text, const std::string& source);
GainsDocument read_gains_file(const std::string& path);
/// {"format", "controller"}; callers add their own keys before writing.
nlohmann::json gains_to_json(const PidGains& gains);

/// Parses JSON text; a syntax error is a DataError "SOURCE:LINE:COLUMN: invalid JSON: …" and a number
/// beyond the double range names the literal and its position. Shared by every JSON reader.
nlohmann::json parse_json_text(std::string_view text, const std::string& source);

/// Serializes a JSON value for files: 2-space indent, non-finite numbers as null, trailing newline.
std::string dump_json(const nlohmann::json& value);

/// dump_json for a document that is written to a file and read back: a NaN or ±∞ anywhere in `value`
/// is an Error "DESTINATION: /json/pointer: nan is not a finite number (nothing written)" instead of a
/// silent null. Writers spell a figure that does not exist (or "no limit") as null themselves.
std::string dump_json_checked(const nlohmann::json& value, const std::string& destination);

}  // namespace motortune::io
