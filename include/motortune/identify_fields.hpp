// motortune — the field table of IdentifyOptions: one row per scalar option (name, member, unit,
// domain, command-line flag, help), which the identify/autotune flags (src/cli/identify_options.cpp:
// their help and the check of a flag's value, naming the flag) and validate_options (src/identify)
// are driven by. (model.json's "identification" records what the fit found — the delay, ε — not
// these options; fit_window and given record --window and the fixed parameters.)
//
// Not rows (read, written and checked by hand): friction and output_kind (enums by name), fit_offset
// (a switch: --no-offset), window_start/window_end (one flag --window START,END; start < end).
#pragma once

#include <span>

#include "motortune/field_domain.hpp"
#include "motortune/identify_types.hpp"

namespace motortune {

/// One scalar option of IdentifyOptions.
struct IdentifyField {
  const char* key;                             ///< name in messages ("max_delay_samples")
  double IdentifyOptions::*number = nullptr;   ///< the member (double options)
  int IdentifyOptions::*whole = nullptr;       ///< the member (int options: integer domain)
  const char* unit;                            ///< "s", "samples", "out", "in", "out/s", "-"
  FieldDomain domain;
  const char* note = nullptr;                  ///< what a special value means: "0 = automatic"
  const char* flag = nullptr;                  ///< identify's flag ("--max-delay"), null = none
  const char* help = nullptr;                  ///< the flag's help, without unit, domain and default
  const char* default_text = nullptr;          ///< the default in words; null = IdentifyOptions{}'s value
};

/// The rows, in the order of the flags' help.
std::span<const IdentifyField> identify_fields();
/// The row of a member, or null.
const IdentifyField* find_identify_field(double IdentifyOptions::*member);
const IdentifyField* find_identify_field(int IdentifyOptions::*member);

double get_field(const IdentifyField& field, const IdentifyOptions& options);
void set_field(const IdentifyField& field, IdentifyOptions& options, double value);
/// "" when `value` is in the row's domain, otherwise "must be DOMAIN (NOTE)".
std::string field_problem(const IdentifyField& field, double value);
/// "[UNIT], DOMAIN (default …; NOTE)".
std::string field_help(const IdentifyField& field);

/// Members that are not rows (the table test counts rows + these = IdentifyOptions' members).
inline constexpr const char* kHandWrittenIdentifyFields[] = {"friction", "output_kind", "fit_offset",
                                                             "window_start", "window_end"};

}  // namespace motortune
