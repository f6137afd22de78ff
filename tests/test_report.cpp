// The report module on its own: a model and gains without identify's or tune's extra keys (a hand-written
// plant and a `design` output) still give a complete, well-formed page, and the sections that need the
// missing keys are left out rather than invented. The newer keys (model.json "measurement", gains.json
// "notes", "uncertainty_set", "tradeoff", metrics.standstill) are added to those minimal documents one
// at a time, as tune and identify write them.
#include "motortune/report/report.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "motortune/error.hpp"
#include "motortune/identify.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/simulation.hpp"
#include "support/html.hpp"

namespace motortune {
namespace {

const std::filesystem::path kDatasets = std::filesystem::path(MOTORTUNE_SOURCE_DIR) / "datasets";

report::ReportInputs minimal_inputs() {
  report::ReportInputs in;
  in.model = io::read_model_file((kDatasets / "lab_plant.model.json").string());
  in.gains = io::read_gains_file((kDatasets / "gains" / "pd_z06_wn15.json").string());
  SimulationOptions options;
  options.duration = 2.0;
  const Trajectory t = simulate_open_loop(in.model.plant, make_staircase({2, -2, 4, -4}, 0.5), 0.001, options);
  Experiment e;
  e.source = "synthetic staircase";
  e.time = t.time;
  e.input = t.input;
  e.output = t.output;
  in.experiments = {e};
  in.log_files = {"synthetic"};
  // What the command line computes for the report (cli/report_analysis.hpp): the model's fit traces (the
  // hand-written model has no identification keys: the default options).
  evaluate_fit(in.model.plant, in.experiments, IdentifyOptions{}, &in.fit_traces);
  return in;
}

using nlohmann::json;

// The report prints numbers with %.Ng; the same formatting finds them in the HTML.
std::string g(double v, int digits) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

// One section of the page: from its <h2> to the next one (or the footer); "" when it is absent.
std::string section(const std::string& html, const std::string& id) {
  const std::size_t begin = html.find("<h2 id=\"" + id + "\"");
  if (begin == std::string::npos) return "";
  std::size_t end = html.find("<h2 ", begin + 1);
  if (end == std::string::npos) end = html.find("<p class=\"footer\"", begin);
  return html.substr(begin, end - begin);
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}


// What identify writes now: the sensor record, and the plant's counts from the detected quantum.
constexpr double kQuantum = 0.006135923151542575;  // 2π/1024 rad
constexpr double kNoise = 0.001;                   // [rad]
json measurement_record() {
  return {{"counts_per_unit", 1.0 / kQuantum},
          {"quantum", kQuantum},
          {"quantum_method", "all 8001 finite values lie on origin + n*q (2354 levels)"},
          {"noise_stddev", kNoise},
          {"noise_method", "the log's third differences, less the quantization's q/sqrt(12)"},
          {"refresh_period", nullptr},
          {"velocity_lag", nullptr}};
}

// A spec as tune writes it, with the measurement path and the unmodelled-dynamics set.
json tuned_spec(double max_input_noise) {
  return {{"format", "motortune.spec/1"}, {"step", 1.0},       {"max_overshoot", 5.0},
          {"max_settling_time", 0.3},     {"sample_time", 0.001}, {"noise_stddev", kNoise},
          {"counts_per_unit", nullptr},   {"noise_realizations", 3}, {"max_input_noise", max_input_noise},
          {"max_rail_fraction", 0.01},
          {"uncertainty", {{"K", 0.2}, {"tau", 0.2}, {"delay", 0.001}, {"lag", 0.001}}}};
}

json step_metrics(double overshoot, double settling, double sse) {
  return {{"overshoot", overshoot}, {"settling_time", settling}, {"steady_state_error", sse}, {"standstill", nullptr}};
}

TEST(Report, MinimalDocumentsGiveTheCoreSectionsOnly) {
  const std::string html = report::render_report(minimal_inputs());
  EXPECT_NE(html.find("id=\"data\""), std::string::npos);
  EXPECT_NE(html.find("id=\"model\""), std::string::npos);
  EXPECT_NE(html.find("id=\"controller\""), std::string::npos);
  EXPECT_NE(html.find("id=\"robustness\""), std::string::npos);
  EXPECT_EQ(html.find("id=\"baselines\""), std::string::npos);    // gains.json has no baselines
  EXPECT_EQ(html.find("id=\"convergence\""), std::string::npos);  // nor an optimizer history
  EXPECT_NE(html.find("kp 3.90306"), std::string::npos);           // the design's gain, %.6g
  EXPECT_EQ(html.rfind("</html>\n"), html.size() - 8);
}

TEST(Report, ReportIsDeterministic) {
  EXPECT_EQ(report::render_report(minimal_inputs()), report::render_report(minimal_inputs()));
}

TEST(Report, MeasurementTableShowsEachFigureWithItsMethod) {
  report::ReportInputs in = minimal_inputs();
  in.model.document["measurement"] = measurement_record();
  const std::string model = section(report::render_report(in), "model");
  EXPECT_NE(model.find(">" + g(kQuantum, 6) + " rad (" + g(1.0 / kQuantum, 6) + " counts/rad)<"), std::string::npos);
  EXPECT_NE(model.find("all 8001 finite values lie on origin + n*q (2354 levels)"), std::string::npos);
  EXPECT_NE(model.find(">" + g(kNoise, 4) + " rad<"), std::string::npos);
  EXPECT_NE(model.find("the log's third differences, less the quantization's q/sqrt(12)"), std::string::npos);
  EXPECT_EQ(count(model, ">not detected<"), 2u);  // refresh period and velocity lag are null
  // What the controller sees: noise and quantization error added in variance.
  EXPECT_NE(model.find(g(std::sqrt(kNoise * kNoise + kQuantum * kQuantum / 12), 4) + " rad"), std::string::npos);
  // A file without "given" (hand-written, or older): the saturation is given, no σ.
  EXPECT_NE(model.find("<td>u_max (saturation)</td><td>12</td><td><b>given</b></td><td>—</td>"), std::string::npos);
}

// identify --validate and --friction auto: the model section states the open-loop prediction beside
// the refitted fit, the whiteness verdict, and the friction model's candidates with the reason.
TEST(Report, ModelSectionGivesValidationAndTheFrictionChoice) {
  report::ReportInputs in = minimal_inputs();
  in.model.document["validation"] = {{"prediction_rmse", 0.00195},  {"prediction_nrmse_percent", 91.5},
                                     {"horizon", 1.0},              {"state_window", 0.085},
                                     {"fit_rmse", 0.000586},        {"fit_nrmse_percent", 97.7},
                                     {"lags", 20},                  {"outside_fraction", 0.85},
                                     {"ljung_box_q", 812.5},        {"p_value", 0.0},
                                     {"verdict", "residuals coloured: the model misses dynamics"}};
  in.model.document["model_choice"] = {
      {"chosen", "coulomb"},
      {"criterion", "bic"},
      {"reason", "coulomb has the lowest BIC"},
      {"candidates",
       {{{"friction", "none"}, {"rmse", 0.04}, {"bic", -38470.2}, {"prediction_rmse", nullptr}},
        {{"friction", "coulomb"}, {"rmse", 0.001}, {"bic", -82905.6}, {"prediction_rmse", nullptr}},
        {{"friction", "stiction"}, {"rmse", 0.001}, {"bic", -82896.9}, {"prediction_rmse", nullptr}}}}};
  const std::string model = section(report::render_report(in), "model");
  EXPECT_NE(model.find("open-loop prediction RMSE <b>0.00195 rad</b> (91.5 % fit) over 1 s"), std::string::npos);
  EXPECT_NE(model.find("fit RMSE 0.000586 rad (97.7 %)"), std::string::npos);
  EXPECT_NE(model.find("Ljung–Box Q 812.5 over 20 lags, p = 0, 85 % of the lags"), std::string::npos);
  EXPECT_NE(model.find("<b>residuals coloured: the model misses dynamics</b>"), std::string::npos);
  EXPECT_NE(model.find("Friction model: <b>coulomb</b>, chosen by BIC"), std::string::npos);
  EXPECT_NE(model.find("none: RMSE 0.04, BIC -38470.2; coulomb: RMSE 0.001, BIC -82905.6"), std::string::npos);
  EXPECT_NE(model.find("coulomb has the lowest BIC"), std::string::npos);
}

TEST(Report, ActuatorSectionGivesTheStandstillAndMovingFiguresAgainstTheLimit) {
  report::ReportInputs in = minimal_inputs();
  in.model.document["measurement"] = measurement_record();
  in.gains.document["spec"] = tuned_spec(0.1);
  in.gains.document["metrics"] = step_metrics(1.0, 0.2, 0.001);
  in.gains.document["metrics"]["standstill"] = {
      {"input_noise_predicted", 0.2345}, {"input_stddev", 0.0567}, {"input_total_variation", 12.5}, {"rail_fraction", 0.0}};
  const std::string html = report::render_report(in);
  const std::string actuator = section(html, "actuator");
  ASSERT_NE(actuator, "");
  EXPECT_LT(html.find("id=\"controller\""), html.find("id=\"actuator\""));
  EXPECT_EQ(count(actuator, "<figure class=\"plot\">"), 2u);  // standstill and ramp
  // The tuner's figures and the limit, as gains.json states them; the predicted σ misses the limit.
  EXPECT_NE(actuator.find("<b>0.2345 V</b> against the limit 0.1 V"), std::string::npos);
  EXPECT_NE(actuator.find("over the limit"), std::string::npos);
  EXPECT_NE(actuator.find("<span class=\"miss\">0.2345</span>"), std::string::npos);
  EXPECT_NE(actuator.find(">0.0567<"), std::string::npos);
  EXPECT_NE(actuator.find(">12.5<"), std::string::npos);
  EXPECT_NE(actuator.find("2 rad/s"), std::string::npos);  // the ramp speed it chose (< 20 % of K·u_max)
  // The report's own σ_u at standstill: the library's run with the identified sensor and seed 1, over the
  // hold (the second half of the step run, 3 s = 10 × the settling limit).
  SimulationOptions options;
  options.duration = 3.0;
  options.measurement.noise_stddev = kNoise;
  options.measurement.seed = 1;
  const Trajectory t = simulate_closed_loop(in.model.plant, in.gains.controller, make_step(1.0), options);
  const std::size_t n = 3000, hold = n / 2;
  ASSERT_GE(t.size(), n);
  double mean = 0.0, square = 0.0;
  for (std::size_t k = hold; k < n; ++k) mean += t.input[k] / static_cast<double>(n - hold);
  for (std::size_t k = hold; k < n; ++k) square += (t.input[k] - mean) * (t.input[k] - mean);
  const double sigma = std::sqrt(square / static_cast<double>(n - hold));
  ASSERT_GT(sigma, 0.0);  // the quantized, noisy sensor moves u
  EXPECT_NE(actuator.find(">" + g(sigma, 4) + "<"), std::string::npos) << g(sigma, 4);
  EXPECT_NE(actuator.find("0.1 V"), std::string::npos);
  // Within a looser limit: no miss marked on the prediction.
  in.gains.document["spec"] = tuned_spec(0.48);
  const std::string loose = section(report::render_report(in), "actuator");
  EXPECT_NE(loose.find("<b>0.2345 V</b> against the limit 0.48 V — <span class=\"ok\">within</span>"), std::string::npos);
}

TEST(Report, UncertaintySetTableListsEveryMemberAndMarksTheMisses) {
  report::ReportInputs in = minimal_inputs();
  in.gains.document["spec"] = tuned_spec(0.48);
  in.gains.document["metrics"] = step_metrics(1.0, 0.2, 0.001);
  const auto member = [](const std::string& name, double K, double tau, double overshoot, double settling,
                         const std::vector<std::string>& missed) {
    return json{{"name", name},         {"K", K},
                {"tau", tau},           {"delay", 0.001},
                {"actuator_lag", 0.001}, {"metrics", step_metrics(overshoot, settling, 0.002)},
                {"satisfied", missed.empty()}, {"missed", missed}};
  };
  in.gains.document["uncertainty_set"] = json::array({member("model + delay + lag", 4.9, 0.085, 2.0, 0.21, {}),
                                                      member("K -, tau - + delay + lag", 3.92, 0.068, 1.5, 0.25, {}),
                                                      member("K +, tau + + delay + lag", 5.88, 0.102, 7.25, 0.4,
                                                             {"overshoot", "settling_time"})});
  const std::string robustness = section(report::render_report(in), "robustness");
  for (const char* name : {"model + delay + lag", "K -, tau - + delay + lag", "K +, tau + + delay + lag"})
    EXPECT_NE(robustness.find("<td>" + std::string(name) + "</td>"), std::string::npos) << name;
  EXPECT_NE(robustness.find("<td><b>nominal model</b></td>"), std::string::npos);  // the tuned plant first
  EXPECT_EQ(count(robustness, "<span class=\"miss\">missed: overshoot, settling time</span>"), 1u);
  EXPECT_NE(robustness.find("<span class=\"miss\">7.25</span>"), std::string::npos);  // over the 5 % limit
  EXPECT_NE(robustness.find("<span class=\"miss\">0.4</span>"), std::string::npos);   // over the 0.3 s limit
  EXPECT_EQ(robustness.find("<span class=\"miss\">2</span>"), std::string::npos);     // within: not marked
  EXPECT_EQ(count(robustness, "<span class=\"ok\">met</span>"), 3u);                  // nominal + two members
  EXPECT_NE(robustness.find("K and τ ±20 % / ±20 %"), std::string::npos);
}

TEST(Report, TunerNotesAppearFirstInTheControllerSection) {
  report::ReportInputs in = minimal_inputs();
  const std::string note = "kp is at the upper bound of its search range (46.9 V/rad): the noise limit binds";
  in.gains.document["notes"] = json::array({note});
  const std::string controller = section(report::render_report(in), "controller");
  const std::size_t at = controller.find("<div class=\"notes\">");
  ASSERT_NE(at, std::string::npos);
  EXPECT_NE(controller.find("<li>" + note + "</li>", at), std::string::npos);
  EXPECT_LT(at, controller.find("<table"));  // before the gains
  in.gains.document["notes"] = json::array();
  EXPECT_EQ(report::render_report(in).find("class=\"notes\""), std::string::npos);
}

TEST(Report, TradeoffFrontIsShownOnlyWhenGiven) {
  report::ReportInputs in = minimal_inputs();
  EXPECT_EQ(report::render_report(in).find("id=\"tradeoff\""), std::string::npos);
  in.gains.document["tradeoff"] = json::array();
  EXPECT_EQ(report::render_report(in).find("id=\"tradeoff\""), std::string::npos);
  const auto point = [](double limit, double kp, double settling, double noise, bool satisfied, bool chosen) {
    return json{{"max_input_noise", limit}, {"satisfied", satisfied}, {"kp", kp},         {"ki", 1.5},
                {"kd", 0.25},               {"Tf", 0.004},            {"settling_time", settling},
                {"overshoot", 0.5},         {"input_noise", noise},   {"ms", 1.55},       {"chosen", chosen}};
  };
  in.gains.document["tradeoff"] = json::array({point(0.12, 4.81, 0.394, 0.0221, true, false),
                                               point(0.24, 18.1, 0.177, 0.182, true, false),
                                               point(0.48, 29.1, 0.146, 0.337, true, true),
                                               point(0.96, 45.6, 0.0998, 0.6, false, false)});
  const std::string html = report::render_report(in);
  const std::string front = section(html, "tradeoff");
  ASSERT_NE(front, "");
  EXPECT_NE(html.find("<a href=\"#tradeoff\">"), std::string::npos);
  EXPECT_EQ(count(front, "<figure class=\"plot\">"), 1u);
  EXPECT_EQ(count(front, "<circle "), 4u + 3u);  // one marker per point, plus three legend entries
  EXPECT_NE(front.find("chosen (limit 0.48 V)"), std::string::npos);
  for (const char* kp : {">4.81<", ">18.1<", ">29.1<", ">45.6<"}) EXPECT_NE(front.find(kp), std::string::npos) << kp;
  EXPECT_EQ(count(front, "◀ chosen"), 1u);
  EXPECT_EQ(count(front, "<span class=\"miss\">no</span>"), 1u);
  EXPECT_NE(front.find("--max-input-noise L"), std::string::npos);
  EXPECT_EQ(testing::well_formed(html), "");
}

TEST(Report, OldDocumentsWithoutTheNewKeysStillRender) {
  // lab_plant.model.json has no "measurement"; the design's gains.json no spec, metrics, notes, set or front.
  const std::string html = report::render_report(minimal_inputs());
  EXPECT_EQ(testing::well_formed(html), "");
  EXPECT_NE(section(html, "model").find("no <code>measurement</code> record"), std::string::npos);
  const std::string actuator = section(html, "actuator");
  EXPECT_EQ(count(actuator, "<figure class=\"plot\">"), 2u);  // the re-simulations need only the model and gains
  EXPECT_NE(actuator.find("has no standstill figures"), std::string::npos);
  EXPECT_NE(actuator.find("not in gains.json"), std::string::npos);  // no limit to quote
  EXPECT_EQ(html.find("class=\"notes\""), std::string::npos);
  EXPECT_EQ(html.find("Uncertainty set"), std::string::npos);
  EXPECT_EQ(html.find("id=\"tradeoff\""), std::string::npos);
  // An older tune output: a spec without the measurement keys, metrics without "standstill".
  report::ReportInputs older = minimal_inputs();
  older.gains.document["spec"] = {{"format", "motortune.spec/1"}, {"step", 1.0}, {"max_overshoot", 5.0}};
  older.gains.document["metrics"] = {{"overshoot", 1.0}, {"settling_time", 0.2}, {"steady_state_error", 0.001}};
  const std::string old_tune = report::render_report(older);
  EXPECT_EQ(testing::well_formed(old_tune), "");
  EXPECT_NE(section(old_tune, "actuator").find("has no standstill figures"), std::string::npos);
}

TEST(Report, SectionsAreNumberedAndListedAsTheyAppear) {
  const std::string html = report::render_report(minimal_inputs());
  EXPECT_NE(html.find(">4. What the actuator will see</h2>"), std::string::npos);
  EXPECT_NE(html.find(">5. Robustness</h2>"), std::string::npos);  // no baselines, no trade-off
  EXPECT_NE(html.find("<a href=\"#actuator\">"), std::string::npos);
  EXPECT_EQ(html.find("<a href=\"#baselines\">"), std::string::npos);
  EXPECT_EQ(html.find("<a href=\"#convergence\">"), std::string::npos);
}

TEST(Report, DocumentWithoutPlantIsADataError) {
  report::ReportInputs in = minimal_inputs();
  in.model.document = nlohmann::json::object();
  EXPECT_THROW(report::render_report(in), DataError);
}

// --- issue 15's report items and issue 13's tracking plot ------------------------------------------

// The model document re-read as report's caller reads it (read_model_file), after a test edited it.
void reparse(report::ReportInputs& in) { in.model = io::parse_model_json(in.model.document.dump(), "model.json"); }

// The bold title lines of every plot, with the width of the plot's viewBox.
struct Title {
  double width = 0.0, x = 0.0;
  std::string text;
};
std::vector<Title> titles(const std::string& html) {
  std::vector<Title> out;
  const std::string svg_start = "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 ";
  for (std::size_t at = html.find(svg_start); at != std::string::npos; at = html.find(svg_start, at + 1)) {
    const double width = std::stod(html.substr(at + svg_start.size()));
    const std::size_t end = std::min(html.size(), html.find("<figcaption>", at));
    const std::string svg = html.substr(at, end - at);
    const std::string bold = " font-weight=\"bold\">";
    for (std::size_t b = svg.find(bold); b != std::string::npos; b = svg.find(bold, b + 1)) {
      const std::size_t open = svg.rfind("<text x=\"", b);
      const double x = std::stod(svg.substr(open + 9));
      const std::size_t text_end = svg.find("</text>", b);
      out.push_back({width, x, svg.substr(b + bold.size(), text_end - b - bold.size())});
    }
  }
  return out;
}

std::size_t code_points(const std::string& s) {
  return static_cast<std::size_t>(std::count_if(s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

TEST(Report, LongLogPathTitlesStayInsideTheirPlotsAndKeepTheFileName) {
  report::ReportInputs in = minimal_inputs();
  std::string path = "/home/robot/experiments/2026-12-21/bench-3/motor-left/";
  while (path.size() < 120 - 16) path += "nested/";
  path.resize(120 - 16);
  path += "/run_42_step.csv";
  ASSERT_EQ(path.size(), 120u);
  in.experiments[0].source = path;
  in.fit_traces[0].source = path;  // the traces the caller computed are named after their experiment
  const std::string html = report::render_report(in);
  const std::vector<Title> all = titles(html);
  ASSERT_GE(all.size(), 6u);
  // Bold 14 px sans-serif: at most 0.6 em per character on average; each centred line inside the viewBox.
  for (const Title& t : all) {
    const double half = 0.5 * 0.6 * 14.0 * static_cast<double>(code_points(t.text));
    EXPECT_GE(t.x - half, 0.0) << t.text;
    EXPECT_LE(t.x + half, t.width) << t.text;
  }
  std::size_t with_file_name = 0;
  for (const Title& t : all) with_file_name += t.text.find("run_42_step.csv") != std::string::npos;
  EXPECT_EQ(with_file_name, 2u) << "the measured-vs-model and the residual plot of the one experiment";
}

TEST(Report, FitWindowIsShadedInTheTimePlotsAndTheWholeLogStillPlotted) {
  report::ReportInputs in = minimal_inputs();
  EXPECT_EQ(section(report::render_report(in), "model").find("class=\"xband\""), std::string::npos);
  in.model.document["fit_window"] = {{"start", 0.5}, {"end", 1.25}};
  reparse(in);
  ASSERT_EQ(in.model.fit_window_start, 0.5);
  const std::string model = section(report::render_report(in), "model");
  EXPECT_EQ(count(model, "class=\"xband\""), 2u);  // measured vs model, residual
  EXPECT_EQ(count(model, ">fit window</text>"), 2u);
  EXPECT_NE(model.find("Fit window: 0.5 s to 1.25 s"), std::string::npos);
  // The band covers 0.75 s of the 2 s log, and the measured trace still spans the frame.
  const std::size_t band = model.find("class=\"xband\"");
  const std::string rect = model.substr(model.rfind("<rect", band), band - model.rfind("<rect", band));
  const std::size_t frame_at = model.find("class=\"frame\"");
  const std::string frame = model.substr(model.rfind("<rect", frame_at), frame_at - model.rfind("<rect", frame_at));
  const auto attr = [](const std::string& e, const std::string& name) {
    const std::size_t a = e.find(" " + name + "=\"");
    return a == std::string::npos ? std::nan("") : std::stod(e.substr(a + name.size() + 3));
  };
  EXPECT_NEAR(attr(rect, "width") / attr(frame, "width"), 0.75 / 2.0, 0.002);
  EXPECT_NEAR((attr(rect, "x") - attr(frame, "x")) / attr(frame, "width"), 0.5 / 2.0, 0.002);
  // One open side: from the log's start.
  in.model.document["fit_window"] = {{"start", nullptr}, {"end", 1.0}};
  reparse(in);
  EXPECT_NE(section(report::render_report(in), "model").find("Fit window: the log's start to 1 s"), std::string::npos);
}

TEST(Report, VelocityLogsArePerSecondAndMetreOutputsArePositions) {
  report::ReportInputs in = minimal_inputs();
  in.model.document["identification"] = {{"output_kind", "velocity"}, {"friction", "coulomb"}};
  in.model.document["units"] = {{"input", "V"}, {"output", "in"}, {"time", "s"}};
  in.model.document["fit"] = {{"rmse", 0.0125}, {"nrmse_fit_percent", 97.5}, {"samples", 2001}, {"segments", 4}, {"horizon", 0.5}};
  reparse(in);
  std::string html = report::render_report(in);
  const std::string model = section(html, "model");
  EXPECT_NE(model.find(">velocity [in/s]</text>"), std::string::npos) << "the fit plot's y axis";
  EXPECT_NE(model.find(">measured − model [in/s]</text>"), std::string::npos);
  EXPECT_NE(model.find("RMSE 0.0125 in/s,"), std::string::npos);
  EXPECT_EQ(model.find("output [in]"), std::string::npos);
  EXPECT_NE(section(html, "data").find("<th>output: velocity [in/s]</th>"), std::string::npos);
  // A unit that is already per second stays as it is.
  in.model.document["units"]["output"] = "rad/s";
  reparse(in);
  EXPECT_NE(section(report::render_report(in), "model").find(">velocity [rad/s]</text>"), std::string::npos);
  // A position in metres: the step plots say position; radians stay an angle.
  report::ReportInputs metres = minimal_inputs();
  metres.model.document["units"] = {{"input", "V"}, {"output", "m"}, {"time", "s"}};
  reparse(metres);
  html = report::render_report(metres);
  EXPECT_EQ(html.find("angle [m]"), std::string::npos);
  EXPECT_NE(section(html, "controller").find(">position [m]</text>"), std::string::npos);
  EXPECT_NE(section(html, "model").find(">position [m]</text>"), std::string::npos);
  const std::string radians = report::render_report(minimal_inputs());
  EXPECT_NE(section(radians, "controller").find(">angle [rad]</text>"), std::string::npos);
  EXPECT_EQ(radians.find("position [rad]"), std::string::npos);
}

TEST(Report, GivenParametersHaveNoSigmaAndFittedOnesDo) {
  report::ReportInputs in = minimal_inputs();
  in.model.document["stddev"] = {{"K", 0.02}, {"tau", 0.0004}, {"coulomb", 0.003}, {"offset", 0.001}};
  in.model.document["given"] = {"u_max", "delay"};
  in.model.document["identification"] = {{"output_kind", "position"}, {"friction", "coulomb"}};
  reparse(in);
  ASSERT_EQ(in.model.given.size(), 2u);
  const std::string model = section(report::render_report(in), "model");
  const std::string K = g(in.model.plant.K, 6), delay = g(in.model.plant.delay, 6);
  EXPECT_NE(model.find("<td>K (velocity gain)</td><td>" + K + "</td><td>fitted</td><td>± 0.02</td>"), std::string::npos);
  EXPECT_NE(model.find("<td>input delay</td><td>" + delay + "</td><td><b>given</b></td><td>—</td><td>—</td>"), std::string::npos);
  EXPECT_NE(model.find("<td>u_max (saturation)</td><td>12</td><td><b>given</b></td><td>—</td>"), std::string::npos);
  EXPECT_NE(model.find("<td>Vs (static friction)</td><td>" + g(in.model.plant.static_friction, 6) + "</td><td>= Vc (no separate static friction)</td>"),
            std::string::npos);
  EXPECT_EQ(count(model, "<td><b>given</b></td>"), 2u);
  EXPECT_EQ(count(model, "<td>fitted</td>"), 4u);  // K, tau, coulomb, offset (the Coulomb model's Vs is Vc)
  // The delay searched (not given): fitted, without a σ.
  in.model.document["given"] = {"u_max"};
  reparse(in);
  EXPECT_NE(section(report::render_report(in), "model").find("<td>input delay</td><td>" + delay + "</td><td>fitted (searched on a grid, no σ)</td><td>—</td>"),
            std::string::npos);
}

TEST(Report, SamplingIsDescribedWithMedianRangeRefreshGapsAndAHistogram) {
  report::ReportInputs in = minimal_inputs();
  EXPECT_EQ(section(report::render_report(in), "data").find("<g class=\"bars\""), std::string::npos);  // no "sampling"
  // An Arduino-like log: 0.23 ms at rest, 7–15 ms at speed, a 20 ms refresh, 3 gaps.
  std::vector<double> edges;
  for (int i = 0; i <= 12; ++i) edges.push_back(0.23e-3 * std::pow(15.0 / 0.23, i / 12.0));
  const std::vector<int> counts = {400, 120, 30, 0, 0, 0, 5, 10, 40, 80, 150, 60};
  in.model.document["sampling"] = {{"rows", 900},          {"fitted_samples", 700}, {"median_interval", 0.0004},
                                   {"min_interval", 0.23e-3}, {"max_interval", 0.015},
                                   {"histogram", {{"edges", edges}, {"counts", counts}}},
                                   {"gap_threshold", 0.17}, {"gaps", 3}, {"refresh_period", 0.02}};
  const std::string data = section(report::render_report(in), "data");
  EXPECT_NE(data.find("<td>median interval</td><td>0.4 ms (2500 Hz)</td>"), std::string::npos);
  EXPECT_NE(data.find("<td>0.23 ms – 15 ms (non-uniform)</td>"), std::string::npos);
  EXPECT_NE(data.find("<td>held samples: refresh period</td><td>20 ms</td>"), std::string::npos);
  EXPECT_NE(data.find("<td>gaps (intervals over 170 ms)</td><td>3 (each starts a new shooting segment)</td>"), std::string::npos);
  EXPECT_NE(data.find("<td>900 rows, 700 fresh samples fitted</td>"), std::string::npos);
  const std::size_t bars = data.find("<g class=\"bars\"");
  ASSERT_NE(bars, std::string::npos);
  EXPECT_EQ(count(data.substr(bars, data.find("</g>", bars) - bars), "<rect"), 12u);
  EXPECT_NE(data.find("Row intervals: 895 intervals in 12 log-spaced bins"), std::string::npos);
  EXPECT_EQ(testing::well_formed(report::render_report(in)), "");
  // A mistyped section is a DataError naming it, not a silent blank.
  in.model.document["sampling"]["gaps"] = "three";
  EXPECT_THROW(report::render_report(in), DataError);
}

json tracking_gains(const std::vector<double>& with, const std::vector<double>& without) {
  std::vector<double> time;
  for (std::size_t k = 0; k < with.size(); ++k) time.push_back(0.01 * static_cast<double>(k));
  double w = 0, wo = 0;
  for (std::size_t k = 0; k < with.size() && time[k] <= 0.05 + 1e-9; ++k) {
    w = std::max(w, std::fabs(with[k]));
    wo = std::max(wo, std::fabs(without[k]));
  }
  return {{"reference", {{"kind", "trapezoid"}, {"distance", 2.0}, {"velocity", 20.0}, {"acceleration", 400.0},
                         {"duration", 0.05}, {"max_tracking_error", 0.02}}},
          {"tracking", {{"feedforward", true}, {"convention", "u = PID + kG + kS*sign(v_ref) + kV*v_ref + kA*a_ref"},
                        {"kS", 0.3}, {"kV", 0.204}, {"kA", 0.0173}, {"kG", 0.0},
                        {"max_error_feedforward", w}, {"max_error_feedback_only", wo},
                        {"time", time}, {"error_feedforward", with}, {"error_feedback_only", without}}}};
}

TEST(Report, TrackingErrorIsPlottedWithAndWithoutFeedforward) {
  report::ReportInputs in = minimal_inputs();
  EXPECT_EQ(report::render_report(in).find("id=\"tracking\""), std::string::npos);  // a step tuning
  const json extra = tracking_gains({0.0, 0.004, 0.006, 0.005, 0.003, 0.001, 0.0005, 0.0},
                                    {0.0, 0.08, 0.2, 0.27, 0.12, -0.13, -0.05, -0.01});
  in.gains.document["reference"] = extra["reference"];
  in.gains.document["tracking"] = extra["tracking"];
  const std::string html = report::render_report(in);
  EXPECT_EQ(testing::well_formed(html), "");
  const std::string tracking = section(html, "tracking");
  ASSERT_NE(tracking, "");
  EXPECT_LT(html.find("id=\"controller\""), html.find("id=\"tracking\""));
  EXPECT_EQ(count(tracking, "<figure class=\"plot\">"), 1u);
  EXPECT_NE(tracking.find("<title>with feedforward</title>"), std::string::npos);
  EXPECT_NE(tracking.find("<title>feedback only</title>"), std::string::npos);
  EXPECT_NE(tracking.find(">end of the move</text>"), std::string::npos);
  // Both largest errors during the move (t ≤ 0.05 s), the one over the 0.02 limit in red, and their ratio.
  EXPECT_NE(tracking.find("<td>with feedforward</td><td>0.006</td><td>0.006</td><td>0.02</td>"), std::string::npos);
  EXPECT_NE(tracking.find("<td>feedback only</td><td><span class=\"miss\">0.27</span></td><td>0.27</td>"), std::string::npos);
  EXPECT_NE(tracking.find("<td>ratio with / without</td><td>" + g(0.006 / 0.27, 3) + "</td>"), std::string::npos);
  // Arrays of different lengths (a damaged file) leave the section out rather than plot a mismatch.
  in.gains.document["tracking"]["error_feedback_only"] = json::array({0.0});
  EXPECT_EQ(report::render_report(in).find("id=\"tracking\""), std::string::npos);
}

}  // namespace
}  // namespace motortune
