// motortune report — the helpers every section uses (report_internal.hpp).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "motortune/format.hpp"
#include "report_internal.hpp"

namespace motortune::report::detail {

std::string escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

/// A number as the report prints it: %.*g, "—" when it does not exist, "∞" when infinite.
std::string num(double v, int digits) { return motortune::format_number(v, digits, {"—", "∞", "−∞"}); }

/// A figure in a table cell, in red when it misses its limit.
std::string limit_cell(double v, bool miss, int digits) {
  return miss ? "<span class=\"miss\">" + num(v, digits) + "</span>" : num(v, digits);
}

double median_interval(const std::vector<double>& t) {
  std::vector<double> d;
  for (std::size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  if (d.empty()) return kNaN;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

std::pair<double, double> range_of(const std::vector<double>& v) {
  if (v.empty()) return {kNaN, kNaN};
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return {*lo, *hi};
}

std::string figure(const Plot& plot, const std::string& caption) {
  return "<figure class=\"plot\">" + render_svg(plot) + "<figcaption>" + caption + "</figcaption></figure>\n";
}

std::string table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                  const std::string& css_class) {
  std::ostringstream s;
  s << "<table" << (css_class.empty() ? "" : " class=\"" + css_class + "\"") << "><thead><tr>";
  for (const auto& h : header) s << "<th>" << h << "</th>";
  s << "</tr></thead><tbody>\n";
  for (const auto& row : rows) {
    s << "<tr>";
    for (const auto& cell : row) s << "<td>" << cell << "</td>";
    s << "</tr>\n";
  }
  s << "</tbody></table>\n";
  return s.str();
}

bool velocity_output(const Inputs& in) {
  return in.model_sections.identification && in.model_sections.identification->output_kind == OutputKind::kVelocity;
}

std::string output_unit(const Inputs& in) {
  const io::Units& u = in.model.units;
  if (!velocity_output(in)) return u.output;
  const std::string per_time = "/" + u.time;
  const bool already = u.output.size() > per_time.size() &&
                       u.output.compare(u.output.size() - per_time.size(), per_time.size(), per_time) == 0;
  return already ? u.output : u.output + per_time;
}

std::string position_quantity(const std::string& unit) {
  std::string lower;
  for (const char c : unit) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* angular : {"rad", "mrad", "deg", "degree", "degrees", "°", "rev", "revs", "revolution", "revolutions",
                              "rot", "rotation", "rotations", "turn", "turns"})
    if (lower == angular) return "angle";
  return "position";
}

std::string output_label(const Inputs& in) {
  return (velocity_output(in) ? "velocity" : position_quantity(in.model.units.output)) + " [" + output_unit(in) + "]";
}

std::string position_label(const io::Units& u) { return position_quantity(u.output) + " [" + u.output + "]"; }

std::string requirement_label(const std::string& name) {
  std::string s = name;
  std::replace(s.begin(), s.end(), '_', ' ');
  return s;
}

TuneSpec spec_of(const Inputs& in) {
  TuneSpec spec;
  if (in.gains_sections.tune_spec) spec = *in.gains_sections.tune_spec;
  else spec.sample_time = in.gains.controller.Ts;
  return resolve_spec(spec, in.model.plant);
}

Trajectory step_run(const PlantModel& plant, const PidGains& gains, const TuneSpec& spec, double duration,
                    bool with_disturbance) {
  SimulationOptions options;
  options.duration = duration;
  if (with_disturbance) options.disturbance = {spec.disturbance_time, spec.disturbance_amplitude};
  return simulate_closed_loop(plant, gains, make_step(spec.step), options);
}

double plot_span(const TuneSpec& spec, const std::optional<io::StepFigures>& metrics) {
  const double settle = std::isfinite(spec.max_settling_time) ? spec.max_settling_time
                        : metrics                            ? metrics->settling_time
                                                             : kNaN;
  const double horizon = effective_horizon(spec);
  return std::isfinite(settle) ? std::min(horizon, std::max(3.0 * settle, 0.2)) : horizon;
}

}  // namespace motortune::report::detail
