// Tests of the CSV reader/writer (src/io/csv.cpp) and the whole-file helpers and output layer
// (src/io/files.cpp). Special files (FIFOs, symbolic links, device nodes made with mknod) are made in
// the test's own temporary folder; no real device is ever written or replaced.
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

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <thread>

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

// ---- issue #16: the output layer -------------------------------------------------------------------

using motortune::io::check_distinct_paths;
using motortune::io::OutputSet;
using motortune::io::quote_for_message;
using motortune::io::read_text_file;
using motortune::io::write_file_atomic;

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Names in the folder that a writer left behind (temporaries, backups).
std::vector<std::string> leftovers(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".tmp.") != std::string::npos || name.find(".bak.") != std::string::npos) names.push_back(name);
  }
  return names;
}

TEST(Files, WritesThroughASymlinkKeepingTheLink) {
  TemporaryFolder folder;
  const fs::path target = folder.path() / "real.json", link = folder.path() / "link.json";
  write_raw(target, "old\n");
  fs::create_symlink("real.json", link);
  write_file_atomic(link.string(), "new\n");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(fs::read_symlink(link), "real.json");
  EXPECT_EQ(slurp(target), "new\n");
  EXPECT_TRUE(leftovers(folder.path()).empty());
}

TEST(Files, FollowsAChainOfLinksAndCreatesADanglingLinksTarget) {
  TemporaryFolder folder;
  fs::create_directory(folder.path() / "sub");
  fs::create_symlink("sub/b.csv", folder.path() / "a.csv");   // a -> sub/b (a link) -> c.csv (missing)
  fs::create_symlink("c.csv", folder.path() / "sub" / "b.csv");
  write_file_atomic((folder.path() / "a.csv").string(), "x\n");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(folder.path() / "a.csv")));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(folder.path() / "sub" / "b.csv")));
  EXPECT_EQ(slurp(folder.path() / "sub" / "c.csv"), "x\n");
  EXPECT_TRUE(leftovers(folder.path() / "sub").empty());
}

TEST(Files, RefusesASymlinkLoop) {
  TemporaryFolder folder;
  fs::create_symlink("b", folder.path() / "a");
  fs::create_symlink("a", folder.path() / "b");
  const std::string path = (folder.path() / "a").string();
  EXPECT_EQ(data_error_message([&] { write_file_atomic(path, "x"); }),
            path + ": cannot write: Too many levels of symbolic links");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(path)));
}

TEST(Files, KeepsThePermissionsOfTheFileItReplaces) {
  TemporaryFolder folder;
  const fs::path path = folder.path() / "pid.h";
  write_raw(path, "old");
  fs::permissions(path, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  write_file_atomic(path.string(), "new");
  EXPECT_EQ(fs::status(path).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
}

TEST(Files, WritesStraightToAFifoThatHasAReader) {
  TemporaryFolder folder;
  const fs::path fifo = folder.path() / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0666), 0);
  // The reader opens first (non-blocking: it does not wait for a writer); the content fits the pipe.
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(reader, 0);
  write_file_atomic(fifo.string(), "through the pipe\n");
  char buffer[64];
  const ssize_t got = ::read(reader, buffer, sizeof buffer);
  ::close(reader);
  ASSERT_GT(got, 0);
  EXPECT_EQ(std::string(buffer, static_cast<std::size_t>(got)), "through the pipe\n");
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_EQ(folder.entries(), 1u);
}

TEST(Files, AFifoWithoutAReaderFailsAtOnceAndStaysAFifo) {
  TemporaryFolder folder;
  const fs::path fifo = folder.path() / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0666), 0);
  EXPECT_EQ(data_error_message([&] { write_file_atomic(fifo.string(), "x"); }),
            fifo.string() + ": cannot write: a FIFO with no reader");
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_EQ(folder.entries(), 1u);
}

/// A character device node in the test's folder (major 1: 3 behaves as /dev/null, 7 as /dev/full).
bool make_device(const fs::path& path, unsigned minor) {
  return ::mknod(path.c_str(), S_IFCHR | 0666, makedev(1, minor)) == 0;
}

TEST(Files, ACharacterDeviceIsWrittenStraightAndStaysADevice) {
  TemporaryFolder folder;
  const fs::path null = folder.path() / "null";
  if (!make_device(null, 3)) GTEST_SKIP() << "mknod is not allowed here";
  write_file_atomic(null.string(), "discarded\n");
  EXPECT_TRUE(fs::is_character_file(fs::symlink_status(null)));
  // Through a link too: the link and the device both stay.
  fs::create_symlink("null", folder.path() / "link");
  write_file_atomic((folder.path() / "link").string(), "discarded\n");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(folder.path() / "link")));
  EXPECT_TRUE(fs::is_character_file(fs::symlink_status(null)));
  EXPECT_TRUE(leftovers(folder.path()).empty());
}

TEST(Files, AFullDeviceIsAWriteErrorAndStaysADevice) {
  TemporaryFolder folder;
  const fs::path full = folder.path() / "full";
  if (!make_device(full, 7)) GTEST_SKIP() << "mknod is not allowed here";
  EXPECT_EQ(data_error_message([&] { write_file_atomic(full.string(), "x"); }),
            full.string() + ": cannot write: No space left on device");
  EXPECT_TRUE(fs::is_character_file(fs::symlink_status(full)));
}

TEST(Files, RefusesABlockDeviceAndASocket) {
  TemporaryFolder folder;
  const fs::path block = folder.path() / "disk";
  if (::mknod(block.c_str(), S_IFBLK | 0600, makedev(7, 200)) == 0) {  // a loop device number, never opened
    EXPECT_EQ(data_error_message([&] { motortune::io::check_output_path(block.string()); }),
              block.string() + ": cannot write: a block device: motortune does not write to disks");
    EXPECT_TRUE(fs::is_block_file(fs::symlink_status(block)));
  }
  const fs::path fifo = folder.path() / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0666), 0);
  EXPECT_NO_THROW(motortune::io::check_output_path(fifo.string()));  // checking never opens it
}

TEST(Files, AFailingSetLeavesTheOldFilesAndNoTemporaries) {
  TemporaryFolder folder;
  const fs::path model = folder.path() / "model.json", gains = folder.path() / "gains.json",
                 report = folder.path() / "report.html";
  write_raw(model, "old model\n");
  ASSERT_EQ(::mkfifo(report.c_str(), 0666), 0);  // no reader: fails after both temporaries are written
  OutputSet set;
  set.add(model.string(), "new model\n");
  set.add(gains.string(), "new gains\n");
  set.add(report.string(), "new report\n");
  EXPECT_EQ(data_error_message([&] { set.commit(); }), report.string() + ": cannot write: a FIFO with no reader");
  EXPECT_EQ(slurp(model), "old model\n");
  EXPECT_FALSE(fs::exists(gains));
  EXPECT_TRUE(leftovers(folder.path()).empty());
  EXPECT_EQ(folder.entries(), 2u);  // model.json and the FIFO
}

TEST(Files, ASetWithAFolderInItFailsBeforeWriting) {
  TemporaryFolder folder;
  const fs::path model = folder.path() / "model.json";
  write_raw(model, "old model\n");
  fs::create_directory(folder.path() / "report.html");
  OutputSet set;
  set.add(model.string(), "new model\n");
  set.add((folder.path() / "report.html").string(), "new report\n");
  EXPECT_NE(data_error_message([&] { set.commit(); }).find("report.html: cannot write: Is a directory"), std::string::npos);
  EXPECT_EQ(slurp(model), "old model\n");
  EXPECT_TRUE(leftovers(folder.path()).empty());
}

TEST(Files, ASetIsWrittenWhole) {
  TemporaryFolder folder;
  OutputSet set;
  for (const char* name : {"a.json", "b.json", "c.html"}) set.add((folder.path() / name).string(), name);
  set.commit();
  for (const char* name : {"a.json", "b.json", "c.html"}) EXPECT_EQ(slurp(folder.path() / name), name);
  EXPECT_EQ(folder.entries(), 3u);
}

// Two processes commit sets of three files into one folder, a third reads the set under the same
// lock: every set it sees is one writer's (bounded: 2 writers x 25 sets).
TEST(Files, ConcurrentSetsIntoOneFolderNeverMix) {
  TemporaryFolder folder;
  const fs::path dir = folder.path();
  const char* const names[] = {"model.json", "gains.json", "report.html"};
  constexpr int kRounds = 25;
  std::vector<pid_t> writers;
  for (int w = 0; w < 2; ++w) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int status = 0;
      try {
        for (int round = 0; round < kRounds; ++round) {
          OutputSet set;
          const std::string tag = "writer " + std::to_string(w) + " round " + std::to_string(round) + "\n";
          for (const char* name : names) set.add((dir / name).string(), tag + std::string(4000 * (w + 1), 'x'));
          set.commit();
        }
      } catch (...) {
        status = 1;
      }
      ::_exit(status);
    }
    writers.push_back(pid);
  }
  int mixed = 0, seen = 0;
  bool running = true;
  while (running) {
    running = false;
    for (pid_t pid : writers) running = running || ::waitpid(pid, nullptr, WNOHANG) == 0;
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX), 0);
    std::set<std::string> contents;
    for (const char* name : names)
      if (fs::exists(dir / name)) contents.insert(slurp(dir / name));
    ::close(fd);
    if (contents.empty()) continue;
    ++seen;
    if (contents.size() != 1) ++mixed;
  }
  for (pid_t pid : writers) {
    int status = 0;
    ::waitpid(pid, &status, 0);
  }
  EXPECT_EQ(mixed, 0) << "of " << seen << " sets read";
  std::set<std::string> final_contents;
  for (const char* name : names) final_contents.insert(slurp(dir / name));
  EXPECT_EQ(final_contents.size(), 1u);
  EXPECT_TRUE(leftovers(dir).empty());
}

TEST(Files, DistinctPathsRefuseAnOutputThatIsAnInputNamingBoth) {
  TemporaryFolder folder;
  const fs::path log = folder.path() / "log.csv";
  write_raw(log, "t,u,y\n");
  fs::create_directory(folder.path() / "sub");
  fs::create_hard_link(log, folder.path() / "hard.csv");
  fs::create_symlink("log.csv", folder.path() / "soft.csv");
  const auto refused = [&](const std::string& output) {
    try {
      check_distinct_paths({{"the log", log.string()}}, {{"--model-out", output}});
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(refused(log.string()), "--model-out '" + log.string() + "' is the log '" + log.string() +
                                       "': an output must not overwrite an input; write it elsewhere");
  for (const fs::path& same : {folder.path() / "sub" / ".." / "log.csv", folder.path() / "hard.csv",
                               folder.path() / "soft.csv", folder.path() / "." / "log.csv"})
    EXPECT_NE(refused(same.string()).find("is the log"), std::string::npos) << same;
  EXPECT_EQ(refused((folder.path() / "model.json").string()), "");
  EXPECT_EQ(refused("-"), "");
  EXPECT_EQ(refused(""), "");
}

TEST(Files, DistinctPathsRefuseTwoOutputsOnOneFileExceptADevice) {
  TemporaryFolder folder;
  const std::string a = (folder.path() / "out.json").string();
  const std::string a_again = (folder.path() / "sub" / ".." / "out.json").string();
  fs::create_directory(folder.path() / "sub");
  try {
    check_distinct_paths({}, {{"--output", a}, {"--export-file", a_again}});
    ADD_FAILURE() << "two outputs on one (not yet existing) file were accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "--export-file '" + a_again + "' is the same file as --output '" + a +
                                         "': give each output its own path");
  }
  const fs::path null = folder.path() / "null";
  if (make_device(null, 3)) {
    EXPECT_NO_THROW(check_distinct_paths({}, {{"-o", null.string()}, {"--fit-data", null.string()}}));
  }
}

TEST(Files, ReadRefusesADeviceThatNeverEnds) {
  EXPECT_EQ(data_error_message([] { read_text_file("/dev/zero"); }),
            "/dev/zero: cannot read: a character device, not a file (a device such as /dev/zero never ends)");
}

TEST(Files, ReadRefusesAFileOverTheLimitBeforeReadingIt) {
  TemporaryFolder folder;
  const fs::path big = folder.path() / "big.csv";
  write_raw(big, std::string(2000, 'x'));
  EXPECT_EQ(data_error_message([&] { read_text_file(big.string(), 1000); }),
            big.string() + ": cannot read: 2000 bytes is more than the 1000 bytes this reader accepts");
  EXPECT_EQ(read_text_file(big.string(), 2000).size(), 2000u);
  fs::resize_file(big, std::uintmax_t{300} << 20);  // sparse: no disk used, never read
  EXPECT_EQ(data_error_message([&] { read_csv(big.string(), CsvRequest{{"1"}, ""}); }),
            big.string() + ": cannot read: 300.0 MiB is more than the 256.0 MiB this reader accepts");
}

TEST(Files, ReadStopsAStreamAtTheLimit) {
  TemporaryFolder folder;
  const fs::path fifo = folder.path() / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0666), 0);
  std::string message;
  std::thread reader([&] { message = data_error_message([&] { read_text_file(fifo.string(), 1000); }); });
  const int writer = ::open(fifo.c_str(), O_WRONLY);  // waits for the reader's open
  ASSERT_GE(writer, 0);
  const std::string chunk(5000, 'y');  // within the pipe's buffer: never blocks
  EXPECT_EQ(::write(writer, chunk.data(), chunk.size()), static_cast<ssize_t>(chunk.size()));
  ::close(writer);
  reader.join();
  EXPECT_EQ(message, fifo.string() + ": cannot read: the stream (it may never end) is more than the 1000 bytes this reader accepts");
}

TEST(Files, QuotesAtMostEightyBytesWithNonPrintableBytesEscaped) {
  EXPECT_EQ(quote_for_message("abc"), "abc");
  EXPECT_EQ(quote_for_message(std::string(100000000, 'x')), std::string(80, 'x') + "… (100000000 bytes)");
  EXPECT_EQ(quote_for_message(std::string("a\0b\n\t\x1b\x7f", 7)), "a\\x00b\\n\\t\\x1B\\x7F");
  EXPECT_EQ(quote_for_message("τ = 0.085 s"), "τ = 0.085 s");                 // valid UTF-8 is kept
  EXPECT_EQ(quote_for_message("\xC3(\xFF\xFE"), "\\xC3(\\xFF\\xFE");      // invalid UTF-8 is escaped
  EXPECT_EQ(quote_for_message("\xED\xA0\x80"), "\\xED\\xA0\\x80");          // a surrogate is not UTF-8
  EXPECT_EQ(quote_for_message("abcdef", 3), "abc… (6 bytes)");
  EXPECT_EQ(quote_for_message("ab\xCF\x84", 3), "ab\\xCF… (4 bytes)");        // never half a character
}

TEST(Csv, QuotesAHugeCellShortlyAndEscaped) {
  const std::string message =
      parse_error("t,y\n0,1\n1," + std::string(1000000, 'z') + "\x01\n", CsvRequest{{"t", "y"}, ""});
  EXPECT_EQ(message, "log.csv:3:2: not a number: '" + std::string(80, 'z') + "… (1000001 bytes)' in column 'y'");
}

TEST(Csv, RefusesUtf16AndNulBytesNamingThem) {
  EXPECT_EQ(parse_error(std::string("\xFF\xFEt\0,\0y\0\n\0", 10), CsvRequest{{"t"}, ""}),
            "log.csv: the file is UTF-16 text (byte-order mark \\xFF\\xFE); save it as UTF-8 or ASCII CSV");
  EXPECT_EQ(parse_error(std::string("t\0,\0y\0\n\0", 8), CsvRequest{{"t"}, ""}),
            "log.csv: not a text file: NUL byte at offset 1 (UTF-16 text? save it as UTF-8 or ASCII CSV)");
  EXPECT_EQ(parse_error(std::string("\x7f" "ELF\x02\x01\x00\x00", 8), CsvRequest{{"1"}, ""}),
            "log.csv: not a text file: NUL byte at offset 6");
}

TEST(Csv, ListsAtMostTwentyColumnsOfAnUnknownOne) {
  std::string header, row;
  for (int i = 0; i < 30; ++i) {
    if (i > 0) {
      header += ',';
      row += ',';
    }
    header += 'c';
    header += std::to_string(i);
    row += '1';
  }
  const std::string message = parse_error(header + "\n" + row + "\n", CsvRequest{{"missing"}, ""});
  EXPECT_NE(message.find("'c19', … (30 columns)"), std::string::npos) << message;
  EXPECT_EQ(message.find("c20"), std::string::npos) << message;
}

}  // namespace
