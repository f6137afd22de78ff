// motortune I/O — the tuned controller in the form and units of the firmware that will run it.
//
// Exports: a C header for firmware, a ros2_control (control_toolbox 6.x) YAML parameter block, or the
// controller JSON alone.
#pragma once

#include <string>

#include "motortune/pid.hpp"

namespace motortune::io {

enum class ExportFormat { kCHeader, kRos2Yaml, kJson };
/// "c-header", "ros2-yaml", "json"; false for another name.
bool parse_export_format(const std::string& name, ExportFormat& format);
/// The controller in the target's form. ros2-yaml maps anti-windup to control_toolbox's strategies
/// (clamping → conditional_integration, back-calculation → back_calculation) and says in comments what
/// the target cannot represent (derivative filter, derivative on measurement, set-point weight).
std::string export_gains(const PidGains& gains, ExportFormat format);

}  // namespace motortune::io
