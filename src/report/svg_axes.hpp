// motortune report — the axis machinery behind render_svg (internal; not installed): nice-number
// ticks, tick labels and the linear and log axes of svg_plot.hpp's conventions.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace motortune::report::svg_detail {

/// Throws InvalidArgument(message) unless ok.
void require(bool ok, const std::string& message);
std::string to_chars_string(double v, std::chars_format format, int precision);
/// "-0.0" (a tiny negative rounded) reads as a sign error in a table or a tick label.
std::string drop_negative_zero(std::string s);

struct Interval {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

struct Axis {
  double lo = 0.0, hi = 1.0;             // in axis units (log10 x on a log axis)
  double data_lo = 0.0, data_hi = 1.0;   // the same range in data units
  bool log = false;
  std::vector<double> ticks;        // labelled, data units
  std::vector<std::string> labels;  // one per tick
  std::vector<double> minor;        // unlabelled gridlines, data units
  double to_axis(double v) const { return log ? std::log10(v) : v; }
};

/// An explicit axis limit must be finite (InvalidArgument naming it).
void limit(const std::optional<double>& v, const char* name);
/// Linear axis: fixed sides stay, automatic sides are tight (loose = false) or extended to a tick.
Axis linear_axis(Interval data, const std::optional<double>& fixed_lo, const std::optional<double>& fixed_hi,
                 bool loose, const char* name);
/// Log axis: automatic sides out to whole decades.
Axis log_axis(Interval data, const std::optional<double>& fixed_lo, const std::optional<double>& fixed_hi);

}  // namespace motortune::report::svg_detail
