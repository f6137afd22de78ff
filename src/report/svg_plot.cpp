#include "motortune/report/svg_plot.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "motortune/error.hpp"

namespace motortune::report {
namespace {

constexpr int kMinTicks = 4;
constexpr int kMaxTicks = 8;
constexpr int kMaxLogLabels = 10;        // decade labels are short ("0.01", "1000"): 10 still fit
constexpr int kMaxMinorGridDecades = 6;  // beyond this the 2…9 gridlines turn into a grey wash
// A tick exactly on the range edge must not be lost to rounding of lo/step.
constexpr double kTickSlack = 1e-9;  // [steps]
constexpr double kMinRange = 1e-250;  // smallest axis range ticked (steps stay normal doubles)
constexpr double kZeroRangeWidening = 0.1;  // ±10 % of |v| for a constant series
// Pixel coordinates far outside the view are clamped so a 1e300 sample prints a short number; the
// clip region is ±a few hundred px, so slopes of lines leaving the view change invisibly.
constexpr double kPixelClamp = 1e5;

constexpr double kTickFont = 12.0;
constexpr double kLabelFont = 13.0;
constexpr double kTitleFont = 14.0;
constexpr double kCharWidth = 0.6 * kTickFont;  // average sans-serif advance [px], for layout only
constexpr double kLegendRow = 18.0;             // [px]
constexpr double kLegendSample = 24.0;          // length of the line sample in a legend entry [px]

// Okabe & Ito (2008), "Color Universal Design"; yellow last (faint on white paper).
constexpr std::array<std::string_view, 8> kPalette = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                      "#E69F00", "#56B4E9", "#000000", "#F0E442"};
constexpr std::string_view kBandColor = "#999999";
constexpr std::string_view kLineColor = "#444444";
constexpr std::string_view kMarkerColor = "#000000";
constexpr std::string_view kDash = "6 4";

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

// One decimal, ".0" dropped: pixel coordinates.
void append_px(std::string& out, double v) {
  v = std::clamp(v, -kPixelClamp, kPixelClamp);
  std::string s = drop_negative_zero(to_chars_string(v, std::chars_format::fixed, 1));
  if (s.size() >= 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
  out += s;
}

std::string px(double v) {
  std::string s;
  append_px(s, v);
  return s;
}

void append_escaped(std::string& out, std::string_view text) {
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        // XML 1.0 forbids most control characters even as references.
        out += (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') ? ' ' : c;
    }
  }
}

std::string escaped(std::string_view text) {
  std::string out;
  append_escaped(out, text);
  return out;
}

std::size_t utf8_length(std::string_view s) {
  return static_cast<std::size_t>(
      std::count_if(s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

// At most max_chars code points, the last one "…" when shortened; never splits a UTF-8 sequence.
std::string shorten(const std::string& s, std::size_t max_chars) {
  if (utf8_length(s) <= max_chars || max_chars < 2) return s;
  std::size_t kept = 0, i = 0;
  for (; i < s.size(); ++i) {
    if ((static_cast<unsigned char>(s[i]) & 0xC0) != 0x80) {
      if (kept == max_chars - 1) break;
      ++kept;
    }
  }
  return s.substr(0, i) + "\xE2\x80\xA6";
}

bool usable_x(double x, bool log_x) { return std::isfinite(x) && (!log_x || x > 0.0); }

struct Interval {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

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

struct Axis {
  double lo = 0.0, hi = 1.0;             // in axis units (log10 x on a log axis)
  double data_lo = 0.0, data_hi = 1.0;   // the same range in data units
  bool log = false;
  std::vector<double> ticks;        // labelled, data units
  std::vector<std::string> labels;  // one per tick
  std::vector<double> minor;        // unlabelled gridlines, data units
  double to_axis(double v) const { return log ? std::log10(v) : v; }
};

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

struct Frame {
  double left = 0, top = 0, width = 0, height = 0;
  double right() const { return left + width; }
  double bottom() const { return top + height; }
};

struct Mapper {
  Frame f;
  Axis x, y;
  double px(double v) const { return f.left + f.width * (x.to_axis(v) - x.lo) / (x.hi - x.lo); }
  double py(double v) const { return f.top + f.height * (y.hi - v) / (y.hi - y.lo); }
};

// Path "d" builder that writes a command letter only when it changes (implicit repetition).
class PathBuilder {
 public:
  explicit PathBuilder(std::string& out) : out_(out) {}
  void point(char command, double x, double y) {
    letter(command);
    append_px(out_, x);
    out_ += ' ';
    append_px(out_, y);
  }
  void single(char command, double v) {
    letter(command);
    append_px(out_, v);
  }

 private:
  void letter(char command) {
    if (command != last_ || command == 'H' || command == 'V') {
      out_ += command;
    } else {
      out_ += ' ';
    }
    last_ = command == 'M' ? 'L' : command;  // pairs after M are implicit L
  }
  std::string& out_;
  char last_ = 0;
};

void append_series_path(std::string& d, const Series& s, const Mapper& map) {
  const bool log_x = map.x.log;
  std::size_t usable = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i) usable += usable_x(s.x[i], log_x) && std::isfinite(s.y[i]);
  PathBuilder path(d);
  const bool decimate = static_cast<double>(usable) > 2.0 * map.f.width;
  bool in_segment = false;
  double last_py = 0.0;
  // The next vertex: a move after a gap, else a line (horizontal then vertical for a staircase).
  auto vertex = [&](double x, double y) {
    if (!in_segment) {
      path.point('M', x, y);
    } else if (s.staircase) {
      path.single('H', x);
      path.single('V', y);
    } else {
      path.point('L', x, y);
    }
  };
  if (!decimate) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!usable_x(s.x[i], log_x) || !std::isfinite(s.y[i])) {
        in_segment = false;
        continue;
      }
      vertex(map.px(s.x[i]), map.py(s.y[i]));
      in_segment = true;
    }
    return;
  }
  // M4: per run of consecutive samples in one pixel column, first/min/max/last in sample order.
  struct Run {
    double column = 0.0;
    std::size_t first = 0, last = 0, min = 0, max = 0;  // indices; min/max of py
  };
  std::vector<double> ys;  // py of the usable samples, indexed like s
  ys.resize(s.y.size());
  auto flush = [&](const Run& run) {
    std::array<std::size_t, 4> order = {run.first, run.min, run.max, run.last};
    std::sort(order.begin(), order.end());
    const double x = run.column + 0.5;
    bool first = true;
    std::size_t previous = std::numeric_limits<std::size_t>::max();
    for (std::size_t idx : order) {
      if (idx == previous) continue;
      previous = idx;
      const double y = ys[idx];
      if (first) {
        vertex(x, y);
        first = false;
      } else if (std::round(10.0 * y) != std::round(10.0 * last_py)) {  // not the same printed pixel
        path.single('V', y);
      }
      last_py = y;
    }
    in_segment = true;
  };
  bool have_run = false;
  Run run;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (!usable_x(s.x[i], log_x) || !std::isfinite(s.y[i])) {
      if (have_run) flush(run);
      have_run = false;
      in_segment = false;
      continue;
    }
    const double column = std::floor(std::clamp(map.px(s.x[i]), -kPixelClamp, kPixelClamp));
    ys[i] = map.py(s.y[i]);
    if (have_run && column == run.column) {
      run.last = i;
      if (ys[i] < ys[run.min]) run.min = i;
      if (ys[i] > ys[run.max]) run.max = i;
      continue;
    }
    if (have_run) flush(run);
    run = Run{column, i, i, i, i};
    have_run = true;
  }
  if (have_run) flush(run);
}

enum class EntryKind { kLine, kBand, kMarker };

struct LegendEntry {
  EntryKind kind = EntryKind::kLine;
  std::string label, color;
  bool dashed = false;
  double width = 1.6;
};

std::string stroke_attributes(std::string_view color, double width, bool dashed) {
  std::string a = " stroke=\"" + escaped(color) + "\" stroke-width=\"" +
                  drop_negative_zero(to_chars_string(width, std::chars_format::general, 3)) + "\"";
  if (dashed) a += " stroke-dasharray=\"" + std::string(kDash) + "\"";
  return a;
}

std::string text_element(double x, double y, std::string_view anchor, double size, std::string_view text,
                         std::string_view extra = "") {
  std::string out = "<text x=\"" + px(x) + "\" y=\"" + px(y) + "\"";
  if (anchor != "start") out += " text-anchor=\"" + std::string(anchor) + "\"";
  if (size != kTickFont) out += " font-size=\"" + px(size) + "\"";
  out += extra;
  out += ">";
  append_escaped(out, text);
  out += "</text>\n";
  return out;
}

void validate(const Plot& plot) {
  require(plot.width >= 200 && plot.height >= 120,
          "plot '" + plot.title + "': width and height must be at least 200 × 120 px (here " +
              std::to_string(plot.width) + " × " + std::to_string(plot.height) + ")");
  limit(plot.x_min, "x_min");
  limit(plot.x_max, "x_max");
  limit(plot.y_min, "y_min");
  limit(plot.y_max, "y_max");
  require(!(plot.x_min && plot.x_max) || *plot.x_min < *plot.x_max,
          "plot '" + plot.title + "': x_min must be below x_max");
  require(!(plot.y_min && plot.y_max) || *plot.y_min < *plot.y_max,
          "plot '" + plot.title + "': y_min must be below y_max");
  require(!plot.log_x || ((!plot.x_min || *plot.x_min > 0.0) && (!plot.x_max || *plot.x_max > 0.0)),
          "plot '" + plot.title + "': a log x axis needs positive x_min and x_max");
  for (const Series& s : plot.series) {
    require(s.x.size() == s.y.size(), "plot '" + plot.title + "': series '" + s.label + "' has " +
                                          std::to_string(s.x.size()) + " x but " +
                                          std::to_string(s.y.size()) + " y values");
    require(std::isfinite(s.width) && s.width > 0.0,
            "plot '" + plot.title + "': series '" + s.label + "': width must be positive");
  }
  for (const Band& b : plot.bands) {
    require(std::isfinite(b.y_low) && std::isfinite(b.y_high),
            "plot '" + plot.title + "': band '" + b.label + "': edges must be finite");
  }
  for (const HLine& h : plot.hlines) {
    require(std::isfinite(h.y), "plot '" + plot.title + "': hline '" + h.label + "': y must be finite");
  }
  for (const VLine& v : plot.vlines) {
    require(usable_x(v.x, plot.log_x),
            "plot '" + plot.title + "': vline '" + v.label + "': x must be finite (positive on a log axis)");
  }
  for (const Marker& m : plot.markers) {
    require(usable_x(m.x, plot.log_x) && std::isfinite(m.y),
            "plot '" + plot.title + "': marker '" + m.label + "': coordinates must be finite");
  }
}

}  // namespace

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

std::string render_svg(const Plot& plot) {
  validate(plot);
  const bool log_x = plot.log_x;

  // --- axis ranges ---
  Interval x_data;
  for (const Series& s : plot.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (usable_x(s.x[i], log_x) && std::isfinite(s.y[i])) x_data.add(s.x[i]);
    }
  }
  for (const VLine& v : plot.vlines) x_data.add(v.x);
  for (const Marker& m : plot.markers) x_data.add(m.x);
  const Axis x_axis = log_x ? log_axis(x_data, plot.x_min, plot.x_max)
                            : linear_axis(x_data, plot.x_min, plot.x_max, false, "x");
  const auto in_x = [&](double x) { return x >= x_axis.data_lo && x <= x_axis.data_hi; };
  Interval y_data;
  for (const Series& s : plot.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (usable_x(s.x[i], log_x) && std::isfinite(s.y[i]) && in_x(s.x[i])) y_data.add(s.y[i]);
    }
  }
  for (const Band& b : plot.bands) {
    y_data.add(b.y_low);
    y_data.add(b.y_high);
  }
  for (const HLine& h : plot.hlines) y_data.add(h.y);
  for (const Marker& m : plot.markers) y_data.add(m.y);
  const Axis y_axis = linear_axis(y_data, plot.y_min, plot.y_max, true, "y");

  // --- legend entries ---
  std::vector<LegendEntry> entries;
  std::vector<std::string> series_colors;
  std::size_t palette_index = 0;
  for (const Series& s : plot.series) {
    series_colors.push_back(s.color.empty() ? std::string(kPalette[palette_index++ % kPalette.size()]) : s.color);
    if (!s.label.empty()) entries.push_back({EntryKind::kLine, s.label, series_colors.back(), s.dashed, s.width});
  }
  for (const Band& b : plot.bands) {
    if (!b.label.empty()) entries.push_back({EntryKind::kBand, b.label, b.color.empty() ? std::string(kBandColor) : b.color});
  }
  for (const HLine& h : plot.hlines) {
    if (!h.label.empty()) entries.push_back({EntryKind::kLine, h.label, h.color.empty() ? std::string(kLineColor) : h.color, h.dashed, 1.2});
  }
  for (const VLine& v : plot.vlines) {
    if (!v.label.empty()) entries.push_back({EntryKind::kLine, v.label, v.color.empty() ? std::string(kLineColor) : v.color, v.dashed, 1.2});
  }
  for (const Marker& m : plot.markers) {
    if (!m.label.empty()) entries.push_back({EntryKind::kMarker, m.label, m.color.empty() ? std::string(kMarkerColor) : m.color});
  }

  // --- layout ---
  const double W = plot.width, H = plot.height;
  std::size_t y_label_chars = 1;
  for (const std::string& l : y_axis.labels) y_label_chars = std::max(y_label_chars, l.size());
  const double tick_length = 4.0;
  Frame f;
  f.left = 8.0 + (plot.y_label.empty() ? 0.0 : kLabelFont + 8.0) + static_cast<double>(y_label_chars) * kCharWidth + tick_length + 4.0;
  f.top = plot.title.empty() ? 12.0 : 12.0 + kTitleFont + 8.0;
  const double bottom_margin = tick_length + 4.0 + kTickFont + (plot.x_label.empty() ? 8.0 : 10.0 + kLabelFont + 6.0);
  double legend_width = 0.0;
  std::size_t legend_chars = 0;
  for (const LegendEntry& e : entries) legend_chars = std::max(legend_chars, utf8_length(e.label));
  if (!entries.empty()) {
    legend_width = std::min(0.3 * W, 8.0 + kLegendSample + 8.0 + static_cast<double>(legend_chars) * kCharWidth + 8.0);
  }
  const double last_x_label_half = x_axis.labels.empty() ? 0.0 : 0.5 * static_cast<double>(x_axis.labels.back().size()) * kCharWidth;
  const double right_margin = entries.empty() ? std::max(16.0, last_x_label_half + 4.0) : 12.0 + legend_width + 8.0;
  f.width = std::max(40.0, W - f.left - right_margin);
  f.height = std::max(40.0, H - f.top - bottom_margin);
  const Mapper map{f, x_axis, y_axis};

  std::string out;
  out.reserve(16384);
  std::string description = plot.title;
  if (description.empty() && !plot.y_label.empty() && !plot.x_label.empty()) {
    description = plot.y_label + " vs " + plot.x_label;
  }
  if (description.empty()) description = "plot";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " + std::to_string(plot.width) + " " +
         std::to_string(plot.height) + "\" width=\"100%\" font-family=\"sans-serif\" font-size=\"" + px(kTickFont) +
         "\" role=\"img\" aria-label=\"" + escaped(description) +
         "\">\n";
  out += "<rect width=\"" + px(W) + "\" height=\"" + px(H) + "\" fill=\"#ffffff\"/>\n";

  // Gridlines (minor first, so major lines are on top).
  out += "<g stroke=\"#e6e6e6\" stroke-width=\"1\">\n";
  for (double v : x_axis.minor) {
    const double x = map.px(v);
    out += "<line x1=\"" + px(x) + "\" y1=\"" + px(f.top) + "\" x2=\"" + px(x) + "\" y2=\"" + px(f.bottom()) + "\" stroke=\"#f2f2f2\"/>\n";
  }
  for (double v : x_axis.ticks) {
    const double x = map.px(v);
    out += "<line x1=\"" + px(x) + "\" y1=\"" + px(f.top) + "\" x2=\"" + px(x) + "\" y2=\"" + px(f.bottom()) + "\"/>\n";
  }
  for (double v : y_axis.ticks) {
    const double y = map.py(v);
    out += "<line x1=\"" + px(f.left) + "\" y1=\"" + px(y) + "\" x2=\"" + px(f.right()) + "\" y2=\"" + px(y) + "\"/>\n";
  }
  out += "</g>\n";

  // Data, clipped to the plot area by a nested viewport with an identity viewBox.
  out += "<svg x=\"" + px(f.left) + "\" y=\"" + px(f.top) + "\" width=\"" + px(f.width) + "\" height=\"" +
         px(f.height) + "\" viewBox=\"" + px(f.left) + " " + px(f.top) + " " + px(f.width) + " " + px(f.height) +
         "\" overflow=\"hidden\">\n";
  for (const Band& b : plot.bands) {
    const double y1 = map.py(std::max(b.y_low, b.y_high)), y2 = map.py(std::min(b.y_low, b.y_high));
    out += "<rect x=\"" + px(f.left) + "\" y=\"" + px(y1) + "\" width=\"" + px(f.width) + "\" height=\"" +
           px(y2 - y1) + "\" fill=\"" + escaped(b.color.empty() ? kBandColor : b.color) + "\" fill-opacity=\"0.2\"/>\n";
  }
  for (const HLine& h : plot.hlines) {
    const double y = map.py(h.y);
    out += "<line x1=\"" + px(f.left) + "\" y1=\"" + px(y) + "\" x2=\"" + px(f.right()) + "\" y2=\"" + px(y) + "\"" +
           stroke_attributes(h.color.empty() ? kLineColor : h.color, 1.2, h.dashed) + "/>\n";
  }
  for (const VLine& v : plot.vlines) {
    const double x = map.px(v.x);
    out += "<line x1=\"" + px(x) + "\" y1=\"" + px(f.top) + "\" x2=\"" + px(x) + "\" y2=\"" + px(f.bottom()) + "\"" +
           stroke_attributes(v.color.empty() ? kLineColor : v.color, 1.2, v.dashed) + "/>\n";
  }
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const Series& s = plot.series[k];
    out += "<g class=\"series\"><title>";
    append_escaped(out, s.label.empty() ? "series " + std::to_string(k + 1) : s.label);
    out += "</title>";
    std::string d;
    append_series_path(d, s, map);
    if (!d.empty()) {
      out += "<path fill=\"none\" stroke-linejoin=\"round\" stroke-linecap=\"round\"" +
             stroke_attributes(series_colors[k], s.width, s.dashed) + " d=\"" + d + "\"/>";
    }
    out += "</g>\n";
  }
  for (const Marker& m : plot.markers) {
    out += "<circle cx=\"" + px(map.px(m.x)) + "\" cy=\"" + px(map.py(m.y)) + "\" r=\"4\" fill=\"" +
           escaped(m.color.empty() ? kMarkerColor : m.color) + "\" stroke=\"#ffffff\" stroke-width=\"1\"><title>";
    append_escaped(out, (m.label.empty() ? std::string() : m.label + " ") + "(" + format_number(m.x, 0.0) + ", " +
                            format_number(m.y, 0.0) + ")");
    out += "</title></circle>\n";
  }
  out += "</svg>\n";

  // Frame, tick marks and labels.
  out += "<rect x=\"" + px(f.left) + "\" y=\"" + px(f.top) + "\" width=\"" + px(f.width) + "\" height=\"" +
         px(f.height) + "\" fill=\"none\" stroke=\"#333333\" stroke-width=\"1\" class=\"frame\"/>\n";
  out += "<g stroke=\"#333333\" stroke-width=\"1\">\n";
  for (double v : x_axis.ticks) {
    const double x = map.px(v);
    out += "<line x1=\"" + px(x) + "\" y1=\"" + px(f.bottom()) + "\" x2=\"" + px(x) + "\" y2=\"" +
           px(f.bottom() + tick_length) + "\"/>\n";
  }
  for (double v : y_axis.ticks) {
    const double y = map.py(v);
    out += "<line x1=\"" + px(f.left - tick_length) + "\" y1=\"" + px(y) + "\" x2=\"" + px(f.left) + "\" y2=\"" + px(y) + "\"/>\n";
  }
  out += "</g>\n<g fill=\"#222222\">\n";
  // Thin x labels that would overlap (long labels, or more than 8 ticks), keeping 0 labelled.
  std::size_t x_stride = 1, x_anchor = 0;
  if (x_axis.ticks.size() >= 2) {
    double widest = 0.0, closest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < x_axis.ticks.size(); ++i) {
      widest = std::max(widest, static_cast<double>(utf8_length(x_axis.labels[i])) * kCharWidth);
      if (i > 0) closest = std::min(closest, map.px(x_axis.ticks[i]) - map.px(x_axis.ticks[i - 1]));
      if (x_axis.ticks[i] == 0.0) x_anchor = i;
    }
    while (widest + 8.0 > static_cast<double>(x_stride) * closest && x_stride < x_axis.ticks.size()) ++x_stride;
  }
  for (std::size_t i = 0; i < x_axis.ticks.size(); ++i) {
    if ((i + x_stride - x_anchor % x_stride) % x_stride != 0) continue;
    out += text_element(map.px(x_axis.ticks[i]), f.bottom() + tick_length + 2.0 + kTickFont, "middle", kTickFont,
                        x_axis.labels[i]);
  }
  for (std::size_t i = 0; i < y_axis.ticks.size(); ++i) {
    out += text_element(f.left - tick_length - 3.0, map.py(y_axis.ticks[i]) + 0.35 * kTickFont, "end", kTickFont,
                        y_axis.labels[i]);
  }
  if (!plot.x_label.empty()) {
    out += text_element(f.left + 0.5 * f.width, H - 8.0, "middle", kLabelFont, plot.x_label);
  }
  if (!plot.y_label.empty()) {
    const double x = 8.0 + kLabelFont, y = f.top + 0.5 * f.height;
    out += text_element(x, y, "middle", kLabelFont, plot.y_label,
                        " transform=\"rotate(-90 " + px(x) + " " + px(y) + ")\"");
  }
  if (!plot.title.empty()) {
    out += text_element(0.5 * W, 12.0 + kTitleFont, "middle", kTitleFont, plot.title, " font-weight=\"bold\"");
  }
  out += "</g>\n";

  // Legend, outside the plot area on the right.
  if (!entries.empty()) {
    const double lx = f.right() + 12.0;
    const auto fitting_rows = static_cast<std::size_t>(std::max(1.0, std::floor((f.height - 8.0) / kLegendRow)));
    std::size_t shown = entries.size();
    if (shown > fitting_rows) shown = fitting_rows - 1;  // last row says how many are left out
    const std::size_t rows = shown + (shown < entries.size() ? 1 : 0);
    const auto max_chars = static_cast<std::size_t>(std::max(
        2.0, std::floor((legend_width - 8.0 - kLegendSample - 8.0 - 4.0) / kCharWidth)));
    out += "<g class=\"legend\">\n<rect x=\"" + px(lx) + "\" y=\"" + px(f.top) + "\" width=\"" + px(legend_width) +
           "\" height=\"" + px(static_cast<double>(rows) * kLegendRow + 8.0) + "\" fill=\"#ffffff\" stroke=\"#cccccc\"/>\n";
    for (std::size_t i = 0; i < shown; ++i) {
      const LegendEntry& e = entries[i];
      const double cy = f.top + 4.0 + (static_cast<double>(i) + 0.5) * kLegendRow;
      const double sx = lx + 8.0;
      switch (e.kind) {
        case EntryKind::kLine:
          out += "<line x1=\"" + px(sx) + "\" y1=\"" + px(cy) + "\" x2=\"" + px(sx + kLegendSample) + "\" y2=\"" +
                 px(cy) + "\"" + stroke_attributes(e.color, e.width, e.dashed) + "/>\n";
          break;
        case EntryKind::kBand:
          out += "<rect x=\"" + px(sx) + "\" y=\"" + px(cy - 6.0) + "\" width=\"" + px(kLegendSample) +
                 "\" height=\"12\" fill=\"" + escaped(e.color) + "\" fill-opacity=\"0.35\"/>\n";
          break;
        case EntryKind::kMarker:
          out += "<circle cx=\"" + px(sx + 0.5 * kLegendSample) + "\" cy=\"" + px(cy) + "\" r=\"4\" fill=\"" +
                 escaped(e.color) + "\"/>\n";
          break;
      }
      out += text_element(sx + kLegendSample + 8.0, cy + 0.35 * kTickFont, "start", kTickFont, shorten(e.label, max_chars));
    }
    if (shown < entries.size()) {
      const double cy = f.top + 4.0 + (static_cast<double>(shown) + 0.5) * kLegendRow;
      out += text_element(lx + 8.0, cy + 0.35 * kTickFont, "start", kTickFont,
                          "+" + std::to_string(entries.size() - shown) + " more");
    }
    out += "</g>\n";
  }
  out += "</svg>\n";
  return out;
}

}  // namespace motortune::report
