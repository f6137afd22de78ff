// The field table of TuneSpec (tune_fields.hpp) and its domain checks, messages and help.
#include "motortune/tune_fields.hpp"

#include <cassert>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <string>

namespace motortune {
namespace {

using Bound = FieldDomain::Bound;

constexpr FieldDomain any() { return {}; }
constexpr FieldDomain at_least(double lo) { return {.lower = Bound::kInclusive, .lo = lo}; }
constexpr FieldDomain above(double lo) { return {.lower = Bound::kExclusive, .lo = lo}; }
constexpr FieldDomain interval(double lo, Bound lower, double hi, Bound upper) {
  return {.lower = lower, .lo = lo, .upper = upper, .hi = hi};
}
constexpr FieldDomain nonzero() { return {.nonzero = true}; }
constexpr FieldDomain whole(double lo, double hi) {
  return {.lower = Bound::kInclusive, .lo = lo, .upper = Bound::kInclusive, .hi = hi, .integer = true};
}
/// +∞ is a value: no limit.
constexpr FieldDomain limit(FieldDomain d) {
  d.infinity = true;
  return d;
}
/// NaN is a value: resolved against the plant (resolve_spec).
constexpr FieldDomain automatic(FieldDomain d) {
  d.automatic = true;
  return d;
}

constexpr NullMeans kNone = NullMeans::kInfinity;
constexpr Bound kIn = Bound::kInclusive;
constexpr Bound kEx = Bound::kExclusive;

// The rows: first the flags in the order of tune --help, then the fields without a flag.
const SpecField kFields[] = {
    {.key = "max_overshoot", .number = &TuneSpec::max_overshoot, .unit = "%", .domain = limit(at_least(0.0)),
     .null_means = kNone, .flag = "--max-overshoot", .help = "overshoot limit"},
    {.key = "max_rise_time", .number = &TuneSpec::max_rise_time, .unit = "s", .domain = limit(above(0.0)),
     .null_means = kNone, .flag = "--max-rise-time", .help = "10-90 % rise-time limit"},
    {.key = "max_settling_time", .number = &TuneSpec::max_settling_time, .unit = "s",
     .domain = automatic(limit(above(0.0))), .null_means = kNone, .flag = "--max-settling-time",
     .help = "2 % settling-time limit", .default_text = "5 tau + 10 delay of the model"},
    {.key = "max_steady_state_error", .number = &TuneSpec::max_steady_state_error, .unit = "out",
     .domain = automatic(limit(at_least(0.0))), .null_means = kNone, .flag = "--max-steady-state-error",
     .help = "steady-state error limit", .default_text = "1 % of the step"},
    {.key = "step", .number = &TuneSpec::step, .unit = "out", .domain = nonzero(), .flag = "--step",
     .help = "reference step amplitude"},
    {.key = "horizon", .number = &TuneSpec::horizon, .unit = "s", .domain = at_least(0.0), .note = "0 = automatic",
     .flag = "--horizon", .help = "simulated time of the step run", .default_text = "10 x settling limit"},
    {.key = "sample_time", .number = &TuneSpec::sample_time, .unit = "s", .domain = above(0.0),
     .flag = "--sample-time", .help = "controller sample time"},
    {.key = "u_max", .number = &TuneSpec::u_max, .unit = "in", .domain = automatic(limit(above(0.0))),
     .null_means = kNone, .flag = "--u-max", .help = "controller output limit", .default_text = "the model's u_max"},
    {.key = "max_disturbance_peak", .number = &TuneSpec::max_disturbance_peak, .unit = "out",
     .domain = limit(above(0.0)), .null_means = kNone, .flag = "--max-disturbance-peak",
     .help = "limit on |r - y| after the load step"},
    {.key = "max_recovery_time", .number = &TuneSpec::max_recovery_time, .unit = "s", .domain = limit(above(0.0)),
     .null_means = kNone, .flag = "--max-recovery-time", .help = "limit on the recovery into the 2 % band"},
    {.key = "min_phase_margin", .number = &TuneSpec::min_phase_margin, .unit = "deg",
     .domain = interval(0.0, kIn, 180.0, kEx), .null_means = NullMeans::kZero, .note = "0 = none",
     .flag = "--min-phase-margin", .help = "phase-margin floor of the sampled linear loop"},
    {.key = "max_sensitivity", .number = &TuneSpec::max_sensitivity, .unit = "-", .domain = limit(above(1.0)),
     .null_means = kNone, .flag = "--max-sensitivity", .help = "peak-sensitivity limit Ms"},
    {.key = "hunting_threshold", .number = &TuneSpec::hunting_threshold, .unit = "out", .domain = at_least(0.0),
     .note = "0 = automatic", .flag = "--hunting-threshold",
     .help = "smallest swing counted as hunting", .default_text = "1e-3 x |step|"},
    {.key = "weight_iae", .number = &TuneSpec::weight_iae, .unit = "1/s", .domain = at_least(0.0),
     .flag = "--weight-iae", .help = "objective weight of IAE/|step|"},
    {.key = "weight_itae", .number = &TuneSpec::weight_itae, .unit = "1/s^2", .domain = at_least(0.0),
     .flag = "--weight-itae", .help = "objective weight of ITAE/|step|"},
    {.key = "weight_effort", .number = &TuneSpec::weight_effort, .unit = "1/s", .domain = at_least(0.0),
     .flag = "--weight-effort", .help = "objective weight of sum(u^2) Ts / u_max^2"},
    {.key = "noise_stddev", .number = &TuneSpec::noise_stddev, .unit = "out", .domain = at_least(0.0),
     .flag = "--noise", .help = "sensor noise sigma the tuning simulates",
     .default_text = "the model's measurement.noise_stddev"},
    {.key = "counts_per_unit", .number = &TuneSpec::counts_per_unit, .unit = "counts/out",
     .domain = automatic(at_least(0.0)), .null_means = NullMeans::kAutomatic, .note = "0 = no quantization",
     .flag = "--counts-per-unit", .help = "sensor quantization", .default_text = "the model's"},
    {.key = "max_input_noise", .number = &TuneSpec::max_input_noise, .unit = "in",
     .domain = automatic(limit(above(0.0))), .null_means = kNone, .flag = "--max-input-noise",
     .help = "limit on the controller output's noise sigma at standstill", .default_text = "4 % of u_max"},
    {.key = "max_tracking_error", .number = &TuneSpec::max_tracking_error, .unit = "out",
     .domain = limit(above(0.0)), .null_means = kNone, .flag = "--max-tracking-error",
     .help = "with --reference: limit on max |r - y| while the profile moves"},
    {.key = "velocity_limit", .number = &TuneSpec::velocity_limit, .unit = "out/s", .domain = limit(above(0.0)),
     .null_means = kNone, .flag = "--velocity-limit", .help = "--structure cascade: velocity set-point limit"},
    {.key = "output_ramp", .number = &TuneSpec::output_ramp, .unit = "in/s", .domain = at_least(0.0),
     .note = "0 = none", .flag = "--output-ramp", .help = "--structure cascade / --loop velocity: output slew limit",
     .default_text = "none"},
    // No flag.
    {.key = "settling_band", .number = &TuneSpec::settling_band, .unit = "-",
     .domain = interval(0.0, kEx, 1.0, kEx)},
    {.key = "penalty_weight", .number = &TuneSpec::penalty_weight, .unit = "-", .domain = above(0.0)},
    {.key = "noise_realizations", .whole = &TuneSpec::noise_realizations, .unit = "-", .domain = whole(1.0, 64.0)},
    {.key = "measurement_refresh", .number = &TuneSpec::measurement_refresh, .unit = "s", .domain = at_least(0.0),
     .null_means = NullMeans::kZero, .note = "0 = a fresh value every sample"},
    {.key = "max_rail_fraction", .number = &TuneSpec::max_rail_fraction, .unit = "-",
     .domain = interval(0.0, kIn, 1.0, kIn)},
    // Under a structured key (json = false): "uncertainty", "tf", "disturbance"; the feedforward gains
    // have none.
    {.key = "gain_uncertainty", .number = &TuneSpec::gain_uncertainty, .unit = "-",
     .domain = interval(0.0, kIn, 0.9, kEx), .json = false},
    {.key = "tau_uncertainty", .number = &TuneSpec::tau_uncertainty, .unit = "-",
     .domain = interval(0.0, kIn, 0.9, kEx), .json = false},
    {.key = "extra_delay", .number = &TuneSpec::extra_delay, .unit = "s", .domain = automatic(at_least(0.0)),
     .null_means = NullMeans::kAutomatic, .note = "NaN = one Ts", .json = false},
    {.key = "actuator_lag", .number = &TuneSpec::actuator_lag, .unit = "s", .domain = automatic(at_least(0.0)),
     .null_means = NullMeans::kAutomatic, .note = "NaN = one Ts", .json = false},
    {.key = "Tf", .number = &TuneSpec::Tf, .unit = "s", .domain = at_least(0.0), .json = false},
    {.key = "disturbance_time", .number = &TuneSpec::disturbance_time, .unit = "s", .domain = limit(at_least(0.0)),
     .note = "inf = no disturbance run", .json = false},
    {.key = "disturbance_amplitude", .number = &TuneSpec::disturbance_amplitude, .unit = "in", .domain = any(),
     .json = false},
    {.key = "ff_static", .number = &TuneSpec::ff_static, .unit = "in", .domain = automatic(any()), .json = false},
    {.key = "ff_velocity", .number = &TuneSpec::ff_velocity, .unit = "in/(out/s)", .domain = automatic(any()),
     .json = false},
    {.key = "ff_acceleration", .number = &TuneSpec::ff_acceleration, .unit = "in/(out/s^2)",
     .domain = automatic(any()), .json = false},
    {.key = "ff_offset", .number = &TuneSpec::ff_offset, .unit = "in", .domain = automatic(any()), .json = false},
};

std::string null_text(NullMeans means) {
  switch (means) {
    case NullMeans::kInfinity: return "null = none";
    case NullMeans::kAutomatic: return "null = automatic";
    case NullMeans::kZero: return "null = 0";
    case NullMeans::kRejected: break;
  }
  return "";
}

}  // namespace

std::span<const SpecField> spec_fields() { return kFields; }

const SpecField* find_spec_field(std::string_view key) {
  for (const SpecField& f : kFields)
    if (key == f.key) return &f;
  return nullptr;
}

const SpecField* find_spec_field(double TuneSpec::*member) { return find_by_member(kFields, member); }

double get_field(const SpecField& field, const TuneSpec& spec) { return get_member(field, spec); }

void set_field(const SpecField& field, TuneSpec& spec, double value) { set_member(field, spec, value); }

std::string field_problem(const SpecField& field, double value, FieldSource source) {
  if (in_domain(field.domain, value)) return "";
  const bool json = source == FieldSource::kJson;
  std::string notes = field.note != nullptr ? field.note : "";
  if (json && field.null_means != NullMeans::kRejected)
    notes += (notes.empty() ? "" : "; ") + null_text(field.null_means);
  return "must be " + describe(field.domain, !json) + (notes.empty() ? "" : " (" + notes + ")");
}

std::string field_help(const SpecField& field) {
  return help_text(field.unit, field.domain, get_field(field, TuneSpec{}), field.default_text, field.note);
}

}  // namespace motortune
