// SVG line plots: well-formed XML, escaping, tick rules, decimation, gaps and determinism.
#include "motortune/report/svg_plot.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <utility>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "motortune/error.hpp"

namespace motortune::report {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// Pixel coordinates are printed with one decimal: a printed vertex is within 0.05 px of the exact one.
constexpr double kPixelTolerance = 0.05 + 1e-9;  // [px]

// --- a minimal XML well-formedness checker -------------------------------------------------------
// Elements balanced and properly nested, one root, quoted attributes, no raw '<' in values, every '&'
// starts a predefined entity or a character reference. Returns "" when well formed, else the reason.
bool valid_entity(const std::string& s, std::size_t amp) {
  const std::size_t semi = s.find(';', amp);
  if (semi == std::string::npos || semi - amp > 8) return false;
  const std::string name = s.substr(amp + 1, semi - amp - 1);
  if (name == "amp" || name == "lt" || name == "gt" || name == "quot" || name == "apos") return true;
  return name.size() >= 2 && name[0] == '#' &&
         std::all_of(name.begin() + 1, name.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
}

std::string xml_problem(const std::string& s) {
  std::vector<std::string> stack;
  int roots = 0;
  std::size_t i = 0;
  const auto is_name = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':'; };
  while (i < s.size()) {
    if (s[i] != '<') {
      if (s[i] == '&' && !valid_entity(s, i)) return "bad entity at " + std::to_string(i);
      if (stack.empty() && !std::isspace(static_cast<unsigned char>(s[i]))) return "text outside the root at " + std::to_string(i);
      ++i;
      continue;
    }
    if (s.compare(i, 4, "<!--") == 0) {
      const std::size_t end = s.find("-->", i);
      if (end == std::string::npos) return "unterminated comment";
      i = end + 3;
      continue;
    }
    if (s.compare(i, 2, "</") == 0) {
      std::size_t j = i + 2;
      while (j < s.size() && is_name(s[j])) ++j;
      const std::string name = s.substr(i + 2, j - i - 2);
      if (j >= s.size() || s[j] != '>') return "bad end tag at " + std::to_string(i);
      if (stack.empty() || stack.back() != name) return "mismatched </" + name + "> at " + std::to_string(i);
      stack.pop_back();
      i = j + 1;
      continue;
    }
    std::size_t j = i + 1;
    while (j < s.size() && is_name(s[j])) ++j;
    const std::string name = s.substr(i + 1, j - i - 1);
    if (name.empty()) return "raw '<' at " + std::to_string(i);
    if (stack.empty() && ++roots > 1) return "second root element at " + std::to_string(i);
    while (true) {
      while (j < s.size() && std::isspace(static_cast<unsigned char>(s[j]))) ++j;
      if (j >= s.size()) return "unterminated tag <" + name;
      if (s.compare(j, 2, "/>") == 0) {
        j += 2;
        break;
      }
      if (s[j] == '>') {
        stack.push_back(name);
        ++j;
        break;
      }
      const std::size_t attribute = j;
      while (j < s.size() && is_name(s[j])) ++j;
      if (j == attribute || j >= s.size() || s[j] != '=') return "bad attribute in <" + name + "> at " + std::to_string(j);
      const char quote = s[j + 1];
      if (quote != '"' && quote != '\'') return "unquoted attribute in <" + name + ">";
      const std::size_t end = s.find(quote, j + 2);
      if (end == std::string::npos) return "unterminated attribute value";
      for (std::size_t k = j + 2; k < end; ++k) {
        if (s[k] == '<') return "raw '<' in attribute value at " + std::to_string(k);
        if (s[k] == '&' && !valid_entity(s, k)) return "bad entity in attribute at " + std::to_string(k);
      }
      j = end + 1;
    }
    i = j;
  }
  if (!stack.empty()) return "unclosed <" + stack.back() + ">";
  if (roots != 1) return "no root element";
  return "";
}

// --- helpers reading the rendered SVG ------------------------------------------------------------
std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

// The d attribute of every <path>. Scanned by hand: libstdc++'s std::regex recurses once per character
// of a match, and a decimated 25,000-sample path is long enough to overflow the stack.
std::vector<std::string> path_data(const std::string& svg) {
  std::vector<std::string> d;
  for (std::size_t at = svg.find("<path "); at != std::string::npos; at = svg.find("<path ", at + 1)) {
    const std::size_t end = svg.find('>', at);
    const std::size_t attr = svg.find(" d=\"", at);
    if (attr == std::string::npos || attr > end) continue;
    const std::size_t begin = attr + 4;
    d.push_back(svg.substr(begin, svg.find('"', begin) - begin));
  }
  return d;
}

double attribute(const std::string& element, const std::string& name) {
  const std::regex re(" " + name + "=\"([^\"]*)\"");
  std::smatch m;
  if (!std::regex_search(element, m, re)) return kNaN;
  return std::stod(m[1]);
}

struct Box {
  double x = kNaN, y = kNaN, width = kNaN, height = kNaN;
};

Box element_box(const std::string& svg, const std::string& marker) {
  const std::size_t at = svg.find(marker);
  if (at == std::string::npos) return {};
  const std::size_t begin = svg.rfind('<', at), end = svg.find('>', at);
  const std::string element = svg.substr(begin, end - begin + 1);
  return {attribute(element, "x"), attribute(element, "y"), attribute(element, "width"), attribute(element, "height")};
}

struct Vertex {
  double x, y;
};

struct ParsedPath {
  std::vector<Vertex> vertices;
  int moves = 0;  // 'M' commands = polyline pieces
};

// Absolute M/L/H/V commands with implicit repetition (what render_svg writes).
ParsedPath parse_path(const std::string& d) {
  ParsedPath p;
  char command = 0;
  std::size_t i = 0;
  std::vector<double> pending;
  Vertex current{0, 0};
  const auto next_number = [&](double& v) {
    while (i < d.size() && d[i] == ' ') ++i;
    std::size_t used = 0;
    v = std::stod(d.substr(i), &used);
    i += used;
  };
  while (i < d.size()) {
    if (d[i] == ' ') {
      ++i;
      continue;
    }
    if (std::isalpha(static_cast<unsigned char>(d[i]))) {
      command = d[i++];
      if (command == 'M') ++p.moves;
      continue;
    }
    if (command == 'M' || command == 'L') {
      next_number(current.x);
      next_number(current.y);
      command = 'L';  // pairs after M are implicit L; the piece was counted at the letter
    } else if (command == 'H') {
      next_number(current.x);
    } else if (command == 'V') {
      next_number(current.y);
    } else {
      ADD_FAILURE() << "unexpected path command '" << command << "' in " << d.substr(0, 80);
      return p;
    }
    p.vertices.push_back(current);
  }
  return p;
}

Series line(std::string label, std::vector<double> x, std::vector<double> y) {
  Series s;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  return s;
}

std::vector<double> linspace(double lo, double hi, std::size_t n) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1);
  return v;
}

Plot step_response_plot() {
  Plot plot;
  plot.title = "Step response";
  plot.x_label = "time [s]";
  plot.y_label = "angle [rad]";
  const std::vector<double> t = linspace(0.0, 1.0, 501);
  std::vector<double> y(t.size()), u(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    y[i] = 1.0 - std::exp(-8.0 * t[i]) * std::cos(12.0 * t[i]);
    u[i] = std::floor(10.0 * y[i]) / 10.0;
  }
  plot.series.push_back(line("angle", t, y));
  Series reference = line("reference", t, std::vector<double>(t.size(), 1.0));
  reference.dashed = true;
  plot.series.push_back(reference);
  Series held = line("held output", t, u);
  held.staircase = true;
  plot.series.push_back(held);
  plot.bands.push_back({0.98, 1.02, "±2 % band", ""});
  plot.hlines.push_back({0.9, "90 %", "", true});
  plot.vlines.push_back({0.25, "settling time", "", true});
  plot.markers.push_back({0.26, 1.2, "peak", ""});
  return plot;
}

// --- tests ---------------------------------------------------------------------------------------

TEST(XmlChecker, RejectsMalformedInput) {
  // The checker must be able to fail, or the well-formedness tests prove nothing.
  EXPECT_EQ(xml_problem("<svg><g></g></svg>"), "");
  EXPECT_NE(xml_problem("<svg><g></svg>"), "");
  EXPECT_NE(xml_problem("<svg><text>a < b</text></svg>"), "");
  EXPECT_NE(xml_problem("<svg><text>a & b</text></svg>"), "");
  EXPECT_NE(xml_problem("<svg a=\"x<y\"/>"), "");
  EXPECT_NE(xml_problem("<svg/><svg/>"), "");
}

TEST(RenderSvg, FullPlotIsOneWellFormedSvgElement) {
  const std::string svg = render_svg(step_response_plot());
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 760 340\" width=\"100%\"", 0), 0u);
  EXPECT_NE(svg.find("font-family=\"sans-serif\""), std::string::npos);
  EXPECT_EQ(svg.find("href"), std::string::npos) << "must not reference anything external";
  EXPECT_EQ(svg.find(" id="), std::string::npos) << "ids would collide between plots of one page";
  EXPECT_NE(svg.find(">time [s]</text>"), std::string::npos);
  EXPECT_NE(svg.find(">angle [rad]</text>"), std::string::npos);
  for (const char* label : {"angle", "reference", "held output", "±2 % band", "90 %", "settling time", "peak"}) {
    EXPECT_NE(svg.find(std::string(">") + label + "</text>"), std::string::npos) << "legend entry " << label;
  }
  // No font below 12 px at the nominal size.
  const std::regex font_re("font-size=\"([0-9.]+)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), font_re); it != std::sregex_iterator(); ++it) {
    EXPECT_GE(std::stod((*it)[1]), 12.0);
  }
}

TEST(RenderSvg, LegendLiesOutsideThePlotArea) {
  const std::string svg = render_svg(step_response_plot());
  const Box frame = element_box(svg, "class=\"frame\"");
  const std::size_t legend = svg.find("<g class=\"legend\">");
  ASSERT_NE(legend, std::string::npos);
  const Box box = element_box(svg.substr(legend), "<rect");
  ASSERT_TRUE(std::isfinite(frame.x) && std::isfinite(box.x));
  EXPECT_GE(box.x, frame.x + frame.width);
  EXPECT_LE(box.x + box.width, 760.0);
}

TEST(RenderSvg, EscapesMarkupInAllText) {
  Plot plot;
  plot.title = "a<b & c>d";
  plot.x_label = "x \"quoted\" [s]";
  plot.y_label = "it's [V]";
  plot.series.push_back(line("<&>", {0, 1, 2}, {0, 1, 0}));
  plot.series.back().color = "\"><script>";
  plot.markers.push_back({1, 1, "m<1>", ""});
  const std::string svg = render_svg(plot);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_EQ(svg.find("<&>"), std::string::npos);
  EXPECT_EQ(svg.find("<script"), std::string::npos);
  EXPECT_NE(svg.find("&lt;&amp;&gt;"), std::string::npos);
  EXPECT_NE(svg.find("a&lt;b &amp; c&gt;d"), std::string::npos);
  EXPECT_NE(svg.find("x &quot;quoted&quot; [s]"), std::string::npos);
  EXPECT_NE(svg.find("it&apos;s [V]"), std::string::npos);
}

TEST(NiceTicks, UnitRangeGivesFifths) {
  // 0..1, target 6: step 0.2 gives exactly 6 ticks.
  const std::vector<double> expected = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};
  const std::vector<double> ticks = nice_ticks(0.0, 1.0);
  ASSERT_EQ(ticks.size(), expected.size());
  // Ticks are i·m/10^k, so each is the double nearest its decimal literal: exact equality.
  for (std::size_t i = 0; i < ticks.size(); ++i) EXPECT_EQ(ticks[i], expected[i]) << i;
}

TEST(NiceTicks, AsymmetricRangeUsesStepTwo) {
  // -3.7..12.1: step 2 → -2…12 (8 ticks); step 5 → 0, 5, 10 (3, too few); step 1 → 16 (too many).
  const std::vector<double> expected = {-2, 0, 2, 4, 6, 8, 10, 12};
  EXPECT_EQ(nice_ticks(-3.7, 12.1), expected);
}

TEST(NiceTicks, SeveralRangesMatchHandCount) {
  // 95..105: step 2 → 96…104 (5); step 5 → 3 ticks, step 1 → 11: both outside 4…8.
  EXPECT_EQ(nice_ticks(95, 105), (std::vector<double>{96, 98, 100, 102, 104}));
  // 0..0.3: step 0.05 → 7 ticks (|7−6| = 1) beats step 0.1 → 4 ticks (|4−6| = 2).
  EXPECT_EQ(nice_ticks(0, 0.3), (std::vector<double>{0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3}));
  // 0..2500 (a gain axis): step 500 → 6 ticks.
  EXPECT_EQ(nice_ticks(0, 2500), (std::vector<double>{0, 500, 1000, 1500, 2000, 2500}));
  // Tiny values: 0..3e-6, step 5e-7 → 7 ticks.
  const std::vector<double> tiny = nice_ticks(0, 3e-6);
  ASSERT_EQ(tiny.size(), 7u);
  EXPECT_EQ(tiny[3], 1.5e-6);
  EXPECT_EQ(nice_ticks(2.5, 2.5), (std::vector<double>{2.5}));
  EXPECT_THROW(nice_ticks(1, 0), InvalidArgument);
  EXPECT_THROW(nice_ticks(0, kInf), InvalidArgument);
}

TEST(NiceTicks, CountStaysWithinFourToEightOnRandomRanges) {
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> exponent(-6.0, 6.0), unit(-1.0, 1.0);
  int denser = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double scale = std::pow(10.0, exponent(rng));
    double lo = unit(rng) * scale, hi = unit(rng) * scale;
    if (lo > hi) std::swap(lo, hi);
    if (hi - lo < 1e-3 * scale) continue;
    const std::vector<double> ticks = nice_ticks(lo, hi);
    ASSERT_GE(ticks.size(), 4u) << lo << " .. " << hi;
    // Above 8 only where the 1-2-5 sequence jumps from 3 to 9 or 10 ticks (see the header).
    ASSERT_LE(ticks.size(), 10u) << lo << " .. " << hi;
    if (ticks.size() > 8) ++denser;
    for (double t : ticks) {
      ASSERT_GE(t, lo - 1e-9 * (hi - lo));
      ASSERT_LE(t, hi + 1e-9 * (hi - lo));
    }
  }
  RecordProperty("ranges_with_more_than_8_ticks", denser);
  EXPECT_LT(denser, 200) << "the 4…8 rule should hold for the vast majority of ranges";
}

TEST(LogTicks, EightDecadesGiveEveryDecade) {
  const std::vector<double> expected = {1e-3, 1e-2, 1e-1, 1, 10, 100, 1e3, 1e4, 1e5};
  EXPECT_EQ(log_ticks(1e-3, 1e5), expected);
}

TEST(LogTicks, FewDecadesAddTwoAndFive) {
  EXPECT_EQ(log_ticks(1, 100), (std::vector<double>{1, 2, 5, 10, 20, 50, 100}));
  EXPECT_EQ(log_ticks(0.3, 7), (std::vector<double>{0.5, 1, 2, 5}));
}

TEST(LogTicks, ManyDecadesThinOutAroundOne) {
  // 21 decades > 10 labels: every 3rd, anchored so 10^0 is a label.
  EXPECT_EQ(log_ticks(1e-10, 1e10), (std::vector<double>{1e-9, 1e-6, 1e-3, 1, 1e3, 1e6, 1e9}));
  EXPECT_THROW(log_ticks(0, 10), InvalidArgument);
}

TEST(FormatNumber, PrintsTheDecimalsTheStepNeeds) {
  EXPECT_EQ(format_number(0.1 + 0.2, 0.1), "0.3");  // 0.30000000000000004
  EXPECT_EQ(format_number(1.0, 0.2), "1.0");
  EXPECT_EQ(format_number(0.6000000000000001, 0.2), "0.6");
  EXPECT_EQ(format_number(-1e-17, 0.1), "0.0");
  EXPECT_EQ(format_number(0.25, 0.25), "0.25");
  EXPECT_EQ(format_number(12500, 2500), "12500");
  EXPECT_EQ(format_number(-3, 1), "-3");
  EXPECT_EQ(format_number(0.001, 0.001), "0.001");
}

TEST(FormatNumber, UsesCompactScientificForExtremeSteps) {
  EXPECT_EQ(format_number(1.5e-5, 5e-6), "1.5e-5");
  EXPECT_EQ(format_number(1.0000005, 5e-7), "1.0000005");  // small step near 1 stays fixed
  EXPECT_EQ(format_number(1e-6, 2e-7), "1.0e-6");
  EXPECT_EQ(format_number(2e6, 1e6), "2e6");
  EXPECT_EQ(format_number(0, 1e6), "0");
  EXPECT_EQ(format_number(1e-5, 1e-5), "1e-5");
  EXPECT_EQ(format_number(1234.5678, 0.0), "1234.57");
  EXPECT_EQ(format_number(kNaN, 0.1), "NaN");
  EXPECT_EQ(format_number(-kInf, 0.1), "-inf");
}

TEST(RenderSvg, AxisLabelsShareOneNotation) {
  Plot plot;
  plot.log_x = true;
  plot.series.push_back(line("wide", {1e-10, 1e10}, {0, 1}));
  const std::string svg = render_svg(plot);
  for (const char* label : {">1e-9</text>", ">1e-3</text>", ">1e0</text>", ">1e3</text>", ">1e9</text>"}) {
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  }
  EXPECT_EQ(svg.find(">0.001</text>"), std::string::npos);
}

TEST(RenderSvg, TickLabelsAreCompact) {
  Plot plot;
  plot.series.push_back(line("s", linspace(0.0, 1.0, 11), linspace(0.0, 0.3, 11)));
  const std::string svg = render_svg(plot);
  for (const char* label : {">0.2</text>", ">0.6</text>", ">1.0</text>", ">0.05</text>", ">0.30</text>"}) {
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  }
  EXPECT_EQ(svg.find("0000000"), std::string::npos);
}

TEST(RenderSvg, DecimationKeepsPeaksOfSpikySeriesAndStaysSmall) {
  constexpr std::size_t kSamples = 100000;
  constexpr std::size_t kHighSpike = 31337, kLowSpike = 77777;
  Plot plot;
  plot.x_min = 0.0;
  plot.x_max = 1.0;
  plot.y_min = -100.0;
  plot.y_max = 100.0;
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 0.2);
  const std::vector<double> t = linspace(0.0, 1.0, kSamples);
  std::vector<double> y(kSamples);
  for (std::size_t i = 0; i < kSamples; ++i) y[i] = std::sin(40.0 * t[i]) + noise(rng);
  y[kHighSpike] = 80.0;  // one-sample spikes: every uniform thinning would miss them
  y[kLowSpike] = -70.0;
  plot.series.push_back(line("spiky", t, y));
  const std::string svg = render_svg(plot);
  EXPECT_EQ(xml_problem(svg), "");
  const std::vector<std::string> d = path_data(svg);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_LT(d[0].size(), 20000u) << "path characters for 100k samples";
  const ParsedPath path = parse_path(d[0]);
  const Box frame = element_box(svg, "class=\"frame\"");
  ASSERT_TRUE(std::isfinite(frame.height));
  const auto py = [&](double v) { return frame.y + frame.height * (100.0 - v) / 200.0; };
  double top = kInf, bottom = -kInf;
  for (const Vertex& v : path.vertices) {
    top = std::min(top, v.y);
    bottom = std::max(bottom, v.y);
  }
  EXPECT_NEAR(top, py(80.0), kPixelTolerance);
  EXPECT_NEAR(bottom, py(-70.0), kPixelTolerance);
  // M4 bound: at most 4 vertices per pixel column.
  EXPECT_LE(path.vertices.size(), 4 * static_cast<std::size_t>(std::ceil(frame.width) + 1));
  EXPECT_EQ(path.moves, 1);
  // Every pixel column spans exactly the samples' extent in that column (vertices sit at col + 0.5).
  std::map<long, std::pair<double, double>> expected, drawn;
  const auto widen = [](std::map<long, std::pair<double, double>>& m, long column, double v) {
    auto [it, fresh] = m.try_emplace(column, v, v);
    if (!fresh) it->second = {std::min(it->second.first, v), std::max(it->second.second, v)};
  };
  for (std::size_t i = 0; i < kSamples; ++i) {
    widen(expected, std::lround(std::floor(frame.x + frame.width * t[i])), py(y[i]));
  }
  for (const Vertex& v : path.vertices) widen(drawn, std::lround(std::floor(v.x)), v.y);
  ASSERT_EQ(drawn.size(), expected.size());
  for (const auto& [column, extent] : expected) {
    ASSERT_EQ(drawn.count(column), 1u) << column;
    EXPECT_NEAR(drawn[column].first, extent.first, kPixelTolerance) << column;
    EXPECT_NEAR(drawn[column].second, extent.second, kPixelTolerance) << column;
  }
}

TEST(RenderSvg, ShortSeriesKeepsEverySample) {
  Plot plot;
  plot.series.push_back(line("s", linspace(0.0, 1.0, 300), linspace(0.0, 1.0, 300)));
  const ParsedPath path = parse_path(path_data(render_svg(plot)).at(0));
  EXPECT_EQ(path.vertices.size(), 300u);
}

TEST(RenderSvg, LogLengthSeriesSize) {
  // 25,000 samples (25 s at 1 kHz, the size of a real log) of a noisy step response.
  constexpr std::size_t kSamples = 25000;
  Plot plot;
  plot.title = "25 s log";
  plot.x_label = "time [s]";
  plot.y_label = "angle [rad]";
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  const std::vector<double> t = linspace(0.0, 25.0, kSamples);
  std::vector<double> y(kSamples);
  for (std::size_t i = 0; i < kSamples; ++i) y[i] = 1.0 - std::exp(-t[i] / 0.2) + noise(rng);
  plot.series.push_back(line("measured", t, y));
  const std::string svg = render_svg(plot);
  EXPECT_EQ(xml_problem(svg), "");
  RecordProperty("svg_bytes_25k", static_cast<int>(svg.size()));
  RecordProperty("path_chars_25k", static_cast<int>(path_data(svg).at(0).size()));
  EXPECT_LT(svg.size(), 30000u);
}

TEST(RenderSvg, NonFiniteSamplesBreakThePolyline) {
  std::vector<double> x = linspace(0.0, 9.0, 10), y = linspace(0.0, 9.0, 10);
  y[4] = kNaN;
  x[7] = kInf;
  Plot plot;
  plot.series.push_back(line("gappy", x, y));
  const std::string svg = render_svg(plot);
  EXPECT_EQ(xml_problem(svg), "");
  const std::string d = path_data(svg).at(0);
  std::string lower = d;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  EXPECT_EQ(lower.find("nan"), std::string::npos);
  EXPECT_EQ(lower.find("inf"), std::string::npos);
  const ParsedPath path = parse_path(d);
  EXPECT_EQ(path.moves, 3);            // 0–3, 5–6, 8–9
  EXPECT_EQ(path.vertices.size(), 8u);  // 10 samples minus the two bad ones
}

TEST(RenderSvg, NonPositiveXBreaksALogPlot) {
  Plot plot;
  plot.log_x = true;
  plot.series.push_back(line("bode", {-1, 0, 1, 10, 100, 1000}, {0, 0, 0, -3, -20, -40}));
  const std::string svg = render_svg(plot);
  EXPECT_EQ(xml_problem(svg), "");
  const ParsedPath path = parse_path(path_data(svg).at(0));
  EXPECT_EQ(path.vertices.size(), 4u);
  for (const char* label : {">1</text>", ">10</text>", ">100</text>", ">1000</text>"}) {
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  }
  EXPECT_THROW(
      {
        plot.x_min = 0.0;
        render_svg(plot);
      },
      InvalidArgument);
}

TEST(RenderSvg, ConstantSeriesGetsAnAxisAroundItsValue) {
  Plot plot;
  plot.series.push_back(line("flat", linspace(0.0, 1.0, 50), std::vector<double>(50, 3.0)));
  const std::string svg = render_svg(plot);
  EXPECT_EQ(xml_problem(svg), "");
  // Widened by ±10 % → 2.7…3.3; step 0.1 (7 ticks) and 0.2 (2.6…3.4, 5 ticks) tie, fewer wins.
  for (const char* label : {">2.6</text>", ">3.0</text>", ">3.4</text>"}) {
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  }
  const Box frame = element_box(svg, "class=\"frame\"");
  const ParsedPath path = parse_path(path_data(svg).at(0));
  ASSERT_EQ(path.vertices.size(), 50u);
  for (const Vertex& v : path.vertices) EXPECT_NEAR(v.y, frame.y + 0.5 * frame.height, kPixelTolerance);
}

TEST(RenderSvg, EmptyAndAllNaNSeriesStillRender) {
  Plot plot;
  plot.x_label = "time [s]";
  plot.series.push_back(line("empty", {}, {}));
  plot.series.push_back(line("all NaN", {0, 1}, {kNaN, kNaN}));
  const std::string svg = render_svg(plot);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_TRUE(path_data(svg).empty());
  EXPECT_EQ(count(svg, "<title>"), 2u);
  EXPECT_NE(svg.find(">0.0</text>"), std::string::npos);  // default axis [0, 1]
  EXPECT_NE(svg.find(">1.0</text>"), std::string::npos);
}

TEST(RenderSvg, OneTitlePerSeriesAndMarker) {
  Plot plot = step_response_plot();  // 3 series, 1 marker
  const std::string svg = render_svg(plot);
  EXPECT_EQ(count(svg, "<title>"), 4u);
  EXPECT_EQ(count(svg, "<g class=\"series\"><title>"), 3u);
  EXPECT_NE(svg.find("<title>held output</title>"), std::string::npos);
  plot.markers.clear();
  EXPECT_EQ(count(render_svg(plot), "<title>"), 3u);
}

TEST(RenderSvg, StaircaseHoldsEachValueUntilTheNextSample) {
  Plot plot;
  plot.series.push_back(line("u", {0, 1, 2}, {0, 1, 0}));
  plot.series.back().staircase = true;
  const ParsedPath path = parse_path(path_data(render_svg(plot)).at(0));
  ASSERT_EQ(path.vertices.size(), 5u);
  EXPECT_EQ(path.vertices[1].y, path.vertices[0].y);  // hold y0 …
  EXPECT_EQ(path.vertices[2].x, path.vertices[1].x);  // … then step at x1
  EXPECT_EQ(path.vertices[3].y, path.vertices[2].y);
  EXPECT_EQ(path.vertices[4].x, path.vertices[3].x);
  EXPECT_LT(path.vertices[2].y, path.vertices[1].y);  // y1 = 1 is above y0 = 0 on screen
}

TEST(RenderSvg, SameInputGivesSameBytes) {
  const Plot plot = step_response_plot();
  const Plot copy = plot;
  EXPECT_EQ(render_svg(plot), render_svg(copy));
}

TEST(RenderSvg, DefaultColoursComeFromThePalette) {
  Plot plot;
  plot.series.push_back(line("a", {0, 1}, {0, 1}));
  plot.series.push_back(line("b", {0, 1}, {1, 0}));
  plot.series.back().color = "#123456";
  plot.series.push_back(line("c", {0, 1}, {0.5, 0.5}));
  const std::string svg = render_svg(plot);
  EXPECT_NE(svg.find("stroke=\"#0072B2\""), std::string::npos);  // Okabe–Ito blue, first series
  EXPECT_NE(svg.find("stroke=\"#123456\""), std::string::npos);
  EXPECT_NE(svg.find("stroke=\"#D55E00\""), std::string::npos);  // vermillion, next unset colour
}

TEST(RenderSvg, RejectsInconsistentInput) {
  Plot plot;
  plot.series.push_back(line("bad", {0, 1, 2}, {0, 1}));
  EXPECT_THROW(render_svg(plot), InvalidArgument);
  plot.series.clear();
  plot.x_min = 1.0;
  plot.x_max = 1.0;
  EXPECT_THROW(render_svg(plot), InvalidArgument);
  plot.x_max.reset();
  plot.y_max = kNaN;
  EXPECT_THROW(render_svg(plot), InvalidArgument);
  plot.y_max.reset();
  plot.width = 50;
  EXPECT_THROW(render_svg(plot), InvalidArgument);
  Plot huge;
  huge.series.push_back(line("overflowing range", {0, 1}, {-1e308, 1e308}));
  EXPECT_THROW(render_svg(huge), InvalidArgument);
}

TEST(RenderSvg, TinyButNonZeroRangeStillGetsTicks) {
  Plot plot;
  plot.series.push_back(line("µ-scale", {0, 1}, {1.0, 1.0 + 4e-15}));
  const std::string svg = render_svg(plot);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_GE(count(svg, "text-anchor=\"end\""), 4u);  // y tick labels
}

// --- titles, x bands, bars (issue 15: long paths clipped the titles at both ends) -----------------

struct TitleLine {
  double x = 0.0, y = 0.0;
  std::string text;
};

std::vector<TitleLine> title_lines_of(const std::string& svg) {
  const std::regex re("<text x=\"([0-9.]+)\" y=\"([0-9.]+)\" text-anchor=\"middle\" font-size=\"14\" font-weight=\"bold\">([^<]*)</text>");
  std::vector<TitleLine> lines;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it)
    lines.push_back({std::stod((*it)[1]), std::stod((*it)[2]), (*it)[3]});
  return lines;
}

std::size_t code_points(const std::string& s) {
  return static_cast<std::size_t>(std::count_if(s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

// Bold 14 px sans-serif averages at most 0.6 em per character (Helvetica/Arial bold digits and
// lower case: 0.56 em): the width a centred line needs, which must lie inside the viewBox.
constexpr double kBoldAdvance = 0.6 * 14.0;  // [px per character]

void expect_inside(const std::vector<TitleLine>& lines, double width) {
  for (const TitleLine& l : lines) {
    const double half = 0.5 * kBoldAdvance * static_cast<double>(code_points(l.text));
    EXPECT_GE(l.x - half, 0.0) << l.text;
    EXPECT_LE(l.x + half, width) << l.text;
  }
}

std::string long_path() {  // 120 characters
  std::string path = "/home/robot/experiments/2026-12-21/bench-3/motor-left/";
  while (path.size() < 120 - 17) path += "nested/";
  path.resize(120 - 17);
  path += "/run_0042_log.csv";
  return path;
}

TEST(RenderSvg, ShortTitleIsOneLine) {
  const std::vector<TitleLine> lines = title_lines_of(render_svg(step_response_plot()));
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].text, "Step response");
}

TEST(RenderSvg, TitleWithALongPathIsWrappedInsideTheViewBoxAndKeepsTheFileName) {
  const std::string path = long_path();
  ASSERT_EQ(path.size(), 120u);
  Plot plot = step_response_plot();
  plot.title = "identification: measured vs model — " + path;
  const std::string svg = render_svg(plot);
  EXPECT_EQ(xml_problem(svg), "");
  const std::vector<TitleLine> lines = title_lines_of(svg);
  ASSERT_GE(lines.size(), 2u);
  ASSERT_LE(lines.size(), 3u);
  expect_inside(lines, 760.0);
  EXPECT_EQ(lines.front().text, "identification: measured vs model —");
  EXPECT_NE(lines.back().text.find("run_0042_log.csv"), std::string::npos) << lines.back().text;
  EXPECT_EQ(lines.back().text.rfind("\xE2\x80\xA6/", 0), 0u) << "shortened from the left after a '/'";
  // The plot area starts below the last title line; the full title stays in the aria-label.
  EXPECT_GT(element_box(svg, "class=\"frame\"").y, lines.back().y);
  EXPECT_NE(svg.find("aria-label=\"identification: measured vs model — " + path + "\""), std::string::npos);
  // A narrow plot wraps more and still fits.
  plot.width = 300;
  const std::vector<TitleLine> narrow = title_lines_of(render_svg(plot));
  ASSERT_FALSE(narrow.empty());
  expect_inside(narrow, 300.0);
  EXPECT_NE(narrow.back().text.find("run_0042_log.csv"), std::string::npos) << narrow.back().text;
}

TEST(RenderSvg, ManyWordTitleKeepsAtMostThreeLinesAndItsEnd) {
  Plot plot = step_response_plot();
  plot.title.clear();
  for (int i = 0; i < 60; ++i) plot.title += "word" + std::to_string(i) + " ";
  plot.title += "the_end.csv";
  const std::vector<TitleLine> lines = title_lines_of(render_svg(plot));
  ASSERT_EQ(lines.size(), 3u);
  expect_inside(lines, 760.0);
  EXPECT_EQ(lines[0].text.rfind("word0 word1", 0), 0u);
  EXPECT_EQ(lines[2].text.rfind("\xE2\x80\xA6", 0), 0u);
  EXPECT_NE(lines[2].text.find("the_end.csv"), std::string::npos);
}

TEST(RenderSvg, XBandShadesItsSpanWithoutWideningTheAxis) {
  Plot plot;
  plot.series.push_back(line("measured", linspace(0.0, 10.0, 101), linspace(0.0, 1.0, 101)));
  plot.xbands.push_back({2.0, 5.0, "fit window", "#56B4E9"});
  plot.xbands.push_back({8.0, kInf, "", ""});  // open on the right: clipped to the axis
  const std::string svg = render_svg(plot);
  EXPECT_EQ(xml_problem(svg), "");
  const Box frame = element_box(svg, "class=\"frame\"");
  const Box band = element_box(svg, "class=\"xband\"");
  // x from 0 to 10 over the frame: the band's left edge at 20 % and its width 30 % of the frame.
  EXPECT_NEAR(band.x, frame.x + 0.2 * frame.width, 0.1);
  EXPECT_NEAR(band.width, 0.3 * frame.width, 0.1);
  EXPECT_NEAR(band.y, frame.y, 0.1);
  EXPECT_NEAR(band.height, frame.height, 0.1);
  const std::size_t second = svg.find("class=\"xband\"", svg.find("class=\"xband\"") + 1);
  ASSERT_NE(second, std::string::npos);
  const Box open = element_box(svg.substr(svg.rfind("<rect", second)), "class=\"xband\"");
  EXPECT_NEAR(open.x + open.width, frame.x + frame.width, 0.1) << "an open side ends at the frame";
  EXPECT_NE(svg.find(">fit window</text>"), std::string::npos) << "legend entry";
  // The samples outside the band are drawn: the path still starts at x = 0 (the frame's left edge).
  const std::vector<std::string> d = path_data(svg);
  ASSERT_EQ(d.size(), 1u);
  const ParsedPath path = parse_path(d[0]);
  ASSERT_FALSE(path.vertices.empty());
  EXPECT_NEAR(path.vertices.front().x, frame.x, kPixelTolerance);
  EXPECT_NEAR(path.vertices.back().x, frame.x + frame.width, kPixelTolerance);
}

TEST(RenderSvg, BarsDrawOneRectPerBinFromZero) {
  Plot plot;
  plot.log_x = true;
  plot.bars.push_back({{1e-3, 2e-3, 5e-3, 1e-2}, {10, 0, 3}, "intervals", ""});
  const std::string svg = render_svg(plot);
  EXPECT_EQ(xml_problem(svg), "");
  const std::size_t g = svg.find("<g class=\"bars\"");
  ASSERT_NE(g, std::string::npos);
  const std::string group = svg.substr(g, svg.find("</g>", g) - g);
  EXPECT_EQ(count(group, "<rect"), 3u);
  const Box frame = element_box(svg, "class=\"frame\"");
  const Box first = element_box(group, "<rect");
  // The y axis includes 0 (bars stand on the frame's bottom) and the tallest bar's height.
  EXPECT_NEAR(first.y + first.height, frame.y + frame.height, 0.1);
  EXPECT_GT(first.height, 0.5 * frame.height);
  EXPECT_NE(svg.find(">intervals</text>"), std::string::npos);
}

TEST(RenderSvg, RejectsInconsistentBandsAndBars) {
  Plot plot;
  plot.xbands.push_back({3.0, 2.0, "", ""});
  EXPECT_THROW(render_svg(plot), InvalidArgument);
  plot.xbands = {{kNaN, 2.0, "", ""}};
  EXPECT_THROW(render_svg(plot), InvalidArgument);
  plot.xbands.clear();
  plot.bars.push_back({{0, 1}, {1, 2}, "", ""});  // two heights, one bin
  EXPECT_THROW(render_svg(plot), InvalidArgument);
  plot.bars = {{{0, 2, 1}, {1, 2}, "", ""}};  // edges not increasing
  EXPECT_THROW(render_svg(plot), InvalidArgument);
  plot.bars = {{{0, 1}, {kInf}, "", ""}};
  EXPECT_THROW(render_svg(plot), InvalidArgument);
  plot.bars = {{{0, 1}, {1}, "", ""}};
  plot.log_x = true;  // 0 on a log axis
  EXPECT_THROW(render_svg(plot), InvalidArgument);
}

}  // namespace
}  // namespace motortune::report
