// motortune — the field table of TuneSpec: one row per scalar field (JSON key, member, unit, domain,
// command-line flag, help), the one list that spec.json's reader and writer (io/tune_json.hpp), the
// tune/autotune flags (src/cli/tune_options.cpp) and validate_spec (tune.hpp) are driven by, as
// Drake's Serialize drives both the reading and the writing of a struct.
//
// A row's domain is checked the same way everywhere; only the message's prefix differs:
//   spec.json  "spec.json: max_overshoot: must be >= 0 (null = none)"   (DataError, exit 1)
//   a flag     "--max-overshoot: max_overshoot must be >= 0"              (InvalidArgument, exit 2)
//   the API    "max_overshoot must be >= 0"                              (validate_spec, InvalidArgument)
// The structured fields are not rows (kHandWrittenSpecFields lists them, with the reason): they are
// read, written and checked by hand next to the rows.
//
// Vocabulary only (TuneSpec of tune_spec.hpp, no tuning code): io, tune, report and cli may use it.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

#include "motortune/field_domain.hpp"
#include "motortune/tune_spec.hpp"

namespace motortune {

/// What JSON null reads as in spec.json (the writer writes a non-finite value as null).
enum class NullMeans { kRejected, kInfinity, kAutomatic, kZero };

/// One scalar field of TuneSpec.
struct SpecField {
  const char* key;                      ///< spec.json key and the name in messages ("max_overshoot")
  double TuneSpec::*number = nullptr;   ///< the member (double fields)
  int TuneSpec::*whole = nullptr;       ///< the member (int fields: integer domain)
  const char* unit;                     ///< "%", "s", "deg", "-", "out" (output unit), "in" (input unit), …
  FieldDomain domain;
  NullMeans null_means = NullMeans::kRejected;
  const char* note = nullptr;           ///< what a special value means, in messages: "0 = automatic"
  const char* flag = nullptr;           ///< tune's flag ("--max-overshoot"), null = none
  const char* help = nullptr;           ///< the flag's help, without unit, domain and default
  const char* default_text = nullptr;   ///< the default in words; null = TuneSpec{}'s value ("none" for ∞)
  bool json = true;                     ///< read from spec.json and written to gains.json "spec"
};

/// The rows, in the order of the flags' help. Every scalar TuneSpec field is here exactly once, or in
/// kHandWrittenSpecFields.
std::span<const SpecField> spec_fields();
/// The row of a spec.json key (after '-' → '_'), or null.
const SpecField* find_spec_field(std::string_view key);
/// The row of a member, or null.
const SpecField* find_spec_field(double TuneSpec::*member);

/// The field's value in `spec` (an int member as a double).
double get_field(const SpecField& field, const TuneSpec& spec);
/// Sets the field (an int member from a whole number already checked against the domain).
void set_field(const SpecField& field, TuneSpec& spec, double value);

/// Where a value comes from: the API or a flag (validate_spec, the CLI), or spec.json (a finite number,
/// and null is one of the ways to write a value).
enum class FieldSource { kValue, kJson };
/// "" when `value` is in the field's domain, otherwise "must be DOMAIN (NOTE)"; from spec.json the
/// parenthesis also says what null means ("must be > 0 (null = none)").
std::string field_problem(const SpecField& field, double value, FieldSource source = FieldSource::kValue);
/// "[UNIT], DOMAIN (default …; NOTE)" with the unit in words ("output units" for "out").
std::string field_help(const SpecField& field);

/// The TuneSpec members that are not rows, and why (the table test counts rows + these = TuneSpec).
struct HandWrittenField {
  const char* name;    ///< member name(s)
  const char* reason;  ///< why a row does not fit
};
/// Rows with json = false are read and written under a structured key (Tf under "tf", the uncertainty's
/// under "uncertainty", the disturbance's under "disturbance") or not at all (the feedforward gains:
/// gains.json's "tracking" records them); their domain is still checked from the row.
inline constexpr HandWrittenField kHandWrittenSpecFields[] = {
    {"tune_filter", "shares the key \"tf\" with Tf: a number (fixed, tune_filter off) or \"auto\""},
    {"noise_seed", "a 64-bit seed, not a double; no key or flag (tests and the API set it)"},
    {"unmodelled", "the key \"uncertainty\": an object {K, tau, delay, lag}, a string K=20%,… or null (= off)"},
    {"anti_windup", "an enum by name (\"anti_windup\", --anti-windup)"},
    {"derivative_on", "an enum set by --target presets, no key"},
    {"structure", "an enum (--structure pid | cascade)"},
    {"loop", "an enum (--loop position | velocity)"},
    {"cascade_integral", "an enum set by --target presets, no key"},
    {"reference", "a motion profile (--reference kind:distance=…)"},
    {"feedforward", "on | off (--feedforward)"},
};

}  // namespace motortune
