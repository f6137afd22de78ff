// motortune — the domain of an options field (what values it takes) and its words, shared by the field
// tables of the options structs (tune_fields.hpp: TuneSpec; identify_fields.hpp: IdentifyOptions).
#pragma once

#include <cassert>
#include <string>
#include <iterator>
#include <type_traits>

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
/// The unit in words: "output units", "input units", or the unit itself.
std::string unit_words(const char* unit);
/// A flag's help: "[UNIT], DOMAIN (default DEFAULT; NOTE)"; the default is `default_text` when given,
/// else "none" for +∞, else the value.
std::string help_text(const char* unit, const FieldDomain& domain, double default_value, const char* default_text,
                      const char* note);

/// Member access shared by the field tables. A row names its member through exactly one of
/// `number` (a `double Options::*`) and `whole` (an `int Options::*`); the value travels as a double.
template <class Row, class Options>
double get_member(const Row& row, const Options& options) {
  assert((row.number != nullptr) != (row.whole != nullptr));
  return row.number != nullptr ? options.*row.number : static_cast<double>(options.*row.whole);
}
/// Sets the member (an int member from a whole number already checked against the domain).
template <class Row, class Options>
void set_member(const Row& row, Options& options, double value) {
  assert((row.number != nullptr) != (row.whole != nullptr));
  if (row.number != nullptr)
    options.*row.number = value;
  else
    options.*row.whole = static_cast<int>(value);
}
/// The row of `rows` whose member is `member` (a double or an int member), or null.
template <class Rows, class Member>
auto find_by_member(const Rows& rows, Member member) -> decltype(&*std::begin(rows)) {
  for (const auto& row : rows) {
    if constexpr (std::is_same_v<Member, decltype(row.number)>) {
      if (row.number != nullptr && row.number == member) return &row;
    } else {
      if (row.whole != nullptr && row.whole == member) return &row;
    }
  }
  return nullptr;
}

}  // namespace motortune
