// motortune I/O — the legacy WPILib SysId JSON (the data file the SysId tool of 2020–2023 saved from
// its logger; the shared FRC dataset frc-sysidopt-simple ships one).
//
//   {"sysid": true, "test": "Simple" | "Arm" | "Elevator" | "Drivetrain" | …, "units": "Radians",
//    "unitsPerRotation": 6.283…,
//    "slow-forward":  [[t, V, position, velocity], …],   quasistatic ramp, forward
//    "slow-backward": [...], "fast-forward": [...], "fast-backward": [...]}   ramp back, steps
// Rows are [timestamp s, voltage V, position units, velocity units/s] for the one-motor mechanisms
// (Simple, Arm, Elevator); a Drivetrain file has 9 columns [t, V_left, V_right, x_left, x_right,
// v_left, v_right, angle, rate] and is read for one side (`side`). Each test becomes one run (an
// experiment: its own time window and initial state), in the order above; absent tests are skipped,
// other keys ignored. Positions are cumulative over the tests in such files (not reset per test).
// Errors: DataError "FILE: …" naming the JSON pointer ("/fast-forward/12/2: …") for a row of the wrong
// length, a value that is not a finite number, time that does not increase; "FILE:LINE:COL: invalid
// JSON" from the shared JSON parser; a file at most kMaxLogBytes.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace motortune::io {

struct SysIdRun {
  std::string test;               ///< "slow-forward", "slow-backward", "fast-forward", "fast-backward"
  std::vector<double> time;       ///< [s]
  std::vector<double> voltage;    ///< [V]
  std::vector<double> position;   ///< [units]
  std::vector<double> velocity;   ///< [units/s]
  std::vector<std::size_t> row;   ///< 0-based index of each sample in the test's array (for messages)
};

struct SysIdData {
  std::string source;                 ///< file name used in messages
  std::string mechanism;              ///< "test": Simple, Arm, Elevator, Drivetrain, …
  std::string units;                  ///< "units": Radians, Rotations, Meters, …
  double units_per_rotation = 0.0;    ///< "unitsPerRotation" [units/rev]; 0 when absent
  std::vector<SysIdRun> runs;         ///< the tests present, in the order slow-fwd, slow-bwd, fast-fwd, fast-bwd
};

/// `side`: "left" or "right" — which side of a Drivetrain file to read (ignored for other mechanisms).
SysIdData parse_sysid_json(std::string_view text, const std::string& source, const std::string& side = "left");
SysIdData read_sysid_json(const std::string& path, const std::string& side = "left");

/// True when `text` looks like a SysId JSON: a '{' first (after blanks) and the key "sysid" within the
/// first 4 KiB or a test key — cheap, for telling it from a CSV.
bool looks_like_sysid_json(std::string_view text);

}  // namespace motortune::io
