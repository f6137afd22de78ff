// The CLI writes only to the streams run_cli is given (issue #14: no command prints on std::cout or
// std::cerr itself), so it can be embedded and its output captured. In-process runs of run_cli.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "app.hpp"

namespace {

struct InProcessRun {
  int code = -1;
  std::string out, err;           // what run_cli's streams received
  std::string stray_out, stray_err;  // what reached std::cout / std::cerr meanwhile
};

InProcessRun run(std::vector<std::string> args) {
  args.insert(args.begin(), "motortune");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err, stray_out, stray_err;
  std::streambuf* const cout_buffer = std::cout.rdbuf(stray_out.rdbuf());
  std::streambuf* const cerr_buffer = std::cerr.rdbuf(stray_err.rdbuf());
  InProcessRun r;
  r.code = motortune::cli::run_cli(static_cast<int>(argv.size()), argv.data(), out, err);
  std::cout.rdbuf(cout_buffer);
  std::cerr.rdbuf(cerr_buffer);
  r.out = out.str();
  r.err = err.str();
  r.stray_out = stray_out.str();
  r.stray_err = stray_err.str();
  return r;
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("motortune_cli_streams_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

const std::string kStaircase = std::string(MOTORTUNE_SOURCE_DIR) + "/datasets/open_loop_staircase.csv";

TEST(CliStreams, DesignResultGoesToTheGivenOutStream) {
  const InProcessRun r = run({"design", "pd", "--K", "4.9", "--tau", "0.085", "--zeta", "0.6", "--wn", "15", "--json"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"kp\""), std::string::npos) << r.out;
  EXPECT_EQ(r.stray_out, "");
  EXPECT_EQ(r.stray_err, "");
}

TEST(CliStreams, SimulatedLogOnStdoutGoesToTheGivenOutStream) {
  const std::string model = std::string(MOTORTUNE_SOURCE_DIR) + "/datasets/lab_plant.model.json";
  const InProcessRun r = run({"simulate", "--model", model, "--sample-time", "0.01", "--duration", "0.1", "--input",
                              "step:amplitude=1,time=0", "-o", "-"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find('\n'), std::string::npos);
  EXPECT_EQ(r.stray_out, "");
  EXPECT_EQ(r.stray_err, "");
}

TEST(CliStreams, IdentifySummaryAndErrorsGoToTheGivenStreams) {
  const auto dir = scratch("identify");
  const InProcessRun ok = run({"identify", kStaircase, "--friction", "coulomb", "-o", (dir / "model.json").string()});
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(ok.out.find("identified ("), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("wrote "), std::string::npos) << ok.out;
  EXPECT_EQ(ok.stray_out, "");
  EXPECT_EQ(ok.stray_err, "");
  const InProcessRun bad = run({"identify", (dir / "missing.csv").string(), "-o", (dir / "m2.json").string()});
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("motortune: error: "), std::string::npos) << bad.err;
  EXPECT_EQ(bad.stray_out, "");
  EXPECT_EQ(bad.stray_err, "");
  std::filesystem::remove_all(dir);
}

TEST(CliStreams, TuneNotesAndSummaryGoToTheGivenStreams) {
  const auto dir = scratch("tune");
  const std::string model = std::string(MOTORTUNE_SOURCE_DIR) + "/datasets/lab_plant.model.json";
  // An impossible settling time: the infeasibility notes go to err, the summary to out, exit 3.
  const InProcessRun r = run({"tune", model, "--max-settling-time", "0.01", "--max-evaluations", "30", "-o",
                              (dir / "gains.json").string()});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("the spec cannot be met"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("wrote "), std::string::npos) << r.out;
  EXPECT_EQ(r.stray_out, "");
  EXPECT_EQ(r.stray_err, "");
  std::filesystem::remove_all(dir);
}

}  // namespace
