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
#include "svg_axes.hpp"

namespace motortune::report {
namespace {

using namespace svg_detail;  // NOLINT(google-build-using-namespace): the axes of this file's plots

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
  for (const XBand& b : plot.xbands) {
    require(!std::isnan(b.x_low) && !std::isnan(b.x_high) && b.x_low < b.x_high,
            "plot '" + plot.title + "': xband '" + b.label + "': edges must be numbers with x_low < x_high");
  }
  for (const Bars& b : plot.bars) {
    bool ok = b.edges.size() == b.heights.size() + 1;
    for (std::size_t i = 0; ok && i < b.edges.size(); ++i)
      ok = usable_x(b.edges[i], plot.log_x) && (i == 0 || b.edges[i] > b.edges[i - 1]);
    for (const double h : b.heights) ok = ok && std::isfinite(h);
    require(ok, "plot '" + plot.title + "': bars '" + b.label +
                    "': need heights + 1 increasing finite edges (positive on a log axis) and finite heights");
  }
}

constexpr std::size_t kMaxTitleLines = 3;
constexpr double kTitleCharWidth = 0.6 * kTitleFont;  // bold sans-serif average advance [px], layout only
constexpr double kTitleLineGap = 3.0;                 // between wrapped title lines [px]

// The last max_chars code points of s, the first one "…"; cut just after a '/' when one lies in the
// first half of what is kept, so a path shows whole directories and its file name.
std::string keep_end(const std::string& s, std::size_t max_chars) {
  const std::size_t length = utf8_length(s);
  if (length <= max_chars || max_chars < 2) return s;
  std::size_t skip = length - (max_chars - 1), i = 0;  // code points to drop, byte index
  for (std::size_t seen = 0; i < s.size(); ++i) {
    if ((static_cast<unsigned char>(s[i]) & 0xC0) != 0x80) {
      if (seen == skip) break;
      ++seen;
    }
  }
  std::string tail = s.substr(i);
  const std::size_t slash = tail.find('/');
  if (slash != std::string::npos && slash > 0 && utf8_length(tail.substr(0, slash)) <= (max_chars - 1) / 2)
    tail = tail.substr(slash);
  return "\xE2\x80\xA6" + tail;
}

// The title as it is drawn (svg_plot.hpp "Title"): lines of at most max_chars code points each.
std::vector<std::string> title_lines(const std::string& title, std::size_t max_chars) {
  if (title.empty()) return {};
  if (utf8_length(title) <= max_chars) return {title};
  std::vector<std::string> lines;
  std::string line;
  std::size_t from = 0;
  while (from <= title.size()) {
    std::size_t space = title.find(' ', from);
    if (space == std::string::npos) space = title.size();
    const std::string word = keep_end(title.substr(from, space - from), max_chars);
    from = space + 1;
    if (word.empty()) continue;
    if (!line.empty() && utf8_length(line) + 1 + utf8_length(word) > max_chars) {
      lines.push_back(line);
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) lines.push_back(line);
  if (lines.size() > kMaxTitleLines) {
    lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(kMaxTitleLines - 1), lines.end() - 1);
    lines.back() = keep_end("\xE2\x80\xA6 " + lines.back(), max_chars);
  }
  return lines;
}

std::size_t title_chars(const Plot& plot) {
  return static_cast<std::size_t>(std::max(8.0, std::floor((plot.width - 16.0) / kTitleCharWidth)));
}

// The axes of a plot (svg_plot.hpp: "Axis range"): x over the usable samples, vlines and markers; y
// over the samples inside the x range, bands, hlines and markers.
struct Axes {
  Axis x, y;
};

Axes plot_axes(const Plot& plot) {
  const bool log_x = plot.log_x;
  Interval x_data;
  for (const Series& s : plot.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (usable_x(s.x[i], log_x) && std::isfinite(s.y[i])) x_data.add(s.x[i]);
    }
  }
  for (const VLine& v : plot.vlines) x_data.add(v.x);
  for (const Marker& m : plot.markers) x_data.add(m.x);
  for (const Bars& b : plot.bars) {
    if (b.edges.empty()) continue;
    x_data.add(b.edges.front());
    x_data.add(b.edges.back());
  }
  Axes axes;
  axes.x = log_x ? log_axis(x_data, plot.x_min, plot.x_max) : linear_axis(x_data, plot.x_min, plot.x_max, false, "x");
  const auto in_x = [&](double x) { return x >= axes.x.data_lo && x <= axes.x.data_hi; };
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
  for (const Bars& b : plot.bars) {
    if (!b.heights.empty()) y_data.add(0.0);
    for (const double h : b.heights) y_data.add(h);
  }
  axes.y = linear_axis(y_data, plot.y_min, plot.y_max, true, "y");
  return axes;
}

// One legend entry per labelled series, band, line and marker, in that order; the series' colours
// (palette where unset) in series_colors.
std::vector<LegendEntry> legend_entries(const Plot& plot, std::vector<std::string>& series_colors) {
  std::vector<LegendEntry> entries;
  std::size_t palette_index = 0;
  for (const Series& s : plot.series) {
    series_colors.push_back(s.color.empty() ? std::string(kPalette[palette_index++ % kPalette.size()]) : s.color);
    if (!s.label.empty()) entries.push_back({EntryKind::kLine, s.label, series_colors.back(), s.dashed, s.width});
  }
  for (const Bars& b : plot.bars) {  // their colours follow the series' in series_colors
    series_colors.push_back(b.color.empty() ? std::string(kPalette[palette_index++ % kPalette.size()]) : b.color);
    if (!b.label.empty()) entries.push_back({EntryKind::kBand, b.label, series_colors.back()});
  }
  for (const Band& b : plot.bands) {
    if (!b.label.empty()) entries.push_back({EntryKind::kBand, b.label, b.color.empty() ? std::string(kBandColor) : b.color});
  }
  for (const XBand& b : plot.xbands) {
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
  return entries;
}

constexpr double kTickLength = 4.0;  // [px]

// The plot area and the legend's width: margins for the title, the tick labels, the axis labels and
// the legend on the right.
struct Layout {
  Frame frame;
  double legend_width = 0.0;  // [px]; 0 = no legend
};

Layout plot_layout(const Plot& plot, const Axes& axes, const std::vector<LegendEntry>& entries) {
  const double W = plot.width, H = plot.height;
  std::size_t y_label_chars = 1;
  for (const std::string& l : axes.y.labels) y_label_chars = std::max(y_label_chars, l.size());
  Layout layout;
  Frame& f = layout.frame;
  f.left = 8.0 + (plot.y_label.empty() ? 0.0 : kLabelFont + 8.0) + static_cast<double>(y_label_chars) * kCharWidth + kTickLength + 4.0;
  const std::size_t title_rows = title_lines(plot.title, title_chars(plot)).size();
  f.top = title_rows == 0 ? 12.0 : 12.0 + kTitleFont + 8.0 + static_cast<double>(title_rows - 1) * (kTitleFont + kTitleLineGap);
  const double bottom_margin = kTickLength + 4.0 + kTickFont + (plot.x_label.empty() ? 8.0 : 10.0 + kLabelFont + 6.0);
  std::size_t legend_chars = 0;
  for (const LegendEntry& e : entries) legend_chars = std::max(legend_chars, utf8_length(e.label));
  if (!entries.empty()) {
    layout.legend_width = std::min(0.3 * W, 8.0 + kLegendSample + 8.0 + static_cast<double>(legend_chars) * kCharWidth + 8.0);
  }
  const double last_x_label_half = axes.x.labels.empty() ? 0.0 : 0.5 * static_cast<double>(axes.x.labels.back().size()) * kCharWidth;
  const double right_margin = entries.empty() ? std::max(16.0, last_x_label_half + 4.0) : 12.0 + layout.legend_width + 8.0;
  f.width = std::max(40.0, W - f.left - right_margin);
  f.height = std::max(40.0, H - f.top - bottom_margin);
  return layout;
}

// Gridlines, minor first so major lines are on top.
void append_grid(std::string& out, const Mapper& map) {
  const Frame& f = map.f;
  out += "<g stroke=\"#e6e6e6\" stroke-width=\"1\">\n";
  for (double v : map.x.minor) {
    const double x = map.px(v);
    out += "<line x1=\"" + px(x) + "\" y1=\"" + px(f.top) + "\" x2=\"" + px(x) + "\" y2=\"" + px(f.bottom()) + "\" stroke=\"#f2f2f2\"/>\n";
  }
  for (double v : map.x.ticks) {
    const double x = map.px(v);
    out += "<line x1=\"" + px(x) + "\" y1=\"" + px(f.top) + "\" x2=\"" + px(x) + "\" y2=\"" + px(f.bottom()) + "\"/>\n";
  }
  for (double v : map.y.ticks) {
    const double y = map.py(v);
    out += "<line x1=\"" + px(f.left) + "\" y1=\"" + px(y) + "\" x2=\"" + px(f.right()) + "\" y2=\"" + px(y) + "\"/>\n";
  }
  out += "</g>\n";
}

// Bands, lines, series and markers, clipped to the plot area by a nested viewport with an identity viewBox.
void append_data(std::string& out, const Plot& plot, const Mapper& map, const std::vector<std::string>& series_colors) {
  const Frame& f = map.f;
  out += "<svg x=\"" + px(f.left) + "\" y=\"" + px(f.top) + "\" width=\"" + px(f.width) + "\" height=\"" +
         px(f.height) + "\" viewBox=\"" + px(f.left) + " " + px(f.top) + " " + px(f.width) + " " + px(f.height) +
         "\" overflow=\"hidden\">\n";
  for (const XBand& b : plot.xbands) {  // behind everything; clipped to the x range
    const double lo = std::max(b.x_low, map.x.data_lo), hi = std::min(b.x_high, map.x.data_hi);
    if (!(lo < hi)) continue;
    const double x1 = map.px(lo), x2 = map.px(hi);
    out += "<rect x=\"" + px(x1) + "\" y=\"" + px(f.top) + "\" width=\"" + px(x2 - x1) + "\" height=\"" + px(f.height) +
           "\" fill=\"" + escaped(b.color.empty() ? kBandColor : b.color) + "\" fill-opacity=\"0.15\" class=\"xband\"/>\n";
  }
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
  for (std::size_t k = 0; k < plot.bars.size(); ++k) {
    const Bars& b = plot.bars[k];
    out += "<g class=\"bars\" fill=\"" + escaped(series_colors[plot.series.size() + k]) +
           "\" fill-opacity=\"0.8\" stroke=\"#ffffff\" stroke-width=\"1\"><title>";
    append_escaped(out, b.label.empty() ? "bars " + std::to_string(k + 1) : b.label);
    out += "</title>\n";
    const double y0 = map.py(0.0);
    for (std::size_t i = 0; i < b.heights.size(); ++i) {
      const double x1 = map.px(b.edges[i]), x2 = map.px(b.edges[i + 1]), y1 = map.py(b.heights[i]);
      out += "<rect x=\"" + px(x1) + "\" y=\"" + px(std::min(y0, y1)) + "\" width=\"" + px(x2 - x1) + "\" height=\"" +
             px(std::fabs(y0 - y1)) + "\"/>\n";
    }
    out += "</g>\n";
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
}

// The frame, tick marks, tick labels (x labels thinned where they would overlap), axis labels and title.
void append_frame_and_labels(std::string& out, const Plot& plot, const Mapper& map) {
  const Frame& f = map.f;
  const Axis& x_axis = map.x;
  const Axis& y_axis = map.y;
  out += "<rect x=\"" + px(f.left) + "\" y=\"" + px(f.top) + "\" width=\"" + px(f.width) + "\" height=\"" +
         px(f.height) + "\" fill=\"none\" stroke=\"#333333\" stroke-width=\"1\" class=\"frame\"/>\n";
  out += "<g stroke=\"#333333\" stroke-width=\"1\">\n";
  for (double v : x_axis.ticks) {
    const double x = map.px(v);
    out += "<line x1=\"" + px(x) + "\" y1=\"" + px(f.bottom()) + "\" x2=\"" + px(x) + "\" y2=\"" +
           px(f.bottom() + kTickLength) + "\"/>\n";
  }
  for (double v : y_axis.ticks) {
    const double y = map.py(v);
    out += "<line x1=\"" + px(f.left - kTickLength) + "\" y1=\"" + px(y) + "\" x2=\"" + px(f.left) + "\" y2=\"" + px(y) + "\"/>\n";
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
    out += text_element(map.px(x_axis.ticks[i]), f.bottom() + kTickLength + 2.0 + kTickFont, "middle", kTickFont,
                        x_axis.labels[i]);
  }
  for (std::size_t i = 0; i < y_axis.ticks.size(); ++i) {
    out += text_element(f.left - kTickLength - 3.0, map.py(y_axis.ticks[i]) + 0.35 * kTickFont, "end", kTickFont,
                        y_axis.labels[i]);
  }
  if (!plot.x_label.empty()) {
    out += text_element(f.left + 0.5 * f.width, plot.height - 8.0, "middle", kLabelFont, plot.x_label);
  }
  if (!plot.y_label.empty()) {
    const double x = 8.0 + kLabelFont, y = f.top + 0.5 * f.height;
    out += text_element(x, y, "middle", kLabelFont, plot.y_label,
                        " transform=\"rotate(-90 " + px(x) + " " + px(y) + ")\"");
  }
  const std::vector<std::string> title = title_lines(plot.title, title_chars(plot));
  for (std::size_t i = 0; i < title.size(); ++i) {
    out += text_element(0.5 * plot.width, 12.0 + kTitleFont + static_cast<double>(i) * (kTitleFont + kTitleLineGap), "middle",
                        kTitleFont, title[i], " font-weight=\"bold\"");
  }
  out += "</g>\n";
}

// The legend, outside the plot area on the right; entries that do not fit end in "+N more".
void append_legend(std::string& out, const std::vector<LegendEntry>& entries, const Frame& f, double legend_width) {
  if (entries.empty()) return;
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

}  // namespace

std::string render_svg(const Plot& plot) {
  validate(plot);
  const Axes axes = plot_axes(plot);
  std::vector<std::string> series_colors;
  const std::vector<LegendEntry> entries = legend_entries(plot, series_colors);
  const Layout layout = plot_layout(plot, axes, entries);
  const Mapper map{layout.frame, axes.x, axes.y};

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
  out += "<rect width=\"" + px(plot.width) + "\" height=\"" + px(plot.height) + "\" fill=\"#ffffff\"/>\n";
  append_grid(out, map);
  append_data(out, plot, map, series_colors);
  append_frame_and_labels(out, plot, map);
  append_legend(out, entries, layout.frame, layout.legend_width);
  out += "</svg>\n";
  return out;
}

}  // namespace motortune::report
