// Shared by the gain exports (gain_export.cpp: the volt and unit-agnostic targets; gain_export_drives.cpp:
// ODrive, SimpleFOC and moteus, whose output may be a voltage, a current or a torque). Private to src/io.
#pragma once

#include <string>

#include "motortune/io/gain_export.hpp"

namespace motortune::io::detail {

inline constexpr double kPi = 3.14159265358979323846;

/// A floating-point literal a C or YAML reader takes ("%.9g", ".0" appended to an integer).
std::string format_number(double x);
/// A C++ float literal (SimpleFOC's fields are float).
std::string float_literal(double x);
/// Model output units per rotation of the context; an InvalidArgument naming the unit and `target` if
/// it is not rad, deg or a rotation.
double per_rotation(const ExportContext& context, const char* target);
/// An InvalidArgument when the model's input is a current or a torque: `target` drives volts (or duty,
/// or PWM counts, which are volts over the bus) and the gains cannot be converted without a volt
/// assumption.
void require_voltage_input(const ExportContext& context, const char* target, const char* what_it_drives);
/// "" for an input recognised as V, A or N*m; else a comment line saying the unit is taken as volts.
std::string unknown_input_note(const ExportContext& context, const char* comment);

/// What the target's controller does differently from the gains' own form.
struct TargetForm {
  const char* name;
  const char* comment;            // "//" or "#"
  DerivativeOn derivative_on;     // what the target differentiates
  bool filter;                    // it has a derivative / velocity filter
  bool setpoint_weight;           // it has a set-point weight
  const char* integral;           // its integral protection, in words
};
/// Comment lines: the derivative form, filter, set-point weight, integral and loop period the target
/// does not share with the tuned gains.
std::string form_notes(const PidGains& g, const TargetForm& t);
/// The feedforward's convention and values in the model's input and output units, as comment lines.
std::string feedforward_comment(const Feedforward& ff, const ExportContext& context, const char* comment);
/// A velocity set-point limit [model output units/s] that never binds before the output limit does
/// (the no-load speed K·u_max plus u_max/velocity_gain), all in the model's units.
double nonbinding_velocity_limit(const PidGains& g, const ExportContext& context, double velocity_gain);

std::string odrive(const PidGains& g, const ExportContext& context);
std::string simplefoc(const PidGains& g, const ExportContext& context, bool current_mode_requested);
std::string moteus(const PidGains& g, const ExportContext& context);

}  // namespace motortune::io::detail
