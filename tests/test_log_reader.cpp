// Tests of io::read_logs (io/log_reader.hpp): a LogSpec and files in, Experiments out — wide CSV with
// scales and segments, generated time and an input signal, blank cells, long format, a second output
// file, and the errors (a bad cell named by file, line and column; fields that cannot be combined).
#include "motortune/io/log_reader.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "motortune/error.hpp"
#include "support/cli_run.hpp"
#include "support/error_message.hpp"

namespace motortune::io {
namespace {

namespace fs = std::filesystem;
using testing::data_error_message;

// The readers multiply in double precision: a scaled value is the product, bit for bit.
constexpr double kExact = 0.0;

std::string write_log(const std::string& name, const std::string& content) {
  const fs::path path = testing::scratch_dir("log_reader") / name;
  testing::write_text(path, content);
  return path.string();
}

std::string invalid_argument_message(const LogSpec& spec, const std::vector<std::string>& files) {
  try {
    (void)read_logs(spec, files);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InvalidArgument";
  return "";
}

TEST(LogReader, WideCsvColumnsAreScaledAndLocated) {
  const std::string path = write_log("wide.csv", "t_us,pwm,angle_deg\n0,0,0\n10000,255,1.5\n20000,128,3\n");
  LogSpec spec;
  spec.time = "t_us";
  spec.input = "2";  // by index
  spec.output = "angle_deg";
  spec.time_scale = 1e-6;
  spec.input_scale = 12.0 / 255.0;
  spec.output_scale = 3.14159265358979323846 / 180.0;
  const std::vector<Experiment> runs = read_logs(spec, {path});
  ASSERT_EQ(runs.size(), 1u);
  const Experiment& e = runs[0];
  EXPECT_EQ(e.source, path);
  ASSERT_EQ(e.time.size(), 3u);
  EXPECT_NEAR(e.time[1], 10000.0 * 1e-6, kExact);
  EXPECT_NEAR(e.input[1], 255.0 * (12.0 / 255.0), kExact);
  EXPECT_NEAR(e.output[2], 3.0 * (3.14159265358979323846 / 180.0), kExact);
  EXPECT_EQ(e.line, (std::vector<std::size_t>{2, 3, 4}));
  EXPECT_EQ(e.time_column, 1u);
  EXPECT_EQ(e.input_column, 2u);
  EXPECT_EQ(e.output_column, 3u);
}

TEST(LogReader, SegmentLabelsSplitAFileInOrderOfFirstAppearance) {
  const std::string path =
      write_log("segments.csv", "test,time,input,output\nfast,0,1,0\nslow,0,2,0\nfast,1,1,1\nslow,1,2,2\nfast,2,1,3\n");
  LogSpec spec;
  spec.segment = "test";
  const std::vector<Experiment> runs = read_logs(spec, {path});
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].source, path + " [test=fast]");
  EXPECT_EQ(runs[1].source, path + " [test=slow]");
  EXPECT_EQ(runs[0].output, (std::vector<double>{0, 1, 3}));
  EXPECT_EQ(runs[0].line, (std::vector<std::size_t>{2, 4, 6}));
  EXPECT_EQ(runs[1].input, (std::vector<double>{2, 2}));
}

TEST(LogReader, SeveralFilesGiveOneRunEach) {
  const std::string a = write_log("a.csv", "time,input,output\n0,1,0\n1,1,1\n");
  const std::string b = write_log("b.csv", "time,input,output\n0,-1,0\n1,-1,-1\n2,-1,-2\n");
  const std::vector<Experiment> runs = read_logs({}, {a, b});
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].source, a);
  EXPECT_EQ(runs[1].time.size(), 3u);
}

TEST(LogReader, BlankInputHoldsAndBlankOutputDropsTheRow) {
  const std::string path = write_log("sparse.csv", "time,input,output\n0,,0\n1,2,\n2,,5\n3,4,6\n");
  const std::vector<Experiment> runs = read_logs({}, {path});
  ASSERT_EQ(runs.size(), 1u);
  // Row 0: no input yet (dropped); row 1: no output (dropped); row 2: input 2 held.
  EXPECT_EQ(runs[0].time, (std::vector<double>{2, 3}));
  EXPECT_EQ(runs[0].input, (std::vector<double>{2, 4}));
  EXPECT_EQ(runs[0].output, (std::vector<double>{5, 6}));
}

TEST(LogReader, SampleTimeAndInputSignalReplaceMissingColumns) {
  const std::string path = write_log("angle_only.csv", "angle\n0\n0\n0.5\n1\n");
  LogSpec spec;
  spec.output = "angle";
  spec.sample_time = 0.5;
  spec.input_signal = "step:amplitude=6,time=1";
  spec.input_scale = 0.5;  // applies to the signal too
  const std::vector<Experiment> runs = read_logs(spec, {path});
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].time, (std::vector<double>{0, 0.5, 1, 1.5}));
  EXPECT_EQ(runs[0].input, (std::vector<double>{0, 0, 3, 3}));
  EXPECT_EQ(runs[0].time_column, 0u);
  EXPECT_EQ(runs[0].input_column, 0u);
}

TEST(LogReader, LongFormatKeysAreJoinedAtTheOutputSamples) {
  const std::string path =
      write_log("long.csv", "timestamp,key,value\n0,/u,1\n0,/y,0\n0.5,/y,0.25\n0.7,/u,2\n1,/y,1\n");
  LogSpec spec;
  spec.long_format = LongColumns{"timestamp", "key", "value"};
  spec.input = "/u";
  spec.output = "/y";
  const std::vector<Experiment> runs = read_logs(spec, {path});
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].time, (std::vector<double>{0, 0.5, 1}));
  EXPECT_EQ(runs[0].input, (std::vector<double>{1, 1, 2}));  // held from its last sample
  EXPECT_EQ(runs[0].output, (std::vector<double>{0, 0.25, 1}));
  EXPECT_EQ(runs[0].output_column, 0u);  // the joined table's columns are not the file's
}

TEST(LogReader, OutputFileIsJoinedOnTime) {
  const std::string input = write_log("u.csv", "time,input\n0,1\n1,-1\n");
  LogSpec spec;
  spec.output_file = write_log("y.csv", "time,output\n0.5,0.1\n1.5,0.2\n");
  const std::vector<Experiment> runs = read_logs(spec, {input});
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].source, input + " + " + spec.output_file);
  EXPECT_EQ(runs[0].time, (std::vector<double>{0.5, 1.5}));
  EXPECT_EQ(runs[0].input, (std::vector<double>{1, -1}));
}

TEST(LogReader, BadCellIsNamedByFileLineAndColumn) {
  const std::string path = write_log("bad.csv", "time,input,output\n0,1,0\n0.1,x,0\n");
  const std::string message = data_error_message([&] { (void)read_logs({}, {path}); });
  EXPECT_EQ(message.rfind(path + ":3:2: ", 0), 0u) << message;
}

TEST(LogReader, MissingColumnIsADataErrorNamingTheFile) {
  const std::string path = write_log("no_output.csv", "time,input\n0,1\n");
  const std::string message = data_error_message([&] { (void)read_logs({}, {path}); });
  EXPECT_EQ(message.rfind(path + ":", 0), 0u) << message;
  EXPECT_NE(message.find("output"), std::string::npos) << message;
}

TEST(LogReader, FieldsOutsideTheirDomainAreRefusedBeforeAnyFileIsRead) {
  const std::vector<std::string> absent = {"/nonexistent-motortune-folder/log.csv"};
  EXPECT_EQ(invalid_argument_message({}, {}), "give at least one log");
  LogSpec negative;
  negative.sample_time = -1.0;
  EXPECT_EQ(invalid_argument_message(negative, absent), "--sample-time must be finite and > 0");
  LogSpec both;
  both.long_format = LongColumns{"t", "k", "v"};
  both.output_file = "y.csv";
  EXPECT_EQ(invalid_argument_message(both, absent), "--long and --output-file cannot be combined");
  LogSpec zero;
  zero.input_scale = 0.0;
  EXPECT_EQ(invalid_argument_message(zero, absent), "--input-scale must be finite and non-zero");
  LogSpec signal;
  signal.input_signal = "ramp:slope=";
  EXPECT_EQ(invalid_argument_message(signal, absent).rfind("--input-signal: ", 0), 0u);
}

}  // namespace
}  // namespace motortune::io
