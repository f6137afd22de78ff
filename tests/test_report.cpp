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
  EXPECT_NE(model.find("<td>u_max (given)</td><td>12</td><td>given, not fitted</td>"), std::string::npos);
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

}  // namespace
}  // namespace motortune
