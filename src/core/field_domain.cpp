// Domains of options fields (field_domain.hpp).
#include "motortune/field_domain.hpp"

#include <cmath>
#include <string>

#include "motortune/format.hpp"

namespace motortune {

using Bound = FieldDomain::Bound;

std::string bound_text(double x) { return format_number(x); }  // %g

std::string describe(const FieldDomain& d, bool finite) {
  std::string bounds;
  if (d.integer && d.lower == Bound::kInclusive && d.upper == Bound::kInclusive) {
    bounds = "a whole number in " + bound_text(d.lo) + ".." + bound_text(d.hi);
  } else if (d.integer) {
    if (d.lower != Bound::kNone) bounds = (d.lower == Bound::kInclusive ? ">= " : "> ") + bound_text(d.lo);
    if (d.upper != Bound::kNone) bounds = (d.upper == Bound::kInclusive ? "<= " : "< ") + bound_text(d.hi);
    bounds = "a whole number" + (bounds.empty() ? "" : " " + bounds);
  } else if (d.lower != Bound::kNone && d.upper != Bound::kNone) {
    bounds = std::string("in ") + (d.lower == Bound::kInclusive ? "[" : "(") + bound_text(d.lo) + ", " +
             bound_text(d.hi) + (d.upper == Bound::kInclusive ? "]" : ")");
  } else {
    if (d.lower != Bound::kNone) bounds = (d.lower == Bound::kInclusive ? ">= " : "> ") + bound_text(d.lo);
    if (d.upper != Bound::kNone) bounds = (d.upper == Bound::kInclusive ? "<= " : "< ") + bound_text(d.hi);
    if (d.nonzero) bounds += bounds.empty() ? "non-zero" : " and non-zero";
  }
  // An interval or a whole number is finite by its bounds; a limit may be +inf.
  const bool say_finite = finite && !d.infinity && !d.integer &&
                          !(d.lower != Bound::kNone && d.upper != Bound::kNone);
  if (!say_finite) return bounds;
  return bounds.empty() ? "finite" : "finite and " + bounds;
}

bool in_domain(const FieldDomain& d, double x) {
  if (std::isnan(x)) return d.automatic;
  if (std::isinf(x)) return d.infinity && x > 0.0 && d.upper == Bound::kNone;
  if (d.nonzero && x == 0.0) return false;
  if (d.lower == Bound::kInclusive && !(x >= d.lo)) return false;
  if (d.lower == Bound::kExclusive && !(x > d.lo)) return false;
  if (d.upper == Bound::kInclusive && !(x <= d.hi)) return false;
  if (d.upper == Bound::kExclusive && !(x < d.hi)) return false;
  if (d.integer && x != std::floor(x)) return false;
  return true;
}

std::string domain_problem(const FieldDomain& domain, double value, const char* note, bool finite) {
  if (in_domain(domain, value)) return "";
  return "must be " + describe(domain, finite) + (note != nullptr ? std::string(" (") + note + ")" : "");
}

}  // namespace motortune
