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

std::string unit_words(const char* unit) {
  const std::string u = unit;
  if (u == "counts/out") return "counts per output unit";
  std::string out;
  std::size_t i = 0;
  while (i < u.size()) {
    const auto word = [&](const char* w) {
      const std::size_t n = std::char_traits<char>::length(w);
      const bool starts = u.compare(i, n, w) == 0;
      const bool ends = i + n == u.size() || !std::isalpha(static_cast<unsigned char>(u[i + n]));
      const bool begins = i == 0 || !std::isalpha(static_cast<unsigned char>(u[i - 1]));
      return starts && ends && begins ? n : std::size_t{0};
    };
    if (const std::size_t n = word("out"); n > 0) {
      out += "output units";
      i += n;
    } else if (const std::size_t m = word("in"); m > 0) {
      out += "input units";
      i += m;
    } else {
      out += u[i++];
    }
  }
  return out;
}

std::string help_text(const char* unit, const FieldDomain& domain, double default_value, const char* default_text,
                      const char* note) {
  const std::string default_words = default_text != nullptr ? default_text
                                    : std::isinf(default_value) ? "none"
                                                                : bound_text(default_value);
  std::string text = "[";
  text.append(unit_words(unit)).append("]");
  if (const std::string words = describe(domain); !words.empty()) text.append(", ").append(words);
  text.append(" (default ").append(default_words);
  if (note != nullptr) text.append("; ").append(note);
  text.append(")");
  return text;
}

}  // namespace motortune
