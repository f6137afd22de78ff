#include "motortune/io/gain_export.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "motortune/io/json_files.hpp"

namespace motortune::io {
namespace {

std::string format_number(double x) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.9g", x);
  std::string s = buffer;
  // A C or YAML reader must see a floating-point literal.
  if (s.find_first_of(".eE") == std::string::npos && s.find("inf") == std::string::npos &&
      s.find("nan") == std::string::npos)
    s += ".0";
  return s;
}

}  // namespace

bool parse_export_format(const std::string& name, ExportFormat& format) {
  if (name == "c-header") format = ExportFormat::kCHeader;
  else if (name == "ros2-yaml") format = ExportFormat::kRos2Yaml;
  else if (name == "json") format = ExportFormat::kJson;
  else return false;
  return true;
}

std::string export_gains(const PidGains& g, ExportFormat format) {
  std::ostringstream out;
  switch (format) {
    case ExportFormat::kJson:
      return dump_json(gains_to_json(g));
    case ExportFormat::kCHeader: {
      out << "// PID gains tuned by motortune. Parallel form, evaluated once per sample Ts:\n"
             "//   u = clamp(kp*(b*r - y) + I + D, -U_MAX, U_MAX),  I += ki*Ts*e,\n"
             "//   D = Tf/(Tf+Ts)*D + kd/(Tf+Ts)*(s - s_prev),  s = "
          << (g.derivative_on == DerivativeOn::kMeasurement ? "-y (derivative on measurement)" : "e (derivative on error)")
          << "\n//   anti-windup: " << to_string(g.anti_windup) << "\n"
          << "// Continuous gains in seconds; KI_TS = ki*Ts, D_POLE = Tf/(Tf+Ts), D_GAIN = kd/(Tf+Ts) are the\n"
             "// per-sample constants of the recurrences above.\n"
             "#ifndef MOTORTUNE_GAINS_H\n#define MOTORTUNE_GAINS_H\n\n"
          << "#define MOTORTUNE_KP " << format_number(g.kp) << "\n"
          << "#define MOTORTUNE_KI " << format_number(g.ki) << "\n"
          << "#define MOTORTUNE_KD " << format_number(g.kd) << "\n"
          << "#define MOTORTUNE_TF " << format_number(g.Tf) << "\n"
          << "#define MOTORTUNE_TS " << format_number(g.Ts) << "\n"
          << "#define MOTORTUNE_KI_TS " << format_number(g.ki * g.Ts) << "\n"
          << "#define MOTORTUNE_D_POLE " << format_number(g.Tf / (g.Tf + g.Ts)) << "\n"
          << "#define MOTORTUNE_D_GAIN " << format_number(g.kd / (g.Tf + g.Ts)) << "\n"
          << "#define MOTORTUNE_SETPOINT_WEIGHT " << format_number(g.setpoint_weight) << "\n";
      if (std::isfinite(g.u_max)) out << "#define MOTORTUNE_U_MAX " << format_number(g.u_max) << "\n";
      else out << "/* no output limit: MOTORTUNE_U_MAX undefined */\n";
      out << "#define MOTORTUNE_ANTI_WINDUP_" << (g.anti_windup == AntiWindup::kNone ? "NONE"
                                                  : g.anti_windup == AntiWindup::kClamping ? "CLAMPING"
                                                                                          : "BACK_CALCULATION")
          << " 1\n";
      if (g.tracking_time > 0.0) out << "#define MOTORTUNE_TRACKING_TIME " << format_number(g.tracking_time) << "\n";
      out << "#define MOTORTUNE_DERIVATIVE_ON_"
          << (g.derivative_on == DerivativeOn::kMeasurement ? "MEASUREMENT" : "ERROR") << " 1\n\n"
          << "#endif  // MOTORTUNE_GAINS_H\n";
      return out.str();
    }
    case ExportFormat::kRos2Yaml: {
      // control_toolbox 6.x: parallel form in seconds, i_term += i*e*dt, D = d*Δe/dt without a filter,
      // back-calculation default Tt = sqrt(d/i) as motortune's.
      const char* strategy = g.anti_windup == AntiWindup::kNone       ? "none"
                             : g.anti_windup == AntiWindup::kClamping ? "conditional_integration"
                                                                      : "back_calculation";
      out << "# PID gains tuned by motortune, as ros2_control (control_toolbox 6.x) PID parameters.\n"
             "# Put the block under your controller's gains.<joint> namespace.\n";
      if (g.Tf > 0.0)
        out << "# note: control_toolbox has no derivative filter; motortune tuned with Tf = " << format_number(g.Tf)
            << " s.\n";
      if (g.derivative_on == DerivativeOn::kMeasurement && g.kd != 0.0)
        out << "# note: control_toolbox differentiates the error; motortune tuned derivative on measurement\n"
               "#       (same loop, but a reference step gives a derivative kick).\n";
      if (g.setpoint_weight != 1.0)
        out << "# note: control_toolbox has no set-point weight; motortune tuned b = " << format_number(g.setpoint_weight)
            << ".\n";
      out << "# sample time the gains were tuned for: " << format_number(g.Ts) << " s\n"
          << "pid:\n"
          << "  p: " << format_number(g.kp) << "\n"
          << "  i: " << format_number(g.ki) << "\n"
          << "  d: " << format_number(g.kd) << "\n";
      if (std::isfinite(g.u_max)) {
        out << "  u_clamp_max: " << format_number(g.u_max) << "\n"
            << "  u_clamp_min: " << format_number(-g.u_max) << "\n"
            << "  i_clamp_max: " << format_number(g.u_max) << "\n"
            << "  i_clamp_min: " << format_number(-g.u_max) << "\n";
      }
      out << "  antiwindup_strategy: " << strategy << "\n";
      if (g.anti_windup == AntiWindup::kBackCalculation) {
        double tt = g.tracking_time;
        if (!(tt > 0.0) && g.ki > 0.0) tt = g.kd > 0.0 ? std::sqrt(g.kd / g.ki) : g.kp / g.ki;
        out << "  tracking_time_constant: " << format_number(tt) << "\n";
      }
      return out.str();
    }
  }
  return out.str();
}

}  // namespace motortune::io
