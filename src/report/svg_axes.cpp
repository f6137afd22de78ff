// motortune report — ticks, tick labels and axes (svg_axes.hpp; the conventions: svg_plot.hpp).
#include "svg_axes.hpp"

#include <array>
#include <cstdlib>
#include <string>
#include <vector>

#include "motortune/error.hpp"
#include "motortune/report/svg_plot.hpp"

namespace motortune::report {
namespace svg_detail {
namespace {

constexpr int kMinTicks = 4;
constexpr int kMaxTicks = 8;
constexpr int kMaxLogLabels = 10;        // decade labels are short ("0.01", "1000"): 10 still fit
constexpr int kMaxMinorGridDecades = 6;  // beyond this the 2…9 gridlines turn into a grey wash
// A tick exactly on the range edge must not be lost to rounding of lo/step.
constexpr double kTickSlack = 1e-9;  // [steps]
constexpr double kMinRange = 1e-250;  // smallest axis range ticked (steps stay normal doubles)
constexpr double kZeroRangeWidening = 0.1;  // ±10 % of |v| for a constant series

}  // namespace

void require(bool ok, const std::string& message) {
  if (!ok) throw InvalidArgument(message);
}

double exact_pow10(int k) {
  // Products of 10 are exact up to 1e22, so i·m/10^k rounds once, like the decimal literal would.
  double p = 1.0;
  for (int i = 0; i < std::abs(k); ++i) p *= 10.0;
  return k >= 0 ? p : 1.0 / p;
}

struct Step {
  int mantissa = 1;  // 1, 2 or 5
  int exponent = 0;  // step = mantissa · 10^exponent
  double value() const { return exponent >= 0 ? mantissa * exact_pow10(exponent)
                                              : mantissa / exact_pow10(-exponent); }
  double tick(long long i) const {
    const double units = static_cast<double>(i) * mantissa;
    return exponent >= 0 ? units * exact_pow10(exponent) : units / exact_pow10(-exponent);
  }
};

struct TickRange {
  long long first = 0, last = -1;  // tick indices i (tick = i · step)
};

TickRange tick_range(double lo, double hi, Step step, bool loose_lo, bool loose_hi) {
  const double s = step.value();
  TickRange r;
  r.first = static_cast<long long>(loose_lo ? std::floor(lo / s + kTickSlack) : std::ceil(lo / s - kTickSlack));
  r.last = static_cast<long long>(loose_hi ? std::ceil(hi / s - kTickSlack) : std::floor(hi / s + kTickSlack));
  return r;
}

// The nice step for [lo, hi] (lo < hi); a loose side is extended to the next tick.
Step choose_step(double lo, double hi, int target, bool loose_lo, bool loose_hi) {
  const int k0 = static_cast<int>(std::floor(std::log10((hi - lo) / target)));
  Step best;
  double best_score = std::numeric_limits<double>::infinity();
  for (int k = k0 - 1; k <= k0 + 2; ++k) {
    for (int m : {1, 2, 5}) {  // increasing step: "<=" prefers fewer ticks on a tie
      const Step step{m, k};
      const TickRange r = tick_range(lo, hi, step, loose_lo, loose_hi);
      const double count = static_cast<double>(r.last - r.first + 1);
      const bool acceptable = count >= kMinTicks && count <= kMaxTicks;
      // No 1-2-5 step may land in 4…8 (the count can jump from 3 to 9 or 10): then the least dense
      // axis above 8 wins, since 3 ticks are too few to read a value off (crowded x labels are
      // thinned at rendering instead).
      const double outside = count < kMinTicks ? 1000.0 : count - kMaxTicks;
      const double score = acceptable ? std::abs(count - target) : 1000.0 + outside;
      if (score <= best_score) {
        best_score = score;
        best = step;
      }
    }
  }
  return best;
}

std::vector<double> ticks_of(TickRange r, Step step) {
  std::vector<double> ticks;
  for (long long i = r.first; i <= r.last; ++i) ticks.push_back(step.tick(i));
  return ticks;
}

int decimals_for(double step) {
  for (int d = 0; d < 15; ++d) {
    const double scaled = step * exact_pow10(d);
    if (std::abs(scaled - std::round(scaled)) <= 1e-6 * scaled) return d;
  }
  return 15;
}

std::string to_chars_string(double v, std::chars_format format, int precision) {
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), v, format, precision);
  return std::string(buffer.data(), result.ptr);
}

// "1.50e-05" → "1.50e-5", "2e+06" → "2e6".
std::string compact_exponent(const std::string& s) {
  const std::size_t e = s.find('e');
  if (e == std::string::npos) return s;
  std::string out = s.substr(0, e + 1);
  std::size_t i = e + 1;
  if (s[i] == '-') out += '-';
  if (s[i] == '-' || s[i] == '+') ++i;
  while (i + 1 < s.size() && s[i] == '0') ++i;
  return out + s.substr(i);
}

// "-0.0" (a tiny negative rounded) reads as a sign error in a table or a tick label.
std::string drop_negative_zero(std::string s) {
  if (!s.empty() && s[0] == '-' && s.find_first_not_of("0.", 1) == std::string::npos) s.erase(0, 1);
  return s;
}

// Scientific form where fixed would need more than ~6 digits before or after the point. `magnitude`
// is the largest |value| printed with the same step (one axis shares one notation).
bool use_scientific(double step, double magnitude) {
  return step >= 1e6 || magnitude >= 1e6 || (step < 1e-4 && magnitude < 1e-2);
}

std::string format_value(double v, double step, bool scientific) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (!std::isfinite(step) || step <= 0.0) {
    return compact_exponent(drop_negative_zero(to_chars_string(v, std::chars_format::general, 6)));
  }
  if (!scientific) return drop_negative_zero(to_chars_string(v, std::chars_format::fixed, decimals_for(step)));
  if (std::abs(v) < 0.5 * step) return "0";
  // As many significant digits as resolve the step: 1.5e-5 at step 5e-6, 1.0e-6 at step 2e-7.
  const int v_exponent = static_cast<int>(std::floor(std::log10(std::abs(v))));
  const int step_exponent = static_cast<int>(std::floor(std::log10(step) + kTickSlack));
  const int digits = std::max(0, v_exponent - step_exponent) + decimals_for(step / exact_pow10(step_exponent));
  return compact_exponent(to_chars_string(v, std::chars_format::scientific, digits));
}

void widen_degenerate(double& lo, double& hi, bool log) {
  if (lo < hi) return;
  if (log) {
    lo /= 10.0;
    hi *= 10.0;
  } else if (lo == 0.0) {
    lo = -1.0;
    hi = 1.0;
  } else {
    const double half = kZeroRangeWidening * std::abs(lo);
    lo -= half;
    hi += half;
  }
}

void limit(const std::optional<double>& v, const char* name) {
  require(!v || std::isfinite(*v), std::string("plot: ") + name + " must be finite");
}

// Linear axis: fixed sides stay, automatic sides are tight (x) or extended to a tick (y).
Axis linear_axis(Interval data, const std::optional<double>& fixed_lo, const std::optional<double>& fixed_hi,
                 bool loose, const char* name) {
  Axis axis;
  double lo = fixed_lo ? *fixed_lo : (data.empty() ? 0.0 : data.lo);
  double hi = fixed_hi ? *fixed_hi : (data.empty() ? 1.0 : data.hi);
  if (fixed_lo && !fixed_hi && hi < lo) hi = lo;
  if (fixed_hi && !fixed_lo && lo > hi) lo = hi;
  if (!fixed_lo && !fixed_hi) {
    widen_degenerate(lo, hi, false);
  } else if (lo == hi) {  // only one side fixed, data on it: widen the free side
    const double span = lo == 0.0 ? 1.0 : kZeroRangeWidening * std::abs(lo);
    if (fixed_lo) {
      hi += span;
    } else {
      lo -= span;
    }
  }
  require(std::isfinite(hi - lo), std::string("plot: the ") + name +
                                      " range is too large to draw (data near ±1.8e308)");
  if (hi - lo < kMinRange) {  // below this the tick step would underflow
    const double mid = 0.5 * (lo + hi);
    lo = mid - kMinRange;
    hi = mid + kMinRange;
  }
  const bool loose_lo = loose && !fixed_lo, loose_hi = loose && !fixed_hi;
  const Step step = choose_step(lo, hi, 6, loose_lo, loose_hi);
  const TickRange r = tick_range(lo, hi, step, loose_lo, loose_hi);
  if (loose_lo) lo = step.tick(r.first);
  if (loose_hi) hi = step.tick(r.last);
  axis.lo = axis.data_lo = lo;
  axis.hi = axis.data_hi = hi;
  axis.ticks = ticks_of(r, step);
  double magnitude = 0.0;
  for (double t : axis.ticks) magnitude = std::max(magnitude, std::abs(t));
  const bool scientific = use_scientific(step.value(), magnitude);
  for (double t : axis.ticks) axis.labels.push_back(format_value(t, step.value(), scientific));
  return axis;
}

Axis log_axis(Interval data, const std::optional<double>& fixed_lo, const std::optional<double>& fixed_hi) {
  double lo = fixed_lo ? *fixed_lo : (data.empty() ? 1.0 : std::pow(10.0, std::floor(std::log10(data.lo))));
  double hi = fixed_hi ? *fixed_hi : (data.empty() ? 10.0 : std::pow(10.0, std::ceil(std::log10(data.hi))));
  if (fixed_lo && !fixed_hi && hi <= lo) hi = lo * 10.0;
  if (fixed_hi && !fixed_lo && lo >= hi) lo = hi / 10.0;
  widen_degenerate(lo, hi, true);
  Axis axis;
  axis.log = true;
  axis.data_lo = lo;
  axis.data_hi = hi;
  axis.lo = std::log10(lo);
  axis.hi = std::log10(hi);
  axis.ticks = log_ticks(lo, hi);
  // Each label at its own precision (step = value), one notation for the whole axis.
  const bool scientific = std::any_of(axis.ticks.begin(), axis.ticks.end(),
                                      [](double t) { return use_scientific(t, t); });
  for (double t : axis.ticks) axis.labels.push_back(format_value(t, t, scientific));
  const int d_lo = static_cast<int>(std::floor(axis.lo)), d_hi = static_cast<int>(std::ceil(axis.hi));
  if (d_hi - d_lo <= kMaxMinorGridDecades) {
    for (int d = d_lo; d < d_hi; ++d) {
      for (int m = 2; m <= 9; ++m) {
        const double v = m * exact_pow10(d);
        if (v >= lo && v <= hi) axis.minor.push_back(v);
      }
    }
  }
  return axis;
}


}  // namespace svg_detail

using namespace svg_detail;  // NOLINT(google-build-using-namespace): this file defines it

std::vector<double> nice_ticks(double lo, double hi, int target) {
  require(std::isfinite(lo) && std::isfinite(hi), "nice_ticks: bounds must be finite");
  require(lo <= hi, "nice_ticks: lo must not exceed hi");
  require(target >= 2, "nice_ticks: target must be at least 2 ticks");
  require(std::isfinite(hi - lo), "nice_ticks: range hi - lo overflows");
  if (lo == hi) return {lo};
  require(hi - lo >= kMinRange, "nice_ticks: range hi - lo is below 1e-250");
  const Step step = choose_step(lo, hi, target, false, false);
  return ticks_of(tick_range(lo, hi, step, false, false), step);
}

std::vector<double> log_ticks(double lo, double hi) {
  require(std::isfinite(lo) && std::isfinite(hi) && lo > 0.0 && lo <= hi,
          "log_ticks: bounds must be finite with 0 < lo <= hi");
  const double a = std::log10(lo), b = std::log10(hi);
  const int d_lo = static_cast<int>(std::ceil(a - kTickSlack));
  const int d_hi = static_cast<int>(std::floor(b + kTickSlack));
  std::vector<double> ticks;
  const int decades = d_hi - d_lo + 1;
  if (b - a <= 3.0 + kTickSlack) {
    for (int d = static_cast<int>(std::floor(a)) - 1; d <= static_cast<int>(std::ceil(b)); ++d) {
      for (int m : {1, 2, 5}) {
        const double v = m * exact_pow10(d);
        if (v >= lo * (1 - kTickSlack) && v <= hi * (1 + kTickSlack)) ticks.push_back(v);
      }
    }
    return ticks;
  }
  const int stride = decades > kMaxLogLabels ? (decades + kMaxLogLabels - 1) / kMaxLogLabels : 1;
  // Stride anchored at a multiple of itself, so 10^0 stays a label when it is in range.
  int start = d_lo;
  while (((start % stride) + stride) % stride != 0) ++start;
  for (int d = start; d <= d_hi; d += stride) ticks.push_back(exact_pow10(d));
  return ticks;
}

std::string format_number(double v, double step) {
  return format_value(v, step, use_scientific(step, std::abs(v)));
}

}  // namespace motortune::report
