// motortune report — what the section files share (internal; not installed): the number helpers,
// the page builder, the re-simulations every section uses, and the sections themselves, one per file
// (model_section.cpp, actuator_section.cpp, report.cpp, ...). Declared in motortune::report::detail.
#pragma once

#include <cmath>
#include <cstddef>
#include <optional>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "motortune/io/gains_sections.hpp"
#include "motortune/io/model_sections.hpp"
#include "motortune/report/report.hpp"
#include "motortune/report/svg_plot.hpp"
#include "motortune/simulation.hpp"
#include "motortune/tune_spec.hpp"

namespace motortune::report::detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr const char* kTunedColor = "#0072B2";
inline constexpr const char* kMeasuredColor = "#000000";
inline constexpr const char* kLimitColor = "#D55E00";
inline constexpr std::size_t kMaxExperimentPlots = 4;  // more experiments are listed, not all plotted

/// The report's inputs with their documents read typed (io/model_sections.hpp): the sections read
/// these, never the JSON by key, so a renamed or mistyped key is the reader's DataError naming the file
/// and the key, not a "—" in the page.
struct Inputs : ReportInputs {
  io::ModelSections model_sections;
  io::GainsSections gains_sections;
};

/// HTML-escaped text (& < > ").
std::string escape(const std::string& s);
/// A number as the report prints it: %.*g, "—" when it does not exist, "∞" when infinite.
std::string num(double v, int digits = 4);
/// A figure in a table cell, in red when it misses its limit.
std::string limit_cell(double v, bool miss, int digits = 3);
/// v misses an upper limit (NaN misses a finite limit: a figure that does not exist cannot meet it).
inline bool exceeds(double v, double limit) { return std::isfinite(limit) && !(v <= limit); }
double median_interval(const std::vector<double>& t);
std::pair<double, double> range_of(const std::vector<double>& v);
/// One plot in its <figure> with a caption.
std::string figure(const Plot& plot, const std::string& caption);

/// The page body. Sections are numbered in the order they appear (a section whose keys are absent is
/// left out, and the numbers and the navigation bar follow).
struct Html {
  std::ostringstream s;
  std::vector<std::pair<std::string, std::string>> sections;  ///< (id, navigation label) in order
  void h2(const std::string& id, const std::string& title, const std::string& nav) {
    sections.emplace_back(id, nav);
    s << "<h2 id=\"" << id << "\">" << sections.size() << ". " << title << "</h2>\n";
  }
  void p(const std::string& text) { s << "<p>" << text << "</p>\n"; }
  void raw(const std::string& text) { s << text; }
};

std::string table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                  const std::string& css_class = "");

/// Whether the log's output is a velocity (model.json identification.output_kind "velocity").
bool velocity_output(const Inputs& in);
/// The unit of the logged output: the model's output unit, per time unit for a velocity log ("in" →
/// "in/s"; a unit already per time, "rad/s", stays).
std::string output_unit(const Inputs& in);
/// "angle" for an angular unit (rad, mrad, deg, degree(s), °, rev, revolution(s), rot, rotation(s),
/// turn(s), case-insensitive), "position" for any other (m, mm, in, counts, …).
std::string position_quantity(const std::string& unit);
/// The axis label of the logged output: "velocity [in/s]", "angle [rad]", "position [m]".
std::string output_label(const Inputs& in);
/// The axis label of a simulated position: "angle [rad]" or "position [m]".
std::string position_label(const io::Units& u);

std::string requirement_label(const std::string& name);
/// gains.json's spec, resolved on the model (a file without one: the controller's Ts).
TuneSpec spec_of(const Inputs& in);
Trajectory step_run(const PlantModel& plant, const PidGains& gains, const TuneSpec& spec, double duration,
                    bool with_disturbance);
/// The time span the step plots show [s].
double plot_span(const TuneSpec& spec, const std::optional<io::StepFigures>& metrics);

/// The "validation" paragraph of model.json (identify --validate, model_checks.cpp), "" when absent.
std::string validation_paragraph(const io::ModelSections& model, const std::string& output_unit);
/// The "model_choice" paragraph (identify --friction auto), "" when absent.
std::string model_choice_paragraph(const io::ModelSections& model);

// The sections, in page order.
void data_section(Html& h, const Inputs& in, const io::Units& u);
/// Part of the data section: model.json "sampling" (median, range, refresh period, gaps, histogram).
void sampling_table(Html& h, const Inputs& in, const io::Units& u);
void model_section(Html& h, const Inputs& in, const io::Units& u);
void controller_section(Html& h, const Inputs& in, const io::Units& u, const TuneSpec& spec);
/// gains.json "tracking" (a profile reference): the tracking error with and without feedforward.
void tracking_section(Html& h, const Inputs& in, const io::Units& u);
void actuator_section(Html& h, const Inputs& in, const io::Units& u, const TuneSpec& spec);
void tradeoff_section(Html& h, const Inputs& in, const io::Units& u);
void baselines_section(Html& h, const Inputs& in, const io::Units& u, const TuneSpec& spec);
void robustness_section(Html& h, const Inputs& in, const io::Units& u, const TuneSpec& spec);
void convergence_section(Html& h, const Inputs& in);

}  // namespace motortune::report::detail
