#include "motortune/format.hpp"

#include <cassert>
#include <cmath>
#include <cstdio>

namespace motortune {
namespace {

constexpr int kMaxDigits = 17;  // beyond 17 digits a double has nothing more to say

// The caller's text for a non-finite x, or null when printf's is kept (or x is finite).
const char* non_finite_text(double x, const NonFiniteText& text) {
  if (std::isnan(x)) return text.nan;
  if (std::isinf(x)) return x > 0 ? text.positive_infinity : text.negative_infinity;
  return nullptr;
}

std::string print(const char* pattern, int digits, double x) {
  assert(digits >= 0 && digits <= kMaxDigits);
  // "%.17f" of 1e308 is 309 digits and 17 decimals: the buffer is sized from the first call.
  char buffer[48];
  const int length = std::snprintf(buffer, sizeof buffer, pattern, digits, x);
  if (length >= 0 && static_cast<std::size_t>(length) < sizeof buffer) return buffer;
  std::string text(static_cast<std::size_t>(length) + 1, '\0');
  std::snprintf(text.data(), text.size(), pattern, digits, x);
  text.resize(static_cast<std::size_t>(length));
  return text;
}

}  // namespace

std::string format_number(double x, int significant, const NonFiniteText& non_finite) {
  assert(significant >= 1);
  if (const char* text = non_finite_text(x, non_finite)) return text;
  return print("%.*g", significant, x);
}

std::string format_fixed(double x, int decimals, const NonFiniteText& non_finite) {
  if (const char* text = non_finite_text(x, non_finite)) return text;
  return print("%.*f", decimals, x);
}

}  // namespace motortune
