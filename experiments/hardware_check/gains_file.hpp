// hardware_check — reader of motortune's gains.json, written from its documented format
// (include/motortune/io/json_files.hpp), with nlohmann/json; no motortune code.
//
//   {"format": "motortune.gains/1",
//    "controller": {"kp", "ki", "kd", "Ts"          required numbers
//                   "Tf"              default 0
//                   "u_max"           null or absent = no limit
//                   "anti_windup"     "none" | "clamping" (default) | "back-calculation"
//                   "setpoint_weight" default 1
//                   "derivative_on"   "measurement" (default) | "error"
//                   "tracking_time"   default 0 (= √(kd/ki), kp/ki when kd = 0)},
//    "spec": {"step", "max_overshoot", "max_settling_time", "max_steady_state_error", ...}  optional
//    ...}
#pragma once

#include <stdexcept>
#include <string>

#include "hardware_sim.hpp"

namespace hwcheck {

/// Bad input: the message names the file and the key ("gains.json: controller.kp: must be a number").
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct GainsFile {
  Gains gains;
  double step = 1.0;          ///< spec.step when recorded, else 1 rad
  bool step_recorded = false;
  // The spec the gains were tuned for, when recorded (NaN = not recorded or null).
  double spec_overshoot = std::numeric_limits<double>::quiet_NaN();
  double spec_settling = std::numeric_limits<double>::quiet_NaN();
  double spec_sse = std::numeric_limits<double>::quiet_NaN();
};

GainsFile parse_gains_text(const std::string& text, const std::string& source);
GainsFile read_gains_file(const std::string& path);

}  // namespace hwcheck
