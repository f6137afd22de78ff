// The report module on its own: a model and gains without identify's or tune's extra keys (a hand-written
// plant and a `design` output) still give a complete, well-formed page, and the sections that need the
// missing keys are left out rather than invented.
#include "motortune/report/report.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "motortune/error.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/simulation.hpp"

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

TEST(Report, DocumentWithoutPlantIsADataError) {
  report::ReportInputs in = minimal_inputs();
  in.model.document = nlohmann::json::object();
  EXPECT_THROW(report::render_report(in), DataError);
}

}  // namespace
}  // namespace motortune
