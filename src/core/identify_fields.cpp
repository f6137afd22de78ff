// The field table of IdentifyOptions (identify_fields.hpp).
#include "motortune/identify_fields.hpp"

#include <cassert>
#include <cmath>
#include <string>


namespace motortune {
namespace {

using Bound = FieldDomain::Bound;

constexpr FieldDomain at_least(double lo) { return {.lower = Bound::kInclusive, .lo = lo}; }
constexpr FieldDomain above(double lo) { return {.lower = Bound::kExclusive, .lo = lo}; }
constexpr FieldDomain whole(double lo, double hi) {
  return {.lower = Bound::kInclusive, .lo = lo, .upper = Bound::kInclusive, .hi = hi, .integer = true};
}
// The delay search's and a fixed delay's range [samples]: 10000 median row intervals.
constexpr double kMaxDelaySamples = 10000.0;

const IdentifyField kFields[] = {
    {.key = "max_delay_samples", .whole = &IdentifyOptions::max_delay_samples, .unit = "samples",
     .domain = whole(0.0, kMaxDelaySamples), .flag = "--max-delay", .help = "largest input delay searched"},
    {.key = "delay_samples", .whole = &IdentifyOptions::delay_samples, .unit = "samples",
     .domain = whole(-1.0, kMaxDelaySamples), .note = "-1 = search", .flag = "--delay",
     .help = "fixed input delay instead of the search"},
    {.key = "horizon", .number = &IdentifyOptions::horizon, .unit = "s", .domain = at_least(0.0),
     .note = "0 = automatic", .flag = "--horizon", .help = "multiple-shooting segment length",
     .default_text = "≈ 5 tau"},
    {.key = "huber_scale", .number = &IdentifyOptions::huber_scale, .unit = "out", .domain = at_least(0.0),
     .note = "0 = least squares", .flag = "--huber", .help = "robust (Huber) loss scale"},
    {.key = "u_max", .number = &IdentifyOptions::u_max, .unit = "in",
     .domain = {.lower = Bound::kExclusive, .lo = 0.0, .infinity = true}, .flag = "--u-max",
     .help = "input saturation to record in the model"},
    // No flag.
    {.key = "max_iterations", .whole = &IdentifyOptions::max_iterations, .unit = "-",
     .domain = {.lower = Bound::kInclusive, .lo = 1.0, .integer = true}},
    {.key = "epsilon", .number = &IdentifyOptions::epsilon, .unit = "out/s", .domain = at_least(0.0),
     .note = "0 = automatic"},
};

}  // namespace

std::span<const IdentifyField> identify_fields() { return kFields; }

const IdentifyField* find_identify_field(double IdentifyOptions::*member) {
  return find_by_member(kFields, member);
}

const IdentifyField* find_identify_field(int IdentifyOptions::*member) {
  return find_by_member(kFields, member);
}

double get_field(const IdentifyField& field, const IdentifyOptions& options) {
  return get_member(field, options);
}

void set_field(const IdentifyField& field, IdentifyOptions& options, double value) {
  set_member(field, options, value);
}

std::string field_problem(const IdentifyField& field, double value) {
  return domain_problem(field.domain, value, field.note);
}

std::string field_help(const IdentifyField& field) {
  return help_text(field.unit, field.domain, get_field(field, IdentifyOptions{}), field.default_text,
                   field.note);
}

}  // namespace motortune
