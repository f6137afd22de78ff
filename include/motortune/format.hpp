// motortune — the one number formatter of messages, reports and exports.
//
// Contract: format_number is printf's "%.*g" and format_fixed printf's "%.*f", byte for byte, in the C
// locale's notation (a '.' decimal point; the library never sets a locale). So -0 prints "-0" (and
// "-0.0…" fixed), +inf "inf", -inf "-inf", and a NaN "nan", or "-nan" when its sign bit is set (as glibc
// prints the NaN that 0/0 gives on x86). A caller that shows missing values differently passes a
// NonFiniteText. Thread-safe (no shared state); never throws but std::bad_alloc.
#pragma once

#include <string>

namespace motortune {

/// What a formatted number reads when it is not finite. A null pointer keeps printf's text.
struct NonFiniteText {
  const char* nan = nullptr;                ///< e.g. "n/a", "-", "—"; null: "nan" / "-nan"
  const char* positive_infinity = nullptr;  ///< e.g. "∞"; null: "inf"
  const char* negative_infinity = nullptr;  ///< e.g. "−∞"; null: "-inf"
};

/// `x` with `significant` significant digits (1 … 17; 17 round-trips every double), "%.*g".
std::string format_number(double x, int significant = 6, const NonFiniteText& non_finite = {});

/// `x` with `decimals` digits after the point (0 … 17), "%.*f".
std::string format_fixed(double x, int decimals, const NonFiniteText& non_finite = {});

}  // namespace motortune
