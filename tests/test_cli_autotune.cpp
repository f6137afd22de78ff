// `motortune autotune` and `motortune report`: the three files, a well-formed self-contained report
// whose figures are the JSON files' figures, a browser screenshot that shows the plots, bad arguments.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <vector>

#include <nlohmann/json.hpp>

#include "motortune/io/json_files.hpp"
#include "motortune/metrics.hpp"
#include "motortune/simulation.hpp"
#include "support/cli_run.hpp"
#include "support/html.hpp"
#include "support/png.hpp"

namespace motortune {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::run_cli;
using testing::slurp;

const fs::path kDatasets = fs::path(MOTORTUNE_SOURCE_DIR) / "datasets";

std::string sh_quote(const fs::path& p) { return "'" + p.string() + "'"; }

// The report prints numbers with %.Ng; the same formatting finds them in the HTML.
std::string g(double v, int digits) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}


std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// One autotune run shared by the tests of this program (it is the expensive part).
class Autotune : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = testing::scratch_dir("autotune") / "run";
    fs::remove_all(dir_);
    run_ = run_cli("autotune " + sh_quote(kDatasets / "open_loop_staircase.csv") + " --validate " +
                   sh_quote(kDatasets / "pd_z06_wn15.csv") + " --u-max 12 --max-overshoot 3 --max-settling-time 0.3 --out " + sh_quote(dir_) + " --quiet");
  }
  static fs::path dir_;
  static testing::CliRun run_;
};
fs::path Autotune::dir_;
testing::CliRun Autotune::run_;

TEST_F(Autotune, WritesModelGainsAndReport) {
  ASSERT_EQ(run_.exit_code, 0) << run_.err;
  for (const char* name : {"model.json", "gains.json", "report.html"}) EXPECT_TRUE(fs::exists(dir_ / name)) << name;
  const json model = json::parse(slurp(dir_ / "model.json"));
  EXPECT_EQ(model["format"], "motortune.model/1");
  // The bundled staircase was simulated with K 4.9, τ 0.085, Vc 0.3 (datasets/README.md).
  EXPECT_NEAR(model["plant"]["K"].get<double>(), 4.9, 0.049);
  EXPECT_NEAR(model["plant"]["tau"].get<double>(), 0.085, 0.00085);
  const json gains = json::parse(slurp(dir_ / "gains.json"));
  EXPECT_EQ(gains["format"], "motortune.gains/1");
  EXPECT_TRUE(gains["satisfied"].get<bool>());
}

// The quickstart's gains on the plant that made the log, with the log's own sensor (2 mrad of noise
// before the 1024-line encoder, datasets/README.md) and seeds the tuner never saw: the standstill
// voltage noise stays under the tuner's limit (4 % of 12 V), and the measurement was identified.
TEST_F(Autotune, QuickstartGainsMeetTheVoltageNoiseLimitOnTheTruePlantWithTheLogsNoise) {
  ASSERT_EQ(run_.exit_code, 0) << run_.err;
  const json model = json::parse(slurp(dir_ / "model.json"));
  const io::ModelDocument truth = io::read_model_file((kDatasets / "lab_plant.model.json").string());
  ASSERT_TRUE(model.contains("measurement"));
  constexpr double kQuantumTolerance = 0.005;  // the detector's ±0.5 %
  EXPECT_NEAR(model["measurement"]["counts_per_unit"].get<double>() / truth.plant.counts_per_unit, 1.0,
              kQuantumTolerance);
  constexpr double kLogNoise = 0.002;  // [rad], datasets/README.md
  EXPECT_NEAR(model["measurement"]["noise_stddev"].get<double>() / kLogNoise, 1.0, 0.2);
  const json gains_json = json::parse(slurp(dir_ / "gains.json"));
  const double limit = gains_json["spec"]["max_input_noise"].get<double>();
  EXPECT_DOUBLE_EQ(limit, 0.48);
  const io::GainsDocument gains = io::read_gains_file((dir_ / "gains.json").string());
  double worst = 0.0;
  for (std::uint64_t seed = 101; seed <= 105; ++seed) {
    SimulationOptions options;
    options.duration = 3.0;
    options.measurement.noise_stddev = kLogNoise;
    options.measurement.seed = seed;
    const Trajectory t = simulate_closed_loop(truth.plant, gains.controller, make_step(1.0), options);
    const StepMetrics m = step_metrics(t.time, t.reference, t.position, t.input);
    EXPECT_LE(m.overshoot_percent, 3.0 + 2.0);  // the issue's allowance on a plant that is not the model
    EXPECT_LE(m.settling_time, 0.3);
    worst = std::max(worst, m.hold_input_stddev);
  }
  EXPECT_LE(worst, limit) << "re-simulated standstill sigma of u " << worst << " V";
  const double predicted = gains_json["metrics"]["standstill"]["input_noise_predicted"].get<double>();
  EXPECT_LE(predicted, limit);
}

TEST_F(Autotune, ReportIsWellFormedWithOneInlineSvgPerPlotAndLoadsNothing) {
  ASSERT_EQ(run_.exit_code, 0) << run_.err;
  const std::string html = slurp(dir_ / "report.html");
  ASSERT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(testing::well_formed(html), "");
  const std::size_t figures = count(html, "<figure class=\"plot\">");
  EXPECT_GE(figures, 8u);  // fit, residual, step, input, baselines, |L|, arg L, convergence
  EXPECT_EQ(count(html, "<svg xmlns="), figures);
  // Nothing fetched: the only URL is the SVG namespace name, which browsers never load.
  const std::regex url(R"((https?:)?//[A-Za-z0-9.-]+\.[A-Za-z]{2,})");
  for (std::sregex_iterator it(html.begin(), html.end(), url), end; it != end; ++it)
    EXPECT_EQ(it->str(), "http://www.w3.org") << "external reference";
  for (const char* loader : {"<script", "<link", "<img", "<iframe", " src=", "url(", "@import"})
    EXPECT_EQ(html.find(loader), std::string::npos) << loader;
}

TEST_F(Autotune, ReportFiguresAreTheJsonFiguresExactly) {
  ASSERT_EQ(run_.exit_code, 0) << run_.err;
  const std::string html = slurp(dir_ / "report.html");
  const json model = json::parse(slurp(dir_ / "model.json"));
  const json gains = json::parse(slurp(dir_ / "gains.json"));
  for (const char* key : {"K", "tau", "coulomb", "offset"})
    EXPECT_NE(html.find(">" + g(model["plant"][key].get<double>(), 6) + "<"), std::string::npos) << key;
  for (const char* key : {"K", "tau", "coulomb"})
    EXPECT_NE(html.find("± " + g(model["stddev"][key].get<double>(), 2)), std::string::npos) << key;
  EXPECT_NE(html.find(g(model["fit"]["nrmse_fit_percent"].get<double>(), 4) + " %"), std::string::npos);
  // --validate passed through: the held-out closed-loop log's open-loop prediction and whiteness.
  const json& v = model["validation"];
  ASSERT_TRUE(v.is_object());
  EXPECT_NE(html.find("prediction RMSE <b>" + g(v["prediction_rmse"].get<double>(), 4)), std::string::npos);
  EXPECT_NE(html.find("Ljung–Box Q " + g(v["ljung_box_q"].get<double>(), 4)), std::string::npos);
  EXPECT_NE(html.find(v["verdict"].get<std::string>()), std::string::npos);
  for (const char* key : {"kp", "ki", "kd"})
    EXPECT_NE(html.find(std::string(key) + " " + g(gains["controller"][key].get<double>(), 6)), std::string::npos) << key;
  for (const auto& r : gains["requirements"])
    EXPECT_NE(html.find(">" + g(r["achieved"].get<double>(), 4) + " "), std::string::npos) << r["name"];
  for (const auto& b : gains["baselines"])
    EXPECT_NE(html.find(">" + g(b["kp"].get<double>(), 4) + "<"), std::string::npos) << b["name"];
}

// Headless Chromium renders the report; the screenshot must not be blank and must show plot lines in
// the tuned controller's colour (#0072B2).
TEST_F(Autotune, BrowserScreenshotShowsThePlots) {
  ASSERT_EQ(run_.exit_code, 0) << run_.err;
  const char* chromium = "/usr/bin/chromium";
  if (!fs::exists(chromium)) GTEST_SKIP() << "chromium is not installed (scripts/install_deps.sh --with-browser)";
  const fs::path shot = dir_ / "screenshot.png";
  const fs::path profile = dir_ / "chromium-profile";
  const std::string command = std::string(chromium) +
                              " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                              "--disable-background-networking --disable-component-update --disable-sync "
                              "--user-data-dir=" + sh_quote(profile) + " --window-size=1280,6000 --screenshot=" +
                              sh_quote(shot) + " " + sh_quote("file://" + (dir_ / "report.html").string()) +
                              " >/dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0);
  const testing::Image image = testing::decode_png(slurp(shot));
  ASSERT_TRUE(image.ok) << image.error;
  std::size_t ink = 0, tuned_blue = 0;
  for (std::size_t i = 0; i + 2 < image.pixels.size(); i += static_cast<std::size_t>(image.channels)) {
    const int r = image.pixels[i], gr = image.pixels[i + 1], b = image.pixels[i + 2];
    if (r < 200 || gr < 200 || b < 200) ++ink;
    if (std::abs(r - 0x00) < 40 && std::abs(gr - 0x72) < 40 && std::abs(b - 0xB2) < 40) ++tuned_blue;
  }
  const double pixels = static_cast<double>(image.width) * image.height;
  EXPECT_GT(static_cast<double>(ink) / pixels, 0.02) << "the page looks blank";
  EXPECT_GT(tuned_blue, 2000u) << "no plot lines in the tuned controller's colour";
}

TEST(Report, MissingLogIsADataErrorAndWritesNothing) {
  const fs::path dir = testing::scratch_dir("report_errors");
  const fs::path out = dir / "r.html";
  const auto r = run_cli("report --log " + sh_quote(dir / "nope.csv") + " --model " +
                         sh_quote(kDatasets / "lab_plant.model.json") + " --gains " +
                         sh_quote(kDatasets / "gains" / "pd_z06_wn15.json") + " -o " + sh_quote(out));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("nope.csv"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Report, GainsFileGivenAsModelIsRejected) {
  const fs::path dir = testing::scratch_dir("report_errors");
  const fs::path out = dir / "r.html";
  const auto r = run_cli("report --log " + sh_quote(kDatasets / "pd_z06_wn15.csv") + " --model " +
                         sh_quote(kDatasets / "gains" / "pd_z06_wn15.json") + " --gains " +
                         sh_quote(kDatasets / "gains" / "pd_z06_wn15.json") + " -o " + sh_quote(out));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("motortune.model/1"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Report, ModelFileGivenAsGainsIsRejected) {
  const fs::path dir = testing::scratch_dir("report_errors");
  const fs::path out = dir / "r.html";
  const auto r = run_cli("report --log " + sh_quote(kDatasets / "pd_z06_wn15.csv") + " --model " +
                         sh_quote(kDatasets / "lab_plant.model.json") + " --gains " +
                         sh_quote(kDatasets / "lab_plant.model.json") + " -o " + sh_quote(out));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("motortune.gains/1"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(AutotuneArguments, MissingLogWritesNoOutputFolder) {
  const fs::path dir = testing::scratch_dir("autotune_errors") / "out";
  fs::remove_all(dir);
  const auto r = run_cli("autotune " + sh_quote(dir.parent_path() / "nope.csv") + " --out " + sh_quote(dir) + " -q");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_FALSE(fs::exists(dir / "model.json"));
  EXPECT_FALSE(fs::exists(dir / "report.html"));
}

TEST(AutotuneArguments, ClashingOptionNamesAreRenamed) {
  const auto r = run_cli("autotune --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* name : {"--fit-horizon", "--step-horizon", "--controller-sample-time", "--sample-time", "--u-max"})
    EXPECT_NE(r.out.find(name), std::string::npos) << name;
}

}  // namespace
}  // namespace motortune

namespace motortune {
namespace {

// With --robust the report shows the responses over the sampled plants and the fraction meeting the spec,
// which is the gains file's figure.
TEST(AutotuneRobust, ReportShowsTheSpreadOverSampledPlants) {
  const fs::path dir = testing::scratch_dir("autotune_robust") / "run";
  fs::remove_all(dir);
  const auto r = run_cli("autotune " + sh_quote(kDatasets / "open_loop_staircase.csv") +
                         " --u-max 12 --max-overshoot 3 --max-settling-time 0.3 --robust 6 --out " + sh_quote(dir) +
                         " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = slurp(dir / "report.html");
  const json gains = json::parse(slurp(dir / "gains.json"));
  EXPECT_EQ(gains["robust"]["plants"].get<int>(), 6);
  EXPECT_NE(html.find("Step responses over 6 plants"), std::string::npos);
  EXPECT_NE(html.find(g(100 * gains["robust"]["fraction_satisfied"].get<double>(), 3) + " % of the sampled plants"),
            std::string::npos);
}

}  // namespace
}  // namespace motortune

namespace motortune {
namespace {

// An --out path the system refuses (here longer than NAME_MAX) is a usage error naming --out (found while
// writing the CLI fuzz target: it was "internal error: filesystem error: status: File name too long", exit 1).
TEST(AutotuneArguments, OutFolderTheSystemRefusesIsAUsageError) {
  const std::string too_long(5000, 'a');
  const auto r = run_cli("autotune " + sh_quote(kDatasets / "pd_z08_wn10.csv") + " --out " + too_long + " -q");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--out: cannot use"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace motortune
