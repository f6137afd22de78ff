// motortune report — self-contained SVG line plots (standard library only, deterministic output).
//
// Conventions:
//  * Output: one <svg> element with viewBox "0 0 width height" and width="100%", so it scales with the
//    page and prints as vectors; font-family sans-serif, 12 px tick and legend text, 13 px axis labels,
//    14 px title at the nominal size. No script, no external reference and no id attribute, so any
//    number of plots can be inlined in one HTML page that fetches nothing. Same Plot → same bytes.
//  * Coordinate mapping: the plot area is [left, left + w] × [top, top + h] in px, y growing down;
//      px = left + w·(X − X_lo)/(X_hi − X_lo),  X = x (or log10 x when log_x),
//      py = top  + h·(y_hi − y)/(y_hi − y_lo).
//    Drawing is clipped to the plot area (a nested <svg>, so no clipPath id is needed).
//  * Axis range: x_min, x_max, y_min, y_max win where given. Otherwise x is tight to the data (log x:
//    out to whole decades) and y is widened to the next multiple of its tick step. Band edges, hlines,
//    vlines and markers count as data; y is taken over the points whose x lies in the x range. A zero
//    range (constant series, one point) is widened by ±10 % of |v| (±1 at 0); no data gives [0, 1].
//  * Ticks ("nice numbers"): the step is m·10^k with m ∈ {1, 2, 5}; the step whose tick count lies in
//    4…8 and is closest to `target` wins (ties: fewer ticks); where no such step exists (the count
//    jumps from 3 to 9 or 10) the least dense step above 8 ticks is taken, and x labels that would
//    overlap at the nominal size are thinned to every 2nd (3rd, …) tick. Ticks are the integer multiples i of the
//    step inside the range, computed as (i·m)·10^k or (i·m)/10^−k with exact powers of ten, so the
//    tick near 0.3 is the double nearest 0.3. Log axis: every decade (every n-th beyond 10 decades),
//    plus 2·10^k and 5·10^k when the range spans at most 3 decades; unlabelled minor gridlines at
//    2…9·10^k up to 6 decades.
//  * Numbers: format_number prints v with the decimals its step needs (step 0.2 → "0.0", "0.2", … "1.0";
//    step 0.25 → two decimals), in scientific form with the significant digits the step resolves
//    ("1.5e-5", "2e6") when the step is ≥ 1e6, |v| ≥ 1e6, or the step is < 1e-4 and |v| < 1e-2; an
//    axis decides the notation once, from its largest |tick|, so its labels never mix notations;
//    "-0" never appears; independent of the C/C++ locale. Pixel coordinates are printed with one
//    decimal (trailing ".0" dropped).
//  * Gaps: a non-finite x or y (or x ≤ 0 on a log axis) ends the current polyline; drawing restarts at
//    the next usable point, so one bad sample never poisons the path.
//  * Decimation (M4): a series with more usable points than 2× the plot-area width [px] is reduced,
//    per run of consecutive points falling in one pixel column, to its first, minimum, maximum and last
//    sample (in sample order), drawn at the column centre with vertical path segments. Peaks and
//    valleys of every column survive, and a series costs at most ~4 vertices per column.
//  * staircase: zero-order hold — y_i is held until x_{i+1}, then the path steps vertically.
//  * Escaping: every text and attribute value is XML-escaped (& < > " '); control characters other
//    than tab/newline become spaces.
//  * Title: one line when its estimated width (code points × 0.6 × 14 px) fits the width less 8 px on
//    each side; otherwise wrapped at spaces into at most 3 centred lines (the top margin grows by one
//    line each). A word longer than a line (a long path) keeps its end — "…" + the last characters,
//    cut after a '/' where one is close enough — so the file name stays; lines beyond the third are
//    dropped and the last kept line starts with "…" and ends with the title's end. The full title is
//    the svg's aria-label.
//  * Legend: to the right of the plot area (never over the data), one entry per labelled series, band,
//    line and marker; long labels are shortened with "…" (the series' <title> keeps the full label).
//    Bars and x bands get a band swatch. Each series is a <g> whose <title> (its label) shows on hover; each marker has a <title> with its
//    label and coordinates. Default colours: Okabe–Ito palette (colour-blind safe) in series order,
//    yellow last because it is faint on white paper.
// Errors: InvalidArgument for x/y of different lengths, an xband with a NaN edge or x_low ≥ x_high,
// bars whose edges are not heights + 1 increasing finite values (positive on a log axis) or whose
// heights are not finite, non-finite or inverted explicit limits, log_x
// with x_min ≤ 0, non-finite band/line/marker coordinates, width < 200 or height < 120 px, and data
// whose range overflows a double (±1e308 on one axis).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace motortune::report {

struct Series {
  std::string label;          ///< legend text and hover title ("" = no legend entry)
  std::vector<double> x, y;   ///< samples [x-axis unit], [y-axis unit]; same length
  std::string color;          ///< any SVG colour ("#0072B2"); "" = next palette colour
  bool dashed = false;        ///< dashed stroke (e.g. a reference signal)
  double width = 1.6;         ///< stroke width [px at nominal size]
  bool staircase = false;     ///< draw as zero-order hold (sampled controller output)
};

/// Shaded horizontal band, e.g. the ±2 % settling band around the final value.
struct Band {
  double y_low = 0.0;   ///< lower edge [y-axis unit]
  double y_high = 0.0;  ///< upper edge [y-axis unit]
  std::string label;    ///< legend text ("" = none)
  std::string color;    ///< fill colour ("" = grey); drawn at 20 % opacity
};

struct HLine {
  double y = 0.0;      ///< [y-axis unit]
  std::string label;   ///< legend text ("" = none)
  std::string color;   ///< "" = dark grey
  bool dashed = true;
};

struct VLine {
  double x = 0.0;      ///< [x-axis unit]
  std::string label;   ///< legend text ("" = none)
  std::string color;   ///< "" = dark grey
  bool dashed = true;
};

struct Marker {
  double x = 0.0;      ///< [x-axis unit]
  double y = 0.0;      ///< [y-axis unit]
  std::string label;   ///< legend text and hover title ("" = no legend entry)
  std::string color;   ///< "" = black
};

/// Shaded vertical span over the whole plot height, e.g. the fit window of an identification. Edges may
/// be ±∞ (open on that side); they are clipped to the x range and do not widen it.
struct XBand {
  double x_low = 0.0;   ///< left edge [x-axis unit]
  double x_high = 0.0;  ///< right edge [x-axis unit]
  std::string label;    ///< legend text ("" = none)
  std::string color;    ///< fill colour ("" = grey); drawn at 15 % opacity behind the data
};

/// A histogram: bar i spans [edges[i], edges[i+1]] from 0 to heights[i]. Edges and 0..height count as
/// data for the axis ranges.
struct Bars {
  std::vector<double> edges;    ///< bin edges, increasing [x-axis unit]; heights.size() + 1 of them
  std::vector<double> heights;  ///< bar heights [y-axis unit], finite
  std::string label;            ///< legend text ("" = none)
  std::string color;            ///< fill colour ("" = next palette colour)
};

struct Plot {
  std::string title;
  std::string x_label;            ///< with unit, e.g. "time [s]"
  std::string y_label;            ///< with unit, e.g. "angle [rad]"
  bool log_x = false;             ///< logarithmic x axis (frequency responses)
  std::optional<double> x_min, x_max, y_min, y_max;  ///< fixed axis limits; unset = from the data
  std::vector<Series> series;
  std::vector<Band> bands;
  std::vector<HLine> hlines;
  std::vector<VLine> vlines;
  std::vector<Marker> markers;
  std::vector<XBand> xbands;
  std::vector<Bars> bars;
  int width = 760;                ///< nominal width [px] (viewBox); the element itself is 100 % wide
  int height = 340;               ///< nominal height [px]
};

/// The plot as one <svg> element (see the conventions above).
std::string render_svg(const Plot& plot);

/// Linear-axis ticks in [lo, hi] by the nice-numbers rule; {lo} when lo == hi.
/// Throws InvalidArgument for non-finite bounds, lo > hi, target < 2, or a range hi − lo that
/// overflows or is below 1e-250.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

/// Labelled log-axis ticks in [lo, hi] (decades, plus 2 and 5 multiples over ≤ 3 decades).
/// Throws InvalidArgument unless 0 < lo ≤ hi are finite.
std::vector<double> log_ticks(double lo, double hi);

/// v printed with the precision a grid of spacing `step` needs (ticks, tables). A non-finite or
/// non-positive step prints 6 significant digits; non-finite v prints "NaN", "inf" or "-inf".
std::string format_number(double v, double step);

}  // namespace motortune::report
