// Tests of the CSV reader/writer (src/io/csv.cpp) and the whole-file helpers (src/io/files.cpp).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

#include "motortune/error.hpp"
#include "support/error_message.hpp"
#include "motortune/io/csv.hpp"
#include "motortune/io/files.hpp"

namespace {

namespace fs = std::filesystem;
using motortune::DataError;
using motortune::InvalidArgument;
using motortune::io::CsvData;
using motortune::io::CsvRequest;
using motortune::io::format_csv;
using motortune::io::parse_csv;
using motortune::io::read_csv;

const std::string kDatasets = MOTORTUNE_SHARED_DATASETS;

using motortune::testing::data_error_message;

std::string parse_error(const std::string& content, const CsvRequest& request) {
  return data_error_message([&] { parse_csv(content, "log.csv", request); });
}

/// A fresh folder under the system temporary directory, removed with its contents at the end.
class TemporaryFolder {
 public:
  TemporaryFolder() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("motortune_test_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TemporaryFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }
  std::size_t entries() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(path_), fs::directory_iterator()));
  }

 private:
  fs::path path_;
};

void write_raw(const fs::path& path, const std::string& content) {
  std::ofstream(path, std::ios::binary) << content;
}

TEST(Csv, SelectsColumnsByExactThenCaseInsensitiveName) {
  const CsvData data = parse_csv("time,Voltage,voltage,angle\n0,1,2,3\n0.5,4,5,6\n", "log.csv",
                                 {{"voltage", " ANGLE ", "Voltage", "time"}, ""});
  ASSERT_TRUE(data.has_header);
  EXPECT_EQ(data.delimiter, ',');
  EXPECT_EQ(data.header, (std::vector<std::string>{"time", "Voltage", "voltage", "angle"}));
  EXPECT_EQ(data.numeric_names, (std::vector<std::string>{"voltage", "angle", "Voltage", "time"}));
  ASSERT_EQ(data.rows(), 2u);
  EXPECT_EQ(data.numeric[0], (std::vector<double>{2, 5}));  // exact "voltage" wins over "Voltage"
  EXPECT_EQ(data.numeric[1], (std::vector<double>{3, 6}));
  EXPECT_EQ(data.numeric[2], (std::vector<double>{1, 4}));
  EXPECT_EQ(data.numeric[3], (std::vector<double>{0, 0.5}));
  EXPECT_EQ(data.line, (std::vector<std::size_t>{2, 3}));
}

TEST(Csv, SelectsColumnsByIndexWithoutHeader) {
  const CsvData data = parse_csv("1,2,3\n4,5,6\n", "log.csv", {{"3", "1"}, ""});
  EXPECT_FALSE(data.has_header);
  EXPECT_TRUE(data.header.empty());
  EXPECT_EQ(data.numeric_names, (std::vector<std::string>{"column 3", "column 1"}));
  EXPECT_EQ(data.numeric[0], (std::vector<double>{3, 6}));
  EXPECT_EQ(data.numeric[1], (std::vector<double>{1, 4}));
  EXPECT_EQ(data.line, (std::vector<std::size_t>{1, 2}));
}

TEST(Csv, SelectsColumnsByIndexWithHeader) {
  const CsvData data = parse_csv("t,u\n1,2\n", "log.csv", {{"2"}, ""});
  EXPECT_EQ(data.numeric_names, (std::vector<std::string>{"u"}));
  EXPECT_EQ(data.numeric[0], (std::vector<double>{2}));
}

TEST(Csv, DetectsEachDelimiter) {
  struct Case {
    std::string content;
    char delimiter;
  };
  const std::vector<Case> cases = {
      {"t,u\n1,2.5\n", ','},
      {"t;u\n1;2.5\n", ';'},
      {"t\tu\n1\t2.5\n", '\t'},
      {"  t   u\n 1  \t 2.5  \n", ' '},
      {"t , u\n 1 , 2.5 \n", ','},  // spaces around a delimiter are not part of the field
  };
  for (const Case& c : cases) {
    const CsvData data = parse_csv(c.content, "log.csv", {{"t", "u"}, ""});
    EXPECT_EQ(data.delimiter, c.delimiter) << c.content;
    EXPECT_EQ(data.numeric[0], (std::vector<double>{1})) << c.content;
    EXPECT_EQ(data.numeric[1], (std::vector<double>{2.5})) << c.content;
  }
}

TEST(Csv, SkipsCommentsAndBlankLinesWithCrlfAndBom) {
  const std::string content =
      "\xEF\xBB\xBF# logged by the bench\r\n"
      "\r\n"
      "t,u\r\n"
      "   # a comment after spaces\r\n"
      "0,1\r\n"
      "  \t \r\n"
      "1e-3,-2\r\n";
  const CsvData data = parse_csv(content, "log.csv", {{"t", "u"}, ""});
  ASSERT_TRUE(data.has_header);
  EXPECT_EQ(data.header, (std::vector<std::string>{"t", "u"}));
  EXPECT_EQ(data.numeric[0], (std::vector<double>{0, 1e-3}));
  EXPECT_EQ(data.numeric[1], (std::vector<double>{1, -2}));
  EXPECT_EQ(data.line, (std::vector<std::size_t>{5, 7}));
}

TEST(Csv, AcceptsLastLineWithoutNewline) {
  const CsvData data = parse_csv("t\n1\n2", "log.csv", {{"t"}, ""});
  EXPECT_EQ(data.numeric[0], (std::vector<double>{1, 2}));
}

TEST(Csv, ReadsNumberSyntaxOfTheCLocale) {
  const CsvData data = parse_csv("x\n+1.5\n-2\n.25\n3.\n1E3\n-0\n4.9e-324\n1e-400\n", "log.csv", {{"x"}, ""});
  // 4.9e-324 is the smallest subnormal; 1e-400 underflows to zero as strtod does.
  EXPECT_EQ(data.numeric[0],
            (std::vector<double>{1.5, -2, 0.25, 3, 1000, 0, std::numeric_limits<double>::denorm_min(), 0}));
  EXPECT_TRUE(std::signbit(data.numeric[0][5]));
}

TEST(Csv, KeepsTextColumn) {
  const CsvData data = parse_csv("test,t\nslow-forward,0\n\"fast, backward\",1\n,2\n", "log.csv", {{"t"}, "test"});
  EXPECT_EQ(data.text, (std::vector<std::string>{"slow-forward", "fast, backward", ""}));
  EXPECT_EQ(data.numeric[0], (std::vector<double>{0, 1, 2}));
}

TEST(Csv, ReadsQuotedHeaderNames) {
  const CsvData data = parse_csv("\"time, s\",\"say \"\"u\"\"\"\n1,2\n", "log.csv", {{"time, s", "say \"u\""}, ""});
  EXPECT_EQ(data.header, (std::vector<std::string>{"time, s", "say \"u\""}));
  EXPECT_EQ(data.numeric[1], (std::vector<double>{2}));
}

TEST(Csv, DetectsHeaderWithEmptyFirstName) {
  // pandas writes the index column with an empty name.
  const CsvData data = parse_csv(",t,u\n0,0.1,2\n", "log.csv", {{"u"}, ""});
  EXPECT_TRUE(data.has_header);
  EXPECT_EQ(data.numeric[0], (std::vector<double>{2}));
}

TEST(Csv, RejectsMissingFile) {
  const std::string message =
      data_error_message([] { read_csv("/nonexistent-motortune-folder/log.csv", {{"1"}, ""}); });
  EXPECT_EQ(message, "/nonexistent-motortune-folder/log.csv: cannot open: No such file or directory");
}

TEST(Csv, RejectsEmptyFile) {
  EXPECT_EQ(parse_error("", {{"1"}, ""}), "log.csv: file is empty");
  EXPECT_EQ(parse_error("# only a comment\n\n", {{"1"}, ""}),
            "log.csv: file has no data (only blank or '#' comment lines)");
}

TEST(Csv, RejectsHeaderWithoutDataRows) {
  EXPECT_EQ(parse_error("# c\nt,u\n# nothing logged\n", {{"t"}, ""}),
            "log.csv: no data rows after the header (line 2)");
}

TEST(Csv, RejectsUnknownColumnListingTheAvailableNames) {
  EXPECT_EQ(parse_error("t,voltage_V\n0,1\n", {{"volts"}, ""}),
            "log.csv: unknown column 'volts'; available: 't', 'voltage_V'");
  const std::string message = parse_error("0,1\n", {{"t"}, ""});
  EXPECT_NE(message.find("unknown column 't'"), std::string::npos) << message;
  EXPECT_NE(message.find("no header row"), std::string::npos) << message;
  EXPECT_NE(parse_error("t,u\n0,1\n", {{"t"}, "label"}).find("unknown column 'label'"), std::string::npos);
}

TEST(Csv, RejectsAmbiguousName) {
  const std::string message = parse_error("U,u,x\n0,1,2\n", {{"X", "V"}, ""});
  EXPECT_NE(message.find("unknown column 'V'"), std::string::npos) << message;
  const std::string ambiguous = parse_error("u,u\n0,1\n", {{"u"}, ""});
  EXPECT_NE(ambiguous.find("ambiguous (columns 1 and 2)"), std::string::npos) << ambiguous;
}

TEST(Csv, RejectsIndexOutOfRange) {
  EXPECT_EQ(parse_error("1,2,3\n", {{"4"}, ""}),
            "log.csv: column index 4 is out of range: the file has 3 columns (1..3)");
  EXPECT_NE(parse_error("1,2,3\n", {{"0"}, ""}).find("column index 0 is out of range"), std::string::npos);
}

TEST(Csv, RejectsNonNumericCellQuotingIt) {
  EXPECT_EQ(parse_error("t,u\n0,1\n0.1,1.2.3\n", {{"t", "u"}, ""}),
            "log.csv:3:2: not a number: '1.2.3' in column 'u'");
  EXPECT_EQ(parse_error("0;1\n0.1;1,5\n", {{"1", "2"}, ""}), "log.csv:2:2: not a number: '1,5' in column 'column 2'");
  EXPECT_EQ(parse_error("t,u\n0,\n", {{"u"}, ""}), "log.csv:2:2: empty cell in column 'u'");
}

TEST(Csv, UnselectedColumnsAreNotConverted) {
  const CsvData data = parse_csv("t,note,u\n0,n/a,1\n", "log.csv", {{"t", "u"}, ""});
  EXPECT_EQ(data.numeric[1], (std::vector<double>{1}));
}

TEST(Csv, RejectsNonFiniteCells) {
  for (const std::string cell : {"nan", "NaN", "inf", "-inf", "Infinity", "1e999"}) {
    const std::string message = parse_error("t,u\n0,1\n1," + cell + "\n", {{"t", "u"}, ""});
    EXPECT_EQ(message, "log.csv:3:2: non-finite value '" + cell + "' in column 'u'");
  }
}

TEST(Csv, RejectsShortRow) {
  EXPECT_EQ(parse_error("t,u,y\n0,1,2\n1,2\n", {{"t"}, ""}),
            "log.csv:3:3: row has 2 fields, expected 3 (as in the header, line 1)");
  EXPECT_EQ(parse_error("0,1,2\n1,2\n", {{"1"}, ""}),
            "log.csv:2:3: row has 2 fields, expected 3 (as in the first data row, line 1)");
}

TEST(Csv, RejectsRowWithMoreFieldsThanTheHeader) {
  EXPECT_EQ(parse_error("t,u\n0,1,2\n", {{"t"}, ""}),
            "log.csv:2:3: row has 3 fields, expected 2 (as in the header, line 1); rows with more fields "
            "than that are rejected");
  const std::string trailing = parse_error("t,u\n0,1,\n", {{"t"}, ""});
  EXPECT_NE(trailing.find("(a trailing delimiter?)"), std::string::npos) << trailing;
}

TEST(Csv, RejectsUnclosedQuote) {
  EXPECT_EQ(parse_error("t,u\n0,\"1\n", {{"t"}, ""}), "log.csv:2:2: quoted field has no closing quote");
}

TEST(Csv, FormatsSeventeenSignificantDigits) {
  const std::vector<double> t = {0.1, 1.0, -2.5e-7};
  const std::vector<double> u = {1.0 / 3.0, 12.0, 0.0};
  EXPECT_EQ(format_csv({"t", "u"}, {&t, &u}),
            "t,u\n0.10000000000000001,0.33333333333333331\n1,12\n-2.4999999999999999e-07,0\n");
}

TEST(Csv, FormatRoundTripsEveryFiniteDoubleExactly) {
  // Seeded property test: random bit patterns cover subnormals, extremes and every exponent.
  std::mt19937_64 engine(20240611);
  std::vector<double> a, b;
  while (a.size() < 20000) {
    const double x = std::bit_cast<double>(engine());
    if (std::isfinite(x)) a.push_back(x);
  }
  for (std::size_t i = 0; i < a.size(); ++i)
    b.push_back(i % 3 == 0 ? -0.0 : static_cast<double>(engine() % 100000) / 1000.0);  // log-like values
  const std::string text = format_csv({"a", "b, quoted"}, {&a, &b});
  const CsvData data = parse_csv(text, "round.csv", {{"a", "b, quoted"}, ""});
  ASSERT_EQ(data.rows(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(std::bit_cast<std::uint64_t>(data.numeric[0][i]), std::bit_cast<std::uint64_t>(a[i])) << i;
    ASSERT_EQ(std::bit_cast<std::uint64_t>(data.numeric[1][i]), std::bit_cast<std::uint64_t>(b[i])) << i;
  }
}

TEST(Csv, FormatRejectsNonFiniteValueNamingColumnAndRow) {
  const std::vector<double> t = {0, 1, 2};
  const std::vector<double> u = {0, 1, std::nan("")};
  try {
    format_csv({"t", "u"}, {&t, &u});
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()),
              "format_csv: column 'u', row 3: non-finite value nan (CSV output holds finite numbers only)");
  }
}

TEST(Csv, FormatRejectsInconsistentColumns) {
  const std::vector<double> t = {0, 1};
  const std::vector<double> u = {0};
  EXPECT_THROW(format_csv({"t", "u"}, {&t, &u}), InvalidArgument);
  EXPECT_THROW(format_csv({"t"}, {&t, &u}), InvalidArgument);
  EXPECT_THROW(format_csv({}, {}), InvalidArgument);
}

// Real logs. Row counts are from each folder's SOURCE.txt, first/last values from the files' first and
// last data lines.
TEST(CsvDatasets, ReadsFrcSysIdLogWithTextColumn) {
  const std::string path = kDatasets + "/frc-sysidopt-simple/sysid_data.csv";
  if (!fs::exists(path)) GTEST_SKIP() << "dataset not present: " << path;
  const CsvData data = read_csv(path, {{"t_s", "voltage_V", "position_rad"}, "test"});
  EXPECT_TRUE(data.has_header);
  ASSERT_EQ(data.rows(), 4211u + 3027u + 1287u + 1167u);  // SOURCE.txt: samples per test
  EXPECT_EQ(data.text.front(), "slow-forward");
  EXPECT_EQ(data.text.back(), "fast-backward");
  std::vector<std::string> tests;
  for (const std::string& label : data.text) {
    if (tests.empty() || tests.back() != label) tests.push_back(label);
  }
  EXPECT_EQ(tests, (std::vector<std::string>{"slow-forward", "slow-backward", "fast-forward", "fast-backward"}));
  EXPECT_EQ(data.numeric[0].front(), 10.886112);
  EXPECT_EQ(data.numeric[2].front(), 489.594238);
  EXPECT_EQ(data.numeric[0].back(), 84.856275);
  EXPECT_EQ(data.numeric[1].back(), -7.0);
  EXPECT_EQ(data.line.back(), 9693u);
}

TEST(CsvDatasets, ReadsRob421Steps) {
  const std::string path = kDatasets + "/rob421-drive-pwm-steps/steps.csv";
  if (!fs::exists(path)) GTEST_SKIP() << "dataset not present: " << path;
  const CsvData data = read_csv(path, {{"t_us", "pwm_cmd", "vel1_in_per_s"}, ""});
  ASSERT_EQ(data.rows(), 25905u);  // SOURCE.txt
  EXPECT_EQ(data.numeric[0].front(), 3406073.0);
  EXPECT_EQ(data.numeric[0].back(), 266881399.0);
  double largest = 0.0;
  for (double pwm : data.numeric[1]) largest = std::max(largest, std::fabs(pwm));
  EXPECT_EQ(largest, 250.0);  // SOURCE.txt: steps up to ±250
}

TEST(CsvDatasets, ReadsGkeielChannelsByNameWithSpaces) {
  const std::string path = kDatasets + "/gkeiel-dc-motor-position/pid_step_data.csv";
  if (!fs::exists(path)) GTEST_SKIP() << "dataset not present: " << path;
  const CsvData data = read_csv(path, {{"Channel 1", "channel 2", "Channel 4"}, ""});
  EXPECT_EQ(data.header, (std::vector<std::string>{"Channel 1", "Channel 2", "Channel 3", "Channel 4"}));
  ASSERT_EQ(data.rows(), 20000u);  // SOURCE.txt: 20000 samples at 500 Hz
  std::set<double> references(data.numeric[0].begin(), data.numeric[0].end());
  EXPECT_EQ(references, (std::set<double>{0.0, 90.0}));  // SOURCE.txt: 0/90 deg square wave
  double largest = 0.0;
  for (double u : data.numeric[2]) largest = std::max(largest, std::fabs(u));
  EXPECT_LE(largest, 100.0);  // SOURCE.txt: u saturated at ±100 %
  EXPECT_EQ(data.numeric[1].back(), 3.52);
}

TEST(Files, ReadsWhatWasWrittenAtomically) {
  TemporaryFolder folder;
  const std::string path = (folder.path() / "out.csv").string();
  const std::string content = std::string("a,b\n1,2\n") + std::string(100000, 'x') + '\0' + "tail";
  motortune::io::write_file_atomic(path, content);
  EXPECT_EQ(motortune::io::read_text_file(path), content);
  EXPECT_EQ(folder.entries(), 1u);  // no temporary left behind
}

TEST(Files, OverwritesExistingFile) {
  TemporaryFolder folder;
  const std::string path = (folder.path() / "model.json").string();
  write_raw(path, "old content that is longer than the new one\n");
  motortune::io::write_file_atomic(path, "new\n");
  EXPECT_EQ(motortune::io::read_text_file(path), "new\n");
  EXPECT_EQ(folder.entries(), 1u);
}

TEST(Files, FailsIntoMissingFolderLeavingNothing) {
  TemporaryFolder folder;
  const fs::path missing = folder.path() / "missing";
  const std::string path = (missing / "out.csv").string();
  const std::string message = data_error_message([&] { motortune::io::write_file_atomic(path, "x"); });
  EXPECT_EQ(message.rfind(path + ": cannot write: ", 0), 0u) << message;
  EXPECT_FALSE(fs::exists(missing));
  EXPECT_EQ(folder.entries(), 0u);
}

TEST(Files, FailsOntoDirectoryLeavingNoTemporary) {
  TemporaryFolder folder;
  const fs::path target = folder.path() / "is_a_folder";
  fs::create_directory(target);
  const std::string message = data_error_message([&] { motortune::io::write_file_atomic(target.string(), "x"); });
  EXPECT_EQ(message.rfind(target.string() + ": cannot write: ", 0), 0u) << message;
  EXPECT_EQ(folder.entries(), 1u);  // only the folder itself
  EXPECT_TRUE(fs::is_directory(target));
}

TEST(Files, ReadRejectsDirectory) {
  TemporaryFolder folder;
  const std::string message =
      data_error_message([&] { motortune::io::read_text_file(folder.path().string()); });
  EXPECT_EQ(message, folder.path().string() + ": cannot open: Is a directory");
}

}  // namespace
