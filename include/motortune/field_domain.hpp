// motortune — the domain of an options field (what values it takes) and its words, shared by the field
// tables of the options structs (tune_fields.hpp: TuneSpec; identify_fields.hpp: IdentifyOptions).
#pragma once

#include <string>

namespace motortune {

/// The values a field takes. NaN and +∞ are values only where allowed; a finite value must lie
/// within the bounds (and be whole, non-zero where asked).
struct FieldDomain {
  enum class Bound { kNone, kInclusive, kExclusive };
  Bound lower = Bound::kNone;
  double lo = 0.0;           ///< lower bound [the field's unit]
  Bound upper = Bound::kNone;
  double hi = 0.0;           ///< upper bound [the field's unit]
  bool nonzero = false;      ///< 0 is outside the domain
  bool infinity = false;     ///< +∞ is a value (a limit: none)
  bool automatic = false;    ///< NaN is a value (automatic: resolved against the plant)
  bool integer = false;      ///< a whole number (an int member)
};

/// The domain in words: "finite and > 0", ">= 0", "in (0, 1)", "a whole number in 1..64"; without
/// `finite` the word "finite" is left out (a JSON number is finite).
std::string describe(const FieldDomain& domain, bool finite = true);
/// Whether `value` lies in the domain.
bool in_domain(const FieldDomain& domain, double value);
/// %g of a bound; "inf" / "-inf".
std::string bound_text(double x);
/// "" when `value` is in the domain, otherwise "must be DOMAIN (NOTE)" (`note` may be null).
std::string domain_problem(const FieldDomain& domain, double value, const char* note, bool finite = true);

}  // namespace motortune
