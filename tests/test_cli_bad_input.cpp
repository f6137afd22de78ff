// The bad-input matrix of the CLI (issue #6): every command, every kind of bad input a user can give
// (a missing, empty or malformed file, an impossible parameter, a bad option, an unwritable output),
// run as the user runs it (the executable at MOTORTUNE_CLI). Each case must
//   * exit with the documented code (cli_common.hpp: 1 data/runtime error, 2 usage error), never crash;
//   * say what is wrong on stderr, naming the file with line:column, or the key, option or parameter;
//   * leave no output behind: no output file, no temporary "*.tmp*", and an output that existed before
//     the run byte-for-byte unchanged (outputs are only renamed into place when complete).
// Then the numerical guards: a diverging simulation, a singular covariance and an early-stopped tuner
// are reported as such, never printed as results.
// Issue #16 adds the faults of the output layer: outputs that are inputs or each other, symbolic links,
// FIFOs and character devices named as outputs (all made in the case's own folder: a device node is
// made with mknod(2), never a real one replaced), a full stdout, inputs that never end, sizes and
// values beyond their limits. A case may expect exit code 0 (a device or a link written through):
// then it is the nodes that are checked.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>

#include <filesystem>
#include <cctype>
#include <fstream>
#include <limits>
#include <regex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "motortune/error.hpp"
#include "motortune/io/csv.hpp"
#include "motortune/io/identify_json.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/io/wpilog.hpp"
#include "motortune/simulation.hpp"
#include "support/cli_run.hpp"

namespace motortune {
namespace {

namespace fs = std::filesystem;

constexpr int kExitDataError = 1;  // cli_common.hpp
constexpr int kExitUsage = 2;

/// Content of an output that exists before a failing run; the run must leave it exactly so.
constexpr const char* kPreviousOutput = "previous run's output\n";

using Files = std::vector<std::pair<std::string, std::string>>;

struct BadInputCase {
  std::string name;           ///< test name: Command_Condition
  std::string args;           ///< shell words after `motortune`; '@' stands for the case's folder
  Files files;                ///< extra files of the case (name in the folder, content)
  int exit_code;              ///< the documented exit code
  std::string message;        ///< ECMAScript regex that stderr must contain ('@' = the case's folder)
  std::vector<std::string> absent;  ///< outputs that must not exist afterwards (relative to the folder)
  /// Files that must be byte-for-byte unchanged after the run: a fixture or a file of the case keeps
  /// its content, any other name is written with kPreviousOutput first.
  std::vector<std::string> kept;
};

// Special files of a case: a content starting with kSpecial makes a node instead of a regular file,
// and the run must leave that node of the same kind (a link still a link to the same target).
constexpr char kSpecial = '\x01';
/// A symbolic link to `target` (relative to the link's folder, as ln -s writes it).
std::string symlink_to(const std::string& target) { return std::string(1, kSpecial) + "symlink:" + target; }
/// A FIFO (no reader: writing to it must fail at once, not wait).
const std::string kFifo = std::string(1, kSpecial) + "fifo";
/// A character device node made here with mknod(2): 1:3 behaves as /dev/null, 1:7 as /dev/full.
const std::string kNullDevice = std::string(1, kSpecial) + "chardev:3";
const std::string kFullDevice = std::string(1, kSpecial) + "chardev:7";
/// A sparse regular file of `bytes` bytes (no disk used): larger than a reader accepts.
std::string sparse_file(std::uintmax_t bytes) { return std::string(1, kSpecial) + "sparse:" + std::to_string(bytes); }

void PrintTo(const BadInputCase& c, std::ostream* os) { *os << c.name << ": motortune " << c.args; }

// ---- fixtures shared by every case: a good log, a model, gains, a simulated step log ------------------

/// A 0.4 s open-loop staircase of the lab plant at 1 kHz (columns time,input,output), quantized like
/// the lab encoder: enough motion for a quick identify.
std::string good_log() {
  PlantModel plant;
  plant.K = 4.9;  // lab report
  plant.tau = 0.085;
  plant.coulomb = 0.3;
  plant.static_friction = 0.3;
  SimulationOptions options;
  options.duration = 0.4;
  const Trajectory run = simulate_open_loop(plant, make_staircase({3.0, -3.0, 4.0, -2.0}, 0.1), 0.001, options);
  return io::format_csv({"time", "input", "output"}, {&run.time, &run.input, &run.output});
}

/// A closed-loop unit step (columns time,reference,input,output,velocity) for `metrics`.
std::string good_step_log() {
  PlantModel plant;
  plant.K = 4.9;
  plant.tau = 0.085;
  PidGains gains;
  gains.kp = 1.735;  // lab report PD (zeta 0.8, wn 10)
  gains.kd = 0.0735;
  gains.Ts = 0.001;
  SimulationOptions options;
  options.duration = 0.5;
  const Trajectory run = simulate_closed_loop(plant, gains, make_step(1.0), options);
  return io::format_csv({"time", "reference", "input", "output", "velocity"},
                        {&run.time, &run.reference, &run.input, &run.output, &run.velocity});
}

const char* const kModel = R"({"format": "motortune.model/1",
 "plant": {"K": 4.9, "tau": 0.085, "coulomb": 0.3, "static": 0.3, "offset": 0, "delay": 0, "u_max": 12},
 "units": {"input": "V", "output": "rad", "time": "s"}}
)";

const char* const kGains = R"({"format": "motortune.gains/1",
 "controller": {"kp": 1.735, "ki": 0, "kd": 0.0735, "Tf": 0, "Ts": 0.001, "u_max": 12}}
)";

/// A log with `row` inserted as the 4th data row (line 5) of a valid time,input,output log of 30 rows
/// (identify needs 20 samples before it looks at the values).
std::string log_with_row(const std::string& row) {
  std::string text = "time,input,output\n0,1,0\n0.001,1,0.0001\n0.002,1,0.0003\n" + row + "\n";
  for (int k = 4; k < 30; ++k)
    text += std::to_string(0.001 * k) + ",1," + std::to_string(0.0001 * k * k) + "\n";
  return text;
}

/// A step log (time,reference,input,output) with `row` as line 5.
std::string step_log_with_row(const std::string& row) {
  return "time,reference,input,output\n0,1,1,0\n0.001,1,1,0.1\n0.002,1,1,0.5\n" + row +
         "\n0.004,1,1,1.0\n0.005,1,1,1.0\n";
}

std::string model_with_plant(const std::string& plant) {
  return R"({"format": "motortune.model/1", "plant": {)" + plant + "}}\n";
}

std::string gains_with_controller(const std::string& controller) {
  return R"({"format": "motortune.gains/1", "controller": {)" + controller + "}}\n";
}

// ---- the matrix -------------------------------------------------------------------------------------

/// The malformed-log cases every command that reads a log shares: `prefix` runs the command on the
/// file `@/bad.csv`, `suffix` follows it; `outputs` must not appear and `kept` must stay unchanged.
void add_log_cases(std::vector<BadInputCase>& cases, const std::string& command, const std::string& prefix,
                   const std::string& suffix, const std::vector<std::string>& outputs,
                   const std::vector<std::string>& kept, bool step_log = false) {
  const auto with_row = [&](const std::string& row) { return step_log ? step_log_with_row(row) : log_with_row(row); };
  const std::string header = step_log ? "time,reference,input,output\n" : "time,input,output\n";
  const std::string bad_value_row = step_log ? "0.003,1,1,abc" : "0.003,1,abc";
  const std::string value_column = step_log ? "4" : "3";
  const std::string run = prefix + " @/bad.csv " + suffix;
  auto add = [&](const std::string& name, const Files& files, const std::string& message, int code = kExitDataError) {
    cases.push_back({command + "_" + name, run, files, code, message, outputs, kept});
  };
  cases.push_back({command + "_MissingLog", prefix + " @/no_such_log.csv " + suffix, {}, kExitDataError,
                   "no_such_log\\.csv: cannot open: No such file", outputs, kept});
  cases.push_back({command + "_LogIsAFolder", prefix + " @ " + suffix, {}, kExitDataError,
                   "cannot open: Is a directory", outputs, kept});
  add("EmptyLog", {{"bad.csv", ""}}, "bad\\.csv: file is empty");
  add("HeaderOnlyLog", {{"bad.csv", header}}, "bad\\.csv: no data rows after the header");
  add("NonNumericCell", {{"bad.csv", with_row(bad_value_row)}}, "bad\\.csv:5:" + value_column + ": not a number: 'abc'");
  add("NanCell", {{"bad.csv", with_row(step_log ? "0.003,1,1,nan" : "0.003,1,nan")}},
      "bad\\.csv:5:" + value_column + ": non-finite value 'nan'");
  add("InfCell", {{"bad.csv", with_row(step_log ? "0.003,1,1,-inf" : "0.003,1,-inf")}},
      "bad\\.csv:5:" + value_column + ": non-finite value '-inf'");
  add("OverflowCell", {{"bad.csv", with_row(step_log ? "0.003,1,1,1e999" : "0.003,1,1e999")}},
      "bad\\.csv:5:" + value_column + ":");
  // A blank output or input cell is a sparse row (held input, dropped output row); a blank time is not.
  add("EmptyCell", {{"bad.csv", with_row(step_log ? "0.003,1,1," : ",1,0.0005")}},
      "bad\\.csv:5:" + (step_log ? value_column : std::string("1")) + ": empty cell");
  add("ShortRow", {{"bad.csv", with_row(step_log ? "0.003,1,1" : "0.003,1")}}, "bad\\.csv:5:\\d+: row has");
  add("LongRow", {{"bad.csv", with_row(step_log ? "0.003,1,1,1,7" : "0.003,1,1,7")}}, "bad\\.csv:5:\\d+: row has");
  add("NonIncreasingTime", {{"bad.csv", with_row(step_log ? "0.002,1,1,0.7" : "0.002,1,0.0005")}},
      "bad\\.csv:5:1: .*(increasing|after)");
  add("NanTime", {{"bad.csv", with_row(step_log ? "nan,1,1,0.7" : "nan,1,0.0005")}}, "bad\\.csv:5:1: non-finite");
  add("TooFewSamples", {{"bad.csv", header + (step_log ? "0,1,1,0\n0.001,1,1,0.1\n" : "0,1,0\n0.001,1,0.1\n")}},
      "bad\\.csv: .*(too few samples|at least)");
  add("UnknownColumn", {{"bad.csv", with_row(step_log ? "0.003,1,1,0.7" : "0.003,1,0.0005")}},
      "bad\\.csv: unknown column 'angle'");
  // The unknown-column case must name the missing column: select it.
  cases.back().args = prefix + " @/bad.csv --output angle " + suffix;
  add("ColumnIndexOutOfRange", {{"bad.csv", with_row(step_log ? "0.003,1,1,0.7" : "0.003,1,0.0005")}},
      "bad\\.csv: column index 9 is out of range");
  cases.back().args = prefix + " @/bad.csv --time 9 " + suffix;
  add("BinaryGarbage", {{"bad.csv", std::string("\x7f" "ELF\x01\x02\x00\x00garbage\n", 16)}}, "bad\\.csv");
}

/// Keeps, of the cases from index `first` on, those whose name ends in one of `suffixes`.
void keep_only(std::vector<BadInputCase>& cases, std::size_t first, const std::set<std::string>& suffixes) {
  std::vector<BadInputCase> kept(cases.begin(), cases.begin() + static_cast<std::ptrdiff_t>(first));
  for (std::size_t i = first; i < cases.size(); ++i) {
    const std::string& name = cases[i].name;
    if (suffixes.count(name.substr(name.find('_') + 1)) > 0) kept.push_back(cases[i]);
  }
  cases = std::move(kept);
}

/// The malformed logs that show a failing run leaves an old output untouched.
const std::set<std::string> kKeepsOldLogCases = {"EmptyLog", "NonNumericCell", "NonIncreasingTime", "TooFewSamples"};

/// The new readers' bad inputs (issue 15): WPILog (truncated, wrong magic, huge sizes, NaN, unknown or
/// unsupported entry), legacy SysId JSON, long-format CSV, two files joined, blank columns, time=auto.
std::vector<BadInputCase> reader_cases(const std::vector<std::string>& out) {
  std::vector<BadInputCase> c;
  io::WpilogWriter w;
  const auto u = w.start("/u", "double");
  const auto y = w.start("/y", "double");
  const auto flag = w.start("/flag", "boolean");
  for (int k = 0; k < 40; ++k) {
    const auto t = static_cast<std::uint64_t>(1000 * k);
    w.append_double(u, t, 1.0);
    w.append_double(y, t, 1e-4 * k * k);
  }
  w.append_boolean(flag, 1, true);
  const std::string good = w.bytes();
  io::WpilogWriter nan_writer;
  const auto nu = nan_writer.start("/u", "double");
  const auto ny = nan_writer.start("/y", "double");
  nan_writer.append_double(nu, 0, 1.0);
  nan_writer.append_double(ny, 0, std::nan(""));
  const std::string run = "identify @/bad.wpilog --input /u --output /y -o @/model.json --fit-data @/fit.csv";
  auto add = [&](const std::string& name, const std::string& content, const std::string& message,
                 const std::string& args = "") {
    c.push_back({"Identify_" + name, args.empty() ? run : args, {{"bad.wpilog", content}}, kExitDataError, message, out, {}});
  };
  add("WpilogTruncated", good.substr(0, good.size() - 8), "bad\\.wpilog: record \\d+ \\(byte offset \\d+\\): payload of 8 bytes overruns");
  add("WpilogTruncatedHeader", std::string("WPILOG\x00\x01", 8), "bad\\.wpilog: truncated WPILog header");
  add("WpilogWrongVersion", std::string("WPILOG\x00\x02\x00\x00\x00\x00", 12), "unsupported WPILog version 0x0200");
  add("WpilogHugeExtraHeader", std::string("WPILOG\x00\x01\xff\xff\xff\x7f", 12), "bad\\.wpilog: WPILog extra header of 2147483647 bytes overruns");
  add("WpilogHugePayload", good + std::string("\x0c\x01\xff\xff\xff\xff\x00", 7), "bad\\.wpilog: record 85 .*payload of 4294967295 bytes overruns");
  add("WpilogNanValue", nan_writer.bytes(), "bad\\.wpilog: record 4 \\(byte offset \\d+\\): non-finite value \\(nan\\) in entry '/y'");
  add("WpilogUnknownEntry", good, "bad\\.wpilog: no entry named '/voltage'; entries: '/u' \\(double\\), '/y' \\(double\\)",
      "identify @/bad.wpilog --input /voltage --output /y -o @/model.json");
  add("WpilogBooleanEntry", good, "entry '/flag' has type 'boolean'; only double, float and int64",
      "identify @/bad.wpilog --input /flag --output /y -o @/model.json");
  // A wrong magic is not a WPILog: read as CSV, it says it is not text.
  add("WpilogWrongMagic", "WPILOX" + good.substr(6), "bad\\.wpilog: not a text file: NUL byte");
  const auto sysid = [&](const std::string& name, const std::string& json, const std::string& message) {
    c.push_back({"Identify_" + name, "identify @/bad.json -o @/model.json", {{"bad.json", json}}, kExitDataError,
                 message, out, {}});
  };
  sysid("SysIdShortRow", R"({"sysid": true, "test": "Simple", "fast-forward": [[0, 7, 0, 0], [0.005, 7, 0.1]]})",
        "bad\\.json: /fast-forward/1: a row must be an array of 4 numbers \\(t, V, position, velocity\\), found 3");
  sysid("SysIdTextValue", R"({"sysid": true, "slow-forward": [[0, "1.5", 0, 0]]})",
        "bad\\.json: /slow-forward/0/1: must be a finite number, found \"1\\.5\"");
  sysid("SysIdTruncated", R"({"sysid": true, "slow-forward": [[0, 1, 0, 0], [0.01, 1)", "bad\\.json:1:\\d+: invalid JSON");
  sysid("SysIdNoTests", R"({"sysid": true, "test": "Simple"})", "bad\\.json: no SysId test data");
  sysid("SysIdTimeBackwards", R"({"sysid": true, "slow-forward": [[1, 1, 0, 0], [0.5, 1, 0, 0]]})",
        "bad\\.json: /slow-forward/1/0: time 0\\.5.* is not after the previous row's 1");
  const std::string long_log = "timestamp,key,value\n0,u,1\n0,y,0\n0.001,/flag,true\n0.002,y,nan\n";
  c.push_back({"Identify_LongUnknownKey", "identify @/long.csv --long timestamp,key,value --input volts --output y -o @/model.json",
               {{"long.csv", long_log.substr(0, long_log.find("0.002"))}}, kExitDataError,
               "long\\.csv: no row has key 'volts'", out, {}});
  c.push_back({"Identify_LongNanValue", "identify @/long.csv --long timestamp,key,value --input u --output y -o @/model.json",
               {{"long.csv", long_log}}, kExitDataError, "long\\.csv:5:3: non-finite value 'nan'", out, {}});
  c.push_back({"Identify_LongUnknownColumn", "identify @/long.csv --long time,key,value --input u --output y -o @/model.json",
               {{"long.csv", long_log}}, kExitDataError, "long\\.csv: unknown column 'time'", out, {}});
  c.push_back({"Identify_OutputFileMissing", "identify @/log.csv --output-file @/no_such_output.csv -o @/model.json", {},
               kExitDataError, "no_such_output\\.csv: cannot open", out, {}});
  c.push_back({"Identify_OutputFileNoOverlap", "identify @/u.csv --output-file @/y.csv -o @/model.json",
               {{"u.csv", "time,input\n10,1\n11,1\n"}, {"y.csv", "time,output\n0,0\n1,1\n"}}, kExitDataError,
               "u\\.csv \\+ .*y\\.csv: no 'output' sample comes at or after the first 'input' sample", out, {}});
  c.push_back({"Identify_BlankOutputColumn", "identify @/bad.csv -o @/model.json",
               {{"bad.csv", "time,input,output\n0,1,\n0.001,1,\n"}}, kExitDataError,
               "bad\\.csv: column 'output' has no values \\(every cell is blank\\)", out, {}});
  c.push_back({"Identify_AutoOnsetWithoutMotion", "identify @/still.csv --input-signal step:amplitude=6,time=auto -o @/model.json",
               {{"still.csv", "time,output\n0,1\n0.001,1\n0.002,1\n0.003,1\n"}}, kExitDataError,
               "still\\.csv: --input-signal time=auto: the output never moves", out, {}});
  return c;
}

std::vector<BadInputCase> identify_cases() {
  std::vector<BadInputCase> c;
  const std::vector<std::string> out = {"model.json", "fit.csv"};
  add_log_cases(c, "Identify", "identify", "-o @/model.json --fit-data @/fit.csv", out, {});
  const std::size_t first = c.size();
  add_log_cases(c, "IdentifyKeepsOld", "identify", "-o @/old.json", {}, {"old.json"});
  keep_only(c, first, kKeepsOldLogCases);
  const std::string run = "identify @/log.csv -o @/model.json --fit-data @/fit.csv ";
  auto usage = [&](const std::string& name, const std::string& args, const std::string& message) {
    c.push_back({"Identify_" + name, run + args, {}, kExitUsage, message, out, {}});
  };
  usage("UnknownOption", "--bogus 3", "--bogus");
  usage("MissingOptionValue", "--friction", "--friction");
  usage("UnknownFriction", "--friction sticky", "--friction: 'sticky'");
  usage("NonNumericMaxDelay", "--max-delay many", "--max-delay");
  usage("NegativeMaxDelay", "--max-delay -1", "--max-delay: max_delay_samples must be a whole number in 0\\.\\.10000");
  usage("HugeMaxDelay", "--max-delay 100000000", "--max-delay: max_delay_samples must be a whole number in 0\\.\\.10000");
  usage("NegativeDelay", "--delay -5", "delay");
  usage("NegativeHorizon", "--horizon -0.1", "horizon");
  usage("NanHorizon", "--horizon nan", "horizon");
  usage("InfiniteHorizon", "--horizon inf", "horizon");
  usage("NegativeValidateHorizon", "--validate-horizon -1", "--validate-horizon");
  usage("NanValidateHorizon", "--validate-horizon nan", "--validate-horizon");
  usage("NegativeHuber", "--huber -1", "huber");
  usage("ReversedWindow", "--window 0.3,0.1", "window");
  usage("WindowOneValue", "--window 0.3", "--window");
  usage("ZeroUMax", "--u-max 0", "u_max");
  usage("NegativeUMax", "--u-max -12", "u_max");
  usage("NanUMax", "--u-max nan", "u_max");
  usage("ZeroInputScale", "--input-scale 0", "--input-scale");
  usage("DivisionByZeroInputScale", "--input-scale 12/0", "--input-scale");
  usage("TextOutputScale", "--output-scale degrees", "--output-scale");
  usage("NanTimeScale", "--time-scale nan", "--time-scale");
  usage("NegativeSampleTime", "--sample-time -0.001", "--sample-time");
  usage("NanSampleTime", "--sample-time nan", "--sample-time");
  usage("UnknownOutputKind", "--output-kind torque", "--output-kind: 'torque'");
  usage("ScaleSyntaxError", "--output-scale '2*pi/'", "--output-scale: '2\\*pi/': expected a number.* at position 6");
  usage("ScaleUnknownName", "--output-scale 2*tau", "--output-scale: '2\\*tau': unknown name 'tau' at position 3");
  usage("ScaleUnbalanced", "--time-scale '(1e-6'", "--time-scale: .*missing '\\)' at position 6");
  usage("BadInputSignal", "--input-signal 'step:amplitude=six'", "--input-signal: signal spec");
  usage("BadLongColumns", "--long timestamp,key", "--long: 'timestamp,key' must name three columns");
  usage("LongWithOutputFile", "--long t,k,v --output-file @/log.csv", "--long and --output-file");
  for (BadInputCase& bad : reader_cases(out)) c.push_back(std::move(bad));
  c.push_back({"Identify_NoLog", "identify -o @/model.json", {}, kExitUsage, "files", out, {}});
  c.push_back({"Identify_MissingValidationLog", run + "--validate @/no_such_validation.csv", {}, kExitDataError,
               "no_such_validation\\.csv: cannot open", out, {}});
  c.push_back({"Identify_MalformedValidationLog", run + "--validate @/bad.csv", {{"bad.csv", log_with_row("0.003,x,1")}},
               kExitDataError, "bad\\.csv:5:2: not a number", out, {}});
  c.push_back({"Identify_UnknownSegmentColumn", run + "--segment run", {}, kExitDataError,
               "log\\.csv: unknown column 'run'", out, {}});
  c.push_back({"Identify_ModelInMissingFolder", "identify @/log.csv -o @/no_such_dir/model.json", {}, kExitDataError,
               "no_such_dir/model\\.json: cannot write", {"no_such_dir"}, {}});
  c.push_back({"Identify_ModelBelowAFile", "identify @/log.csv -o @/log.csv/model.json", {}, kExitDataError,
               "log\\.csv/model\\.json: cannot write", {}, {}});
  c.push_back({"Identify_ModelInUnwritableFolder", "identify @/log.csv -o /proc/motortune_model.json", {},
               kExitDataError, "/proc/motortune_model\\.json: cannot write", {}, {}});
  // The model would be fine but the fit data cannot be written: neither file may appear.
  c.push_back({"Identify_FitDataInMissingFolder", "identify @/log.csv -o @/model.json --fit-data @/no_such_dir/fit.csv",
               {}, kExitDataError, "no_such_dir/fit\\.csv: cannot write", {"model.json", "no_such_dir"}, {}});
  c.push_back({"Identify_ModelPathIsAFolder", "identify @/log.csv -o @/sub", {{"sub/keep.txt", "x"}}, kExitDataError,
               "sub: cannot write", {}, {}});
  // Issue #16: an output that is an input, or the other output, is refused before any work (exit 2).
  c.push_back({"Identify_ModelOutIsTheLog", "identify @/log.csv -o @/log.csv", {}, kExitUsage,
               "--model-out '.*log\\.csv' is the log '.*log\\.csv'", {}, {"log.csv"}});
  c.push_back({"Identify_FitDataIsTheLog", "identify @/log.csv -o @/model.json --fit-data @/log.csv", {}, kExitUsage,
               "--fit-data '.*log\\.csv' is the log", {"model.json"}, {"log.csv"}});
  c.push_back({"Identify_ModelOutIsTheValidationLog", "identify @/log.csv --validate @/held.csv -o @/held.csv",
               {{"held.csv", good_log()}}, kExitUsage, "--model-out '.*held\\.csv' is the --validate log", {},
               {"held.csv"}});
  c.push_back({"Identify_ModelOutIsTheLogSpelledOtherwise", "identify @/log.csv -o @/sub/../log.csv",
               {{"sub/keep.txt", "x"}}, kExitUsage, "is the log", {}, {"log.csv"}});
  c.push_back({"Identify_ModelOutLinksToTheLog", "identify @/log.csv -o @/link.json", {{"link.json", symlink_to("log.csv")}},
               kExitUsage, "--model-out '.*link\\.json' is the log", {}, {"log.csv"}});
  c.push_back({"Identify_BothOutputsOnOnePath", "identify @/log.csv -o @/same.out --fit-data @/same.out", {}, kExitUsage,
               "--fit-data '.*same\\.out' is the same file as --model-out", {"same.out"}, {}});
  // Inputs that never end or are too large are refused before they are read.
  c.push_back({"Identify_LogIsACharacterDevice", "identify @/zero -o @/model.json", {{"zero", kNullDevice}},
               kExitDataError, "zero: cannot read: a character device", {"model.json"}, {}});
  c.push_back({"Identify_LogIsDevZero", "identify /dev/zero -o @/model.json", {}, kExitDataError,
               "/dev/zero: cannot read: a character device", {"model.json"}, {}});
  c.push_back({"Identify_LogLargerThanTheLimit", "identify @/huge.csv -o @/model.json",
               {{"huge.csv", sparse_file(300u << 20)}}, kExitDataError,
               "huge\\.csv: cannot read: 300\\.0 MiB is more than the 256\\.0 MiB", {"model.json"}, {}});
  c.push_back({"Identify_LogIsUtf16", "identify @/u16.csv -o @/model.json",
               {{"u16.csv", std::string("\xFF\xFEt\0i\0m\0e\0\n\0", 12)}}, kExitDataError,
               "u16\\.csv: the file is UTF-16 text \\(byte-order mark \\\\xFF\\\\xFE\\)", {"model.json"}, {}});
  // Outputs that are not regular files: written straight to (a device stays a device), refused
  // without waiting (a FIFO nobody reads), or written through (a symbolic link stays a link).
  c.push_back({"Identify_ModelOutIsACharacterDevice", "identify @/log.csv -o @/null", {{"null", kNullDevice}}, 0, "",
               {}, {}});
  c.push_back({"Identify_ModelOutIsAFullDevice", "identify @/log.csv -o @/full --fit-data @/fit.csv",
               {{"full", kFullDevice}}, kExitDataError, "full: cannot write: No space left on device", {"fit.csv"}, {}});
  c.push_back({"Identify_ModelOutIsAFifoWithoutReader", "identify @/log.csv -o @/fifo", {{"fifo", kFifo}},
               kExitDataError, "fifo: cannot write: a FIFO with no reader", {}, {}});
  c.push_back({"Identify_FitDataIsAFifoWithoutReader", "identify @/log.csv -o @/old.json --fit-data @/fifo",
               {{"fifo", kFifo}}, kExitDataError, "fifo: cannot write: a FIFO with no reader", {}, {"old.json"}});
  c.push_back({"Identify_ModelOutIsASymlink", "identify @/log.csv -o @/link.json", {{"link.json", symlink_to("real.json")}},
               0, "", {}, {}});
  c.push_back({"Identify_ModelOutIsADanglingSymlinkIntoNowhere", "identify @/log.csv -o @/link.json",
               {{"link.json", symlink_to("no_such_dir/real.json")}}, kExitDataError,
               "link\\.json: cannot write: folder '.*no_such_dir' does not exist", {}, {}});
  c.push_back({"Identify_ModelOutIsASymlinkLoop", "identify @/log.csv -o @/a.json",
               {{"a.json", symlink_to("b.json")}, {"b.json", symlink_to("a.json")}}, kExitDataError,
               "a\\.json: cannot write: Too many levels of symbolic links", {}, {}});
  c.push_back({"Identify_StdoutFull", "identify @/log.csv -o @/model.json >/dev/full", {}, kExitDataError,
               "stdout: cannot write: No space left on device", {"model.json"}, {}});
  c.push_back({"Identify_StdoutClosed", "identify @/log.csv -o @/model.json >&-", {}, kExitDataError,
               "stdout: cannot write: Bad file descriptor", {"model.json"}, {}});
  return c;
}

// One JSON input file of a command: `run` = prefix + " @/FILE " + suffix. First the file missing
// (case "Missing" + what), then each row's content in its place: name, content, expected message.
struct FileRow {
  std::string name, content, message;
};
std::vector<BadInputCase> json_file_cases(const std::string& command, const std::string& prefix,
                                          const std::string& suffix, const std::string& file,
                                          const std::string& what, const std::vector<FileRow>& rows,
                                          const std::vector<std::string>& out, const std::vector<std::string>& kept) {
  std::vector<BadInputCase> c;
  std::string missing_file = "no_such_" + what;
  for (char& ch : missing_file) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  missing_file += ".json";
  c.push_back({command + "_Missing" + what, prefix + " @/" + missing_file + " " + suffix, {}, kExitDataError,
               std::regex_replace(missing_file, std::regex("\\."), "\\.") + ": cannot open: No such file", out,
               kept});
  for (const FileRow& row : rows)
    c.push_back({command + "_" + row.name, prefix + " @/" + file + " " + suffix, {{file, row.content}},
                 kExitDataError, row.message, out, kept});
  return c;
}

std::vector<BadInputCase> model_file_cases(const std::string& command, const std::string& prefix,
                                           const std::string& suffix, const std::vector<std::string>& out,
                                           const std::vector<std::string>& kept) {
  const std::vector<FileRow> rows = {
      {"EmptyModel", "", "bad\\.json:1:1: invalid JSON"},
      {"TruncatedModel", R"({"format": "motortune.model/1", "plant": {"K": 4.9, "tau": )", "bad\\.json:1:\\d+: invalid JSON"},
      {"ModelSyntaxErrorOnLine3", "{\"format\": \"motortune.model/1\",\n \"plant\": {\"K\": 4.9,\n \"tau\": 0.085,,}}",
       "bad\\.json:3:\\d+: invalid JSON"},
      {"ModelIsAnArray", "[4.9, 0.085]\n", "bad\\.json: the top level must be a JSON object, found an array"},
      {"ModelWithoutFormat", R"({"plant": {"K": 4.9, "tau": 0.085}})", "bad\\.json: format: missing"},
      {"GainsGivenAsModel", kGains, "bad\\.json: format is 'motortune.gains/1', expected 'motortune.model/1'"},
      {"ModelWithoutPlant", R"({"format": "motortune.model/1"})", "bad\\.json: plant: missing"},
      {"ModelPlantNotAnObject", R"({"format": "motortune.model/1", "plant": [4.9, 0.085]})",
       "bad\\.json: plant: must be an object, found an array"},
      {"ModelMissingTau", model_with_plant(R"("K": 4.9)"), "bad\\.json: plant\\.tau: missing"},
      {"ModelKAsString", model_with_plant(R"("K": "4.9", "tau": 0.085)"),
       "bad\\.json: plant\\.K: must be a number, found a string \"4\\.9\""},
      {"ModelNullTau", model_with_plant(R"("K": 4.9, "tau": null)"), "bad\\.json: plant\\.tau: must be a number"},
      {"ModelZeroK", model_with_plant(R"("K": 0, "tau": 0.085)"), "bad\\.json: plant\\.K: must be finite and > 0"},
      {"ModelNegativeK", model_with_plant(R"("K": -4.9, "tau": 0.085)"),
       "bad\\.json: plant\\.K: must be finite and > 0 \\(a motor that turns backwards: negate the input"},
      {"ModelNegativeTau", model_with_plant(R"("K": 4.9, "tau": -0.085)"), "bad\\.json: plant\\.tau: must be finite and > 0"},
      {"ModelNegativeCoulomb", model_with_plant(R"("K": 4.9, "tau": 0.085, "coulomb": -0.3)"), "bad\\.json: plant\\.coulomb"},
      {"ModelNegativeDelay", model_with_plant(R"("K": 4.9, "tau": 0.085, "delay": -0.01)"), "bad\\.json: plant\\.delay"},
      {"ModelZeroUMax", model_with_plant(R"("K": 4.9, "tau": 0.085, "u_max": 0)"), "bad\\.json: plant\\.u_max"},
      {"ModelOverflowingNumber", model_with_plant(R"("K": 4.9e999, "tau": 0.085)"),
       "bad\\.json:1:\\d+: number '4\\.9e999' is not a finite double"},
      {"ModelUnitsNotAnObject", R"({"format": "motortune.model/1", "plant": {"K": 4.9, "tau": 0.085}, "units": "V"})",
       "bad\\.json: units: must be an object"},
      {"ModelFitWindowReversed", R"({"format": "motortune.model/1", "plant": {"K": 4.9, "tau": 0.085}, "fit_window": {"start": 3, "end": 1}})",
       "bad\\.json: fit_window\\.end: must be after fit_window\\.start"},
      {"ModelGivenUnknownKey", R"({"format": "motortune.model/1", "plant": {"K": 4.9, "tau": 0.085}, "given": ["u_max", "Kp"]})",
       "bad\\.json: given: \"Kp\" is not a plant key"},
  };
  return json_file_cases(command, prefix, suffix, "bad.json", "Model", rows, out, kept);
}

/// Model values outside the range where the arithmetic means something (issue #16).
std::vector<FileRow> model_range_rows() {
  return {
      {"ModelSubnormalK", model_with_plant(R"("K": 5e-324, "tau": 0.085, "u_max": 12)"),
       "bad\\.json: plant\\.K: must be between 1e-15 and 1e15"},
      {"ModelHugeK", model_with_plant(R"("K": 1e300, "tau": 0.085, "u_max": 12)"),
       "bad\\.json: plant\\.K: must be between 1e-15 and 1e15"},
      {"ModelTinyTau", model_with_plant(R"("K": 4.9, "tau": 1e-300, "u_max": 12)"),
       "bad\\.json: plant\\.tau: must be between 1e-15 and 1e15 s"},
      {"ModelAbsurdDelay", model_with_plant(R"("K": 4.9, "tau": 0.085, "delay": 1e300, "u_max": 12)"),
       "bad\\.json: plant\\.delay: must be <= 1e9 s"},
      {"ModelTinyUMax", model_with_plant(R"("K": 4.9, "tau": 0.085, "u_max": 1e-300)"),
       "bad\\.json: plant\\.u_max: must be between 1e-15 and 1e15"},
      {"ModelHugeCoulomb", model_with_plant(R"("K": 4.9, "tau": 0.085, "coulomb": 1e300, "u_max": 12)"),
       "bad\\.json: plant\\.coulomb: must be <= 1e15"},
  };
}

std::vector<BadInputCase> tune_cases() {
  std::vector<BadInputCase> c;
  const std::vector<std::string> out = {"gains.json", "pid.h"};
  const std::string outputs = "-o @/gains.json --export c-header --export-file @/pid.h --max-evaluations 20";
  for (auto& k : model_file_cases("Tune", "tune", outputs, out, {})) c.push_back(k);
  const std::size_t first = c.size();
  for (auto& k : model_file_cases("TuneKeepsOld", "tune", "-o @/old.json --max-evaluations 20", {}, {"old.json"}))
    c.push_back(k);
  keep_only(c, first, {"EmptyModel", "TruncatedModel", "ModelMissingTau", "ModelNegativeTau"});
  const std::string run = "tune @/model.json " + outputs + " ";
  auto usage = [&](const std::string& name, const std::string& args, const std::string& message) {
    c.push_back({"Tune_" + name, run + args, {}, kExitUsage, message, out, {}});
  };
  usage("UnknownOption", "--max-overshot 3", "--max-overshot");
  usage("MissingOptionValue", "--max-overshoot", "--max-overshoot");
  usage("NonNumericOvershoot", "--max-overshoot lots", "--max-overshoot");
  usage("NegativeOvershoot", "--max-overshoot -1", "overshoot");
  usage("NanOvershoot", "--max-overshoot nan", "overshoot");
  usage("NegativeSettlingTime", "--max-settling-time -0.2", "settling");
  usage("SettlingTimeBelowSampleTime", "--max-settling-time 0.0005 --sample-time 0.001",
        "--max-settling-time \\(0\\.0005 s\\) must be longer than the controller sample time --sample-time");
  usage("ZeroRiseTime", "--max-rise-time 0", "rise");
  usage("NegativeSteadyStateError", "--max-steady-state-error -0.01", "steady");
  usage("ZeroStep", "--step 0", "step");
  usage("NanStep", "--step nan", "step");
  usage("ZeroSampleTime", "--sample-time 0", "sample.time");
  usage("NanSampleTime", "--sample-time nan", "sample.time");
  usage("InfiniteSampleTime", "--sample-time inf", "sample.time");
  usage("NegativeHorizon", "--horizon -1", "horizon");  // 0 is documented as "automatic"
  usage("HorizonBelowSampleTime", "--horizon 0.0005", "horizon");
  usage("NegativeUMax", "--u-max -12", "u.max");
  usage("ZeroUMax", "--u-max 0", "u.max");
  usage("MaxSensitivityBelowOne", "--max-sensitivity 0.5", "sensitivity");
  usage("NegativeWeight", "--weight-iae -1", "weight");
  usage("BudgetOfOne", "--max-evaluations 1", "max.evaluations");
  usage("UnknownAlgorithm", "--algorithm simplex", "algorithm");
  usage("UnknownLocalAlgorithm", "--local-algorithm newton", "algorithm");
  usage("TextTf", "--tf soon", "--tf");
  usage("NegativeTf", "--tf -0.01", "(--tf|Tf)");
  usage("UnknownAntiWindup", "--anti-windup maybe", "--anti-windup");
  usage("DisturbanceOneValue", "--disturbance 0.5", "--disturbance");
  usage("NegativeDisturbanceTime", "--disturbance -1,1", "disturbance");
  usage("NegativeRobust", "--robust -3", "--robust");
  usage("RobustWithoutStddev", "--robust 4", "--robust needs the model's uncertainty");
  usage("UnknownExport", "--export matlab", "--export");
  // Issue #13 item 5: the model's input unit decides what an export may write (exit 2, before the search).
  const std::string amps = R"({"format": "motortune.model/1", "plant": {"K": 9.8, "tau": 0.085, "u_max": 6},
    "units": {"input": "A", "output": "rad"}})";
  const std::string newton_metres = R"({"format": "motortune.model/1", "plant": {"K": 98, "tau": 0.085, "u_max": 0.6},
    "units": {"input": "Nm", "output": "rad"}})";
  const std::string export_to = "-o @/gains.json --max-evaluations 20 --export-file @/pid.h --export ";
  c.push_back({"Tune_CurrentModelToAVoltTarget", "tune @/amps.json " + export_to + "wpilib", {{"amps.json", amps}},
               kExitUsage, "--export wpilib: the model's input unit is 'A' \\(a current\\).*--input-unit V", out, {}});
  c.push_back({"Tune_TorqueModelToADutyTarget", "tune @/nm.json " + export_to + "rev-sparkmax", {{"nm.json", newton_metres}},
               kExitUsage, "--export rev-sparkmax: the model's input unit is 'Nm' \\(a torque\\)", out, {}});
  c.push_back({"Tune_TorqueModelToPwm", "tune @/nm.json " + export_to + "arduino", {{"nm.json", newton_metres}},
               kExitUsage, "--export arduino: the model's input unit is 'Nm'", out, {}});
  c.push_back({"Tune_VoltageModelToSimpleFocCurrentMode", "tune @/model.json " + export_to + "simplefoc-current", {},
               kExitUsage, "--export simplefoc-current: the model's input unit is 'V'.*--input-unit A", out, {}});
  c.push_back({"Tune_TorqueModelToSimpleFocWithoutTorqueConstant", "tune @/nm.json " + export_to + "simplefoc",
               {{"nm.json", newton_metres}}, kExitUsage, "--export simplefoc: .*'Nm' \\(a torque\\).*--torque-constant",
               out, {}});
  c.push_back({"Tune_NoModel", "tune -o @/gains.json", {}, kExitUsage, "model", out, {}});
  c.push_back({"Tune_ModelWithoutUMax", "tune @/nou.json -o @/gains.json --max-evaluations 20",
               {{"nou.json", R"({"format": "motortune.model/1", "plant": {"K": 4.9, "tau": 0.085}})"}}, kExitUsage,
               "u_max: .*nou\\.json has no plant\\.u_max and no --u-max", out, {}});
  // Work bounds: every run ends (issue #16).
  usage("DisturbanceFarAway", "--disturbance 1e6,1", "--disturbance: disturbance time \\+ horizon gives more than 2e7");
  usage("RobustTooMany", "--robust 1000000", "--robust must be <= 1000");
  usage("NegativeSeed", "--seed -1", "--seed must be >= 0");
  c.push_back({"Tune_MaxEvaluationsTooMany", "tune @/model.json -o @/gains.json --max-evaluations 1000000000", {},
               kExitUsage, "--max-evaluations must be <= 100000", out, {}});
  c.push_back({"Tune_HundredSecondDelayModel", "tune @/d100.json -o @/gains.json",
               {{"d100.json", R"({"format": "motortune.model/1", "plant": {"K": 4.9, "tau": 0.085, "delay": 100, "u_max": 12}})"}},
               kExitUsage, "the tuning would simulate .* more than 5e9", out, {}});
  c.push_back({"Tune_MicrosecondTauModel", "tune @/tiny.json -o @/gains.json",
               {{"tiny.json", R"({"format": "motortune.model/1", "plant": {"K": 4.9, "tau": 1e-7, "u_max": 12}})"}},
               kExitUsage, "--max-settling-time: the default 5 tau \\+ 10 delay of .*tiny\\.json", out, {}});
  usage("UncertaintyNotANumber", "--uncertainty K=abc", "--uncertainty: 'K=abc'");
  usage("UncertaintyUnknownName", "--uncertainty mass=3", "--uncertainty: .*unknown name 'mass'");
  usage("UncertaintyTooLarge", "--uncertainty K=95%", "--uncertainty: .*below 90");
  usage("NegativeNoise", "--noise -1", "noise_stddev must be");
  usage("ZeroMaxInputNoise", "--max-input-noise 0", "max_input_noise must be > 0");
  usage("NegativeOvershootFlag", "--max-overshoot -3", "motortune: error: --max-overshoot: max_overshoot must be >= 0");
  auto spec = [&](const std::string& name, const std::string& content, const std::string& message) {
    c.push_back({"Tune_" + name, run + "--spec @/spec.json", {{"spec.json", content}}, kExitDataError, message, out, {}});
  };
  c.push_back({"Tune_MissingSpec", run + "--spec @/no_such_spec.json", {}, kExitDataError,
               "no_such_spec\\.json: cannot open", out, {}});
  spec("TruncatedSpec", "{\"max_overshoot\": 3,\n \"max_settling", "spec\\.json:2:\\d+: invalid JSON");
  spec("SpecIsANumber", "3\n", "spec\\.json");
  spec("SpecUnknownKey", R"({"max_overshot": 3})", "spec\\.json: max_overshot");
  spec("SpecWrongType", R"({"max_overshoot": "3 %"})", "spec\\.json: max_overshoot: must be a number");
  spec("SpecNegativeOvershoot", R"({"max_overshoot": -3})", "spec\\.json: max_overshoot");
  // Issue #14: these passed the reader and failed validation with exit 2 and no file name.
  spec("SpecZeroVelocityLimit", R"({"velocity_limit": 0})",
       "spec\\.json: velocity_limit: must be > 0 \\(null = none\\)");
  spec("SpecZeroPenaltyWeight", R"({"penalty_weight": 0})", "spec\\.json: penalty_weight: must be > 0");
  spec("SpecAllWeightsZero", R"({"weight_iae": 0, "weight_itae": 0, "weight_effort": 0})",
       "spec\\.json: weight_iae, weight_itae, weight_effort: at least one objective weight must be > 0");
  spec("SpecWrongFormat", R"({"format": "motortune.model/1"})", "spec\\.json: format");
  spec("SpecBadDisturbance", R"({"disturbance": [1]})", "spec\\.json: disturbance");
  c.push_back({"Tune_GainsInMissingFolder", "tune @/model.json --max-evaluations 20 -o @/no_such_dir/gains.json", {},
               kExitDataError, "no_such_dir/gains\\.json: cannot write", {"no_such_dir"}, {}});
  c.push_back({"Tune_GainsInUnwritableFolder", "tune @/model.json --max-evaluations 20 -o /proc/motortune_gains.json",
               {}, kExitDataError, "/proc/motortune_gains\\.json: cannot write", {}, {}});
  // gains.json would be fine but the export cannot be written: neither may appear.
  c.push_back({"Tune_ExportInMissingFolder",
               "tune @/model.json --max-evaluations 20 -o @/gains.json --export ros2-yaml --export-file "
               "@/no_such_dir/pid.yaml",
               {}, kExitDataError, "no_such_dir/pid\\.yaml: cannot write", {"gains.json", "no_such_dir"}, {}});
  c.push_back({"Tune_ExistingGainsKeptOnUsageError", "tune @/model.json -o @/old.json --max-overshoot -5", {},
               kExitUsage, "overshoot", {}, {"old.json"}});
  // Issue #16: outputs that are inputs or each other (exit 2, before the search).
  const std::string quick = "tune @/model.json --max-evaluations 20 ";
  c.push_back({"Tune_OutputIsTheModel", quick + "-o @/model.json", {}, kExitUsage,
               "--output '.*model\\.json' is the model '.*model\\.json'", {}, {"model.json"}});
  c.push_back({"Tune_ExportFileIsTheModel", quick + "--export c-header --export-file @/model.json", {}, kExitUsage,
               "--export-file '.*model\\.json' is the model", {}, {"model.json"}});
  c.push_back({"Tune_OutputIsTheSpec", quick + "--spec @/spec.json -o @/spec.json", {{"spec.json", R"({"max_overshoot": 3})"}},
               kExitUsage, "--output '.*spec\\.json' is --spec", {}, {"spec.json"}});
  c.push_back({"Tune_OutputAndExportOnOnePath", quick + "-o @/same.txt --export ros2-yaml --export-file @/same.txt", {},
               kExitUsage, "--export-file '.*same\\.txt' is the same file as --output", {"same.txt"}, {}});
  c.push_back({"Tune_OutputLinksToTheModel", quick + "-o @/link.json", {{"link.json", symlink_to("model.json")}},
               kExitUsage, "--output '.*link\\.json' is the model", {}, {"model.json"}});
  // Outputs that are devices, FIFOs or links; stdout full.
  c.push_back({"Tune_ExportFileIsAFifoWithoutReader", quick + "-o @/gains.json --export c-header --export-file @/fifo",
               {{"fifo", kFifo}}, kExitDataError, "fifo: cannot write: a FIFO with no reader", {"gains.json"}, {}});
  c.push_back({"Tune_ExportFileIsAFullDevice", quick + "-o @/old.json --export c-header --export-file @/full",
               {{"full", kFullDevice}}, kExitDataError, "full: cannot write: No space left on device", {}, {"old.json"}});
  c.push_back({"Tune_ExportToFullStdout", quick + "-o @/gains.json --export c-header >/dev/full", {}, kExitDataError,
               "stdout: cannot write: No space left on device", {"gains.json"}, {}});
  c.push_back({"Tune_SummaryToFullStdout", quick + "-o @/gains.json >/dev/full", {}, kExitDataError,
               "stdout: cannot write: No space left on device", {"gains.json"}, {}});
  c.push_back({"Tune_HugeStringInTheModelQuotedShortly", "tune @/bad.json -o @/gains.json --max-evaluations 20",
               {{"bad.json", model_with_plant("\"K\": \"" + std::string(5000000, 'k') + "\", \"tau\": 0.085")}},
               kExitDataError, "bad\\.json: plant\\.K: must be a number, found a string \"k{80}… \\(5000000 bytes\\)\"",
               {"gains.json"}, {}});
  // Values where the arithmetic stops meaning anything, named by their key.
  for (const FileRow& row : model_range_rows())
    c.push_back({"Tune_" + row.name, "tune @/bad.json -o @/gains.json --max-evaluations 20", {{"bad.json", row.content}},
                 kExitDataError, row.message, {"gains.json"}, {}});
  return c;
}

std::vector<BadInputCase> gains_file_cases(const std::string& command, const std::string& prefix,
                                           const std::string& suffix, const std::vector<std::string>& out,
                                           const std::vector<std::string>& kept) {
  const std::vector<FileRow> rows = {
      {"EmptyGains", "", "bad_gains\\.json:1:1: invalid JSON"},
      {"TruncatedGains", R"({"format": "motortune.gains/1", "controller": {"kp": 1)", "bad_gains\\.json:1:\\d+: invalid JSON"},
      {"GainsIsAString", "\"kp=1\"\n", "bad_gains\\.json: the top level must be a JSON object, found a string"},
      {"ModelGivenAsGains", kModel, "bad_gains\\.json: format is 'motortune.model/1'"},
      {"GainsMissingTs", gains_with_controller(R"("kp": 1, "ki": 0, "kd": 0.07)"), "bad_gains\\.json: controller\\.Ts: missing"},
      {"GainsKpAsBoolean", gains_with_controller(R"("kp": true, "ki": 0, "kd": 0.07, "Ts": 0.001)"),
       "bad_gains\\.json: controller\\.kp: must be a number, found a boolean"},
      {"GainsZeroTs", gains_with_controller(R"("kp": 1, "ki": 0, "kd": 0.07, "Ts": 0)"),
       "bad_gains\\.json: controller\\.Ts: must be finite and > 0"},
      {"GainsNegativeTf", gains_with_controller(R"("kp": 1, "ki": 0, "kd": 0.07, "Ts": 0.001, "Tf": -1)"),
       "bad_gains\\.json: controller\\.Tf"},
      {"GainsUnknownAntiWindup",
       gains_with_controller(R"("kp": 1, "ki": 0, "kd": 0.07, "Ts": 0.001, "anti_windup": "sometimes")"),
       "bad_gains\\.json: controller\\.anti_windup: unknown mode 'sometimes'"},
      {"GainsNegativeUMax", gains_with_controller(R"("kp": 1, "ki": 0, "kd": 0.07, "Ts": 0.001, "u_max": -1)"),
       "bad_gains\\.json: controller\\.u_max"},
  };
  return json_file_cases(command, prefix, suffix, "bad_gains.json", "Gains", rows, out, kept);
}

/// Controller values outside the range where the arithmetic means something (issue #16).
std::vector<FileRow> gains_range_rows() {
  return {
      {"GainsHugeKd", gains_with_controller(R"("kp": 1, "ki": 0, "kd": 1e100, "Ts": 0.001)"),
       "bad_gains\\.json: controller\\.kd: must be within \\+-1e15"},
      {"GainsHugeKp", gains_with_controller(R"("kp": -1e20, "ki": 0, "kd": 0, "Ts": 0.001)"),
       "bad_gains\\.json: controller\\.kp: must be within \\+-1e15"},
      {"GainsTinyUMax", gains_with_controller(R"("kp": 1, "ki": 0, "kd": 0.07, "Ts": 0.001, "u_max": 1e-300)"),
       "bad_gains\\.json: controller\\.u_max: must be between 1e-15 and 1e15"},
      {"GainsHugeTs", gains_with_controller(R"("kp": 1, "ki": 0, "kd": 0.07, "Ts": 1e12)"),
       "bad_gains\\.json: controller\\.Ts: must be between 1e-15 and 1e9 s"},
  };
}

/// kModel with `sections` (JSON members, comma-separated) added after the plant.
std::string model_with_sections(const std::string& sections) {
  std::string m = kModel;
  const std::size_t close = m.rfind('}');
  return m.substr(0, close) + ", " + sections + "}\n";
}

std::vector<FileRow> report_model_section_rows() {
  return {
      {"ModelFitKeyRenamed",
       model_with_sections(R"("fit": {"rmse_renamed": 0.01, "nrmse_fit_percent": 98, "samples": 400, "segments": 4, "horizon": 0.1})"),
       "bad_model\\.json: fit\\.rmse: missing"},
      {"ModelValidationLagsMistyped",
       model_with_sections(R"("validation": {"prediction_rmse": 0.01, "prediction_nrmse_percent": 90, "horizon": 1,
         "state_window": 0.1, "fit_rmse": 0.01, "fit_nrmse_percent": 98, "lags": "20", "outside_fraction": 0,
         "ljung_box_q": 1, "p_value": 0.5, "verdict": "residuals white"})"),
       "bad_model\\.json: validation\\.lags: must be a whole number"},
      {"ModelMeasurementNoiseMistyped",
       model_with_sections(R"("measurement": {"counts_per_unit": 0, "quantum": 0, "quantum_method": "none",
         "noise_stddev": "0.001", "noise_method": "given", "refresh_period": null, "velocity_lag": null})"),
       "bad_model\\.json: measurement\\.noise_stddev: must be a number"},
      {"ModelOutputKindUnknown",
       model_with_sections(R"("identification": {"friction": "coulomb", "output_kind": "angle"})"),
       "bad_model\\.json: identification\\.output_kind: must be"},
  };
}

/// kGains with `sections` (JSON members, comma-separated) added after the controller.
std::string gains_with_sections(const std::string& sections) {
  std::string g = kGains;
  const std::size_t close = g.rfind('}');
  return g.substr(0, close) + ", " + sections + "}\n";
}

std::vector<FileRow> report_gains_section_rows() {
  return {
      {"GainsRequirementKeyRenamed",
       gains_with_sections(R"("requirements": [{"name": "overshoot", "unit": "%", "limit": 5, "achieved_renamed": 2,
         "miss": 0, "met": true}])"),
       "bad_gains\\.json: requirements\\[0\\]\\.achieved: missing"},
      {"GainsMetricsMistyped", gains_with_sections(R"("metrics": {"overshoot": "2.5", "settling_time": 0.2})"),
       "bad_gains\\.json: metrics\\.overshoot: must be a number"},
      {"GainsSatisfiedMistyped", gains_with_sections(R"("satisfied": "yes")"),
       "bad_gains\\.json: satisfied: must be true or false"},
  };
}

std::vector<BadInputCase> report_cases() {
  std::vector<BadInputCase> c;
  const std::vector<std::string> out = {"report.html"};
  add_log_cases(c, "Report", "report --model @/model.json --gains @/gains.json -o @/report.html --log", "", out, {});
  for (auto& k : model_file_cases("Report", "report --log @/log.csv -o @/report.html --gains @/gains.json --model", "",
                                  out, {}))
    c.push_back(k);
  for (auto& k : gains_file_cases("Report", "report --log @/log.csv --model @/model.json -o @/report.html --gains", "",
                                  out, {}))
    c.push_back(k);
  const std::string run = "report --log @/log.csv --model @/model.json --gains @/gains.json ";
  c.push_back({"Report_NoLog", "report --model @/model.json --gains @/gains.json -o @/report.html", {}, kExitUsage,
               "--log", out, {}});
  c.push_back({"Report_NoOutput", run, {}, kExitUsage, "--html", out, {}});
  c.push_back({"Report_NoModel", "report --log @/log.csv --gains @/gains.json -o @/report.html", {}, kExitUsage,
               "--model", out, {}});
  c.push_back({"Report_UnknownOption", run + "-o @/report.html --colour red", {}, kExitUsage, "--colour", out, {}});
  c.push_back({"Report_MissingOptionValue", run + "-o @/report.html --title", {}, kExitUsage, "--title", out, {}});
  c.push_back({"Report_ZeroInputScale", run + "-o @/report.html --input-scale 0", {}, kExitUsage, "--input-scale",
               out, {}});
  c.push_back({"Report_MissingValidationLog", run + "-o @/report.html --validate @/no_such.csv", {}, kExitDataError,
               "no_such\\.csv: cannot open", out, {}});
  c.push_back({"Report_HtmlInMissingFolder", run + "-o @/no_such_dir/report.html", {}, kExitDataError,
               "no_such_dir/report\\.html: cannot write", {"no_such_dir"}, {}});
  c.push_back({"Report_HtmlInUnwritableFolder", run + "-o /proc/motortune_report.html", {}, kExitDataError,
               "/proc/motortune_report\\.html: cannot write", {}, {}});
  c.push_back({"Report_ExistingHtmlKeptOnBadGains", run.substr(0, run.find("--gains")) + "--gains @/bad.json -o @/old.html",
               {{"bad.json", "{"}}, kExitDataError, "bad\\.json:1:\\d+: invalid JSON", {}, {"old.html"}});
  c.push_back({"Report_ExistingHtmlKeptOnBadLog",
               "report --log @/bad.csv --model @/model.json --gains @/gains.json -o @/old.html",
               {{"bad.csv", log_with_row("0.003,1,?")}}, kExitDataError, "bad\\.csv:5:3", {}, {"old.html"}});
  // Issue #16: the report must not replace what it reports on.
  c.push_back({"Report_HtmlIsTheLog", run + "-o @/log.csv", {}, kExitUsage, "--html '.*log\\.csv' is the log", {},
               {"log.csv"}});
  c.push_back({"Report_HtmlIsTheModel", run + "-o @/model.json", {}, kExitUsage, "--html '.*model\\.json' is --model",
               {}, {"model.json"}});
  c.push_back({"Report_HtmlIsTheGains", run + "-o @/gains.json", {}, kExitUsage, "--html '.*gains\\.json' is --gains",
               {}, {"gains.json"}});
  c.push_back({"Report_HtmlIsTheValidationLog", run + "--validate @/held.csv -o @/held.csv", {{"held.csv", good_log()}},
               kExitUsage, "is the --validate log", {}, {"held.csv"}});
  c.push_back({"Report_HtmlIsAFifoWithoutReader", run + "-o @/fifo", {{"fifo", kFifo}}, kExitDataError,
               "fifo: cannot write: a FIFO with no reader", {}, {}});
  c.push_back({"Report_LogIsACharacterDevice", "report --log @/zero --model @/model.json --gains @/gains.json -o @/r.html",
               {{"zero", kNullDevice}}, kExitDataError, "zero: cannot read: a character device", {"r.html"}, {}});
  for (const FileRow& row : gains_range_rows())
    c.push_back({"Report_" + row.name, "report --log @/log.csv --model @/model.json -o @/report.html --gains @/bad_gains.json",
                 {{"bad_gains.json", row.content}}, kExitDataError, row.message, out, {}});
  // The report reads model.json's sections typed (io/model_sections.hpp): a renamed or mistyped key is an
  // error naming the file and the key, not a "—" in the page.
  for (const FileRow& row : report_gains_section_rows())
    c.push_back({"Report_" + row.name, "report --log @/log.csv --model @/model.json -o @/report.html --gains @/bad_gains.json",
                 {{"bad_gains.json", row.content}}, kExitDataError, row.message, out, {}});
  for (const FileRow& row : report_model_section_rows())
    c.push_back({"Report_" + row.name, "report --log @/log.csv --gains @/gains.json -o @/report.html --model @/bad_model.json",
                 {{"bad_model.json", row.content}}, kExitDataError, row.message, out, {}});
  return c;
}

std::vector<BadInputCase> autotune_cases() {
  std::vector<BadInputCase> c;
  // Nothing may be written, not even the output folder.
  const std::vector<std::string> out = {"out"};
  add_log_cases(c, "Autotune", "autotune", "--out @/out -q --u-max 12", out, {});
  const std::vector<std::string> kept = {"old/model.json", "old/gains.json", "old/report.html"};
  const std::size_t first = c.size();
  add_log_cases(c, "AutotuneKeepsOld", "autotune", "--out @/old -q --u-max 12", {}, kept);
  keep_only(c, first, kKeepsOldLogCases);
  const std::string run = "autotune @/log.csv --out @/out -q --max-evaluations 20 ";
  // Every case but the u_max ones gives the supply limit, which autotune requires before identifying.
  auto usage = [&](const std::string& name, const std::string& args, const std::string& message) {
    const std::string limit = args.find("--u-max") == std::string::npos ? " --u-max 12" : "";
    c.push_back({"Autotune_" + name, run + args + limit, {}, kExitUsage, message, out, {}});
  };
  c.push_back({"Autotune_NoUMax", run, {}, kExitUsage, "u_max: autotune needs the controller output limit", out, {}});
  usage("UnknownOption", "--speed 3", "--speed");
  usage("MissingOptionValue", "--max-overshoot", "--max-overshoot");
  usage("NegativeOvershoot", "--max-overshoot -3", "overshoot");
  usage("SettlingTimeBelowSampleTime", "--max-settling-time 0.0005 --controller-sample-time 0.001",
        "--max-settling-time .* --controller-sample-time");
  usage("ZeroControllerSampleTime", "--controller-sample-time 0", "sample.time");
  usage("NegativeStepHorizon", "--step-horizon -1", "horizon");
  usage("NegativeFitHorizon", "--fit-horizon -1", "horizon");
  usage("NegativeValidateHorizon", "--validate-horizon -1", "--validate-horizon");
  usage("ZeroUMax", "--u-max 0", "u.max");
  usage("NanUMax", "--u-max nan", "u.max");
  usage("UnknownFriction", "--friction glue", "--friction");
  usage("BudgetOfFive", "--max-evaluations 5", "max.evaluations");
  usage("UnknownAlgorithm", "--algorithm annealing", "algorithm");
  usage("ZeroOutputScale", "--output-scale 0", "--output-scale");
  usage("UnknownOutputKind", "--output-kind current", "--output-kind");
  usage("ReversedWindow", "--window 0.3,0.1", "window");
  usage("TextTf", "--tf x", "--tf");
  usage("NegativeRobust", "--robust -1", "--robust");
  c.push_back({"Autotune_NoOut", "autotune @/log.csv -q", {}, kExitUsage, "--out", out, {}});
  c.push_back({"Autotune_OutMissingValue", "autotune @/log.csv -q --out", {}, kExitUsage, "--out", out, {}});
  c.push_back({"Autotune_OutIsAFile", "autotune @/log.csv -q --max-evaluations 20 --out @/log.csv", {}, kExitUsage,
               "--out: .*log\\.csv' is not a folder", {}, {}});
  c.push_back({"Autotune_OutBelowAFile", "autotune @/log.csv -q --max-evaluations 20 --u-max 12 --out @/log.csv/out", {},
               kExitDataError, "log\\.csv/out", {}, {}});
  c.push_back({"Autotune_OutInUnwritableFolder", "autotune @/log.csv -q --max-evaluations 20 --u-max 12 --out /proc/motortune_out",
               {}, kExitDataError, "/proc/motortune_out", {}, {}});
  c.push_back({"Autotune_MissingSpec", run + "--spec @/no_such_spec.json", {}, kExitDataError,
               "no_such_spec\\.json: cannot open", out, {}});
  c.push_back({"Autotune_SpecUnknownKey", run + "--spec @/spec.json", {{"spec.json", R"({"overshoot": 3})"}},
               kExitDataError, "spec\\.json: overshoot", out, {}});
  c.push_back({"Autotune_ExistingOutputsKeptOnUsageError", "autotune @/log.csv -q --out @/old --u-max -1", {},
               kExitUsage, "u.max", {}, kept});
  // Issue #16: --out holding an input; one file of the set unwritable leaves the old set, not half.
  const std::string quick = "-q --max-evaluations 20 --u-max 12 ";
  c.push_back({"Autotune_OutHoldsTheLog", "autotune @/old/model.json --out @/old " + quick, {{"old/model.json", good_log()}},
               kExitUsage, "--out's model\\.json '.*old/model\\.json' is the log", {"old/gains.json"},
               {"old/model.json"}});
  c.push_back({"Autotune_OutHoldsTheSpec", "autotune @/log.csv --out @/old --spec @/old/gains.json " + quick,
               {{"old/gains.json", R"({"max_overshoot": 3})"}}, kExitUsage, "--out's gains\\.json .* is --spec",
               {"old/model.json"}, {"old/gains.json"}});
  c.push_back({"Autotune_ReportIsAFolder", "autotune @/log.csv --out @/old " + quick, {{"old/report.html/keep.txt", "x"}},
               kExitDataError, "old/report\\.html: cannot write: Is a directory", {"old/gains.json"},
               {"old/model.json"}});
  // The worst case: the three files are computed and two temporaries written when the third fails.
  c.push_back({"Autotune_ReportIsAFifoWithoutReader", "autotune @/log.csv --out @/old " + quick,
               {{"old/report.html", kFifo}}, kExitDataError, "old/report\\.html: cannot write: a FIFO with no reader",
               {"old/gains.json"}, {"old/model.json"}});
  c.push_back({"Autotune_ReportLinksIntoAMissingFolder", "autotune @/log.csv --out @/old " + quick,
               {{"old/report.html", symlink_to("../no_such_dir/report.html")}}, kExitDataError,
               "old/report\\.html: cannot write: folder .*no_such_dir' does not exist", {"old/gains.json"},
               {"old/model.json"}});
  c.push_back({"Autotune_SummaryToFullStdout", "autotune @/log.csv --out @/out --max-evaluations 20 --u-max 12 >/dev/full",
               {}, kExitDataError, "stdout: cannot write: No space left on device", {"out"}, {}});
  c.push_back({"Autotune_LogIsDevZero", "autotune /dev/zero --out @/out " + quick, {}, kExitDataError,
               "/dev/zero: cannot read: a character device", out, {}});
  return c;
}

std::vector<BadInputCase> simulate_cases() {
  std::vector<BadInputCase> c;
  const std::vector<std::string> out = {"run.csv"};
  for (auto& k : model_file_cases("Simulate", "simulate --gains @/gains.json -o @/run.csv --model", "", out, {})) {
    c.push_back(k);
  }
  c.erase(c.begin() + 12, c.end());  // the model reader is the same as tune's: a dozen are enough here
  for (auto& k : gains_file_cases("Simulate", "simulate --model @/model.json -o @/run.csv --gains", "", out, {}))
    c.push_back(k);
  const std::string closed = "simulate --model @/model.json --gains @/gains.json -o @/run.csv ";
  const std::string open = "simulate --model @/model.json -o @/run.csv ";
  auto usage = [&](const std::string& name, const std::string& args, const std::string& message) {
    c.push_back({"Simulate_" + name, args, {}, kExitUsage, message, out, {}});
  };
  usage("NoModel", "simulate --gains @/gains.json -o @/run.csv", "--model");
  usage("NoOutput", "simulate --model @/model.json --gains @/gains.json", "--output");
  usage("NeitherGainsNorInput", open, "--gains");
  usage("BothGainsAndInput", closed + "--input step:amplitude=1 --sample-time 0.001", "--input.*--gains");
  usage("OpenLoopWithoutSampleTime", open + "--input step:amplitude=1", "--sample-time");
  usage("OpenLoopZeroSampleTime", open + "--input step:amplitude=1 --sample-time 0", "--sample-time");
  usage("ClosedLoopNegativeSampleTime", closed + "--sample-time -0.001", "sample.time");
  usage("ClosedLoopNanSampleTime", closed + "--sample-time nan", "sample.time");
  usage("ZeroDuration", closed + "--duration 0", "duration");
  usage("NegativeDuration", closed + "--duration -2", "duration");
  usage("NanDuration", closed + "--duration nan", "duration");
  usage("TextDuration", closed + "--duration long", "--duration");
  usage("NegativeNoise", closed + "--noise -0.1", "noise");
  usage("NanNoise", closed + "--noise nan", "noise");
  usage("NegativeCountsPerUnit", closed + "--counts-per-unit -5", "counts");
  usage("DisturbanceOneValue", closed + "--disturbance 1", "--disturbance");
  usage("NegativeDisturbanceTime", closed + "--disturbance -1,2", "--disturbance");
  usage("NanDisturbanceAmplitude", closed + "--disturbance 1,nan", "disturbance");
  usage("NanStep", closed + "--step nan", "step");
  usage("InfiniteStep", closed + "--step inf", "step");
  usage("NanStepTime", closed + "--step-time nan", "step.time");
  usage("InfiniteInitialPosition", closed + "--initial-position inf", "initial.position");
  usage("UnknownSignalKind", open + "--sample-time 0.001 --input sine:amplitude=1", "sine");
  usage("SignalUnknownKey", open + "--sample-time 0.001 --input step:amp=1", "amp");
  usage("SignalNanAmplitude", open + "--sample-time 0.001 --input step:amplitude=nan", "amplitude");
  usage("SignalZeroHold", open + "--sample-time 0.001 --input staircase:levels=1/2,hold=0", "hold");
  usage("SignalTextLevel", open + "--sample-time 0.001 --input staircase:levels=1/x,hold=0.1", "levels");
  usage("BadReferenceSpec", closed + "--reference chirp:amplitude=1", "chirp");
  usage("UnknownReferenceKind", closed + "--reference ramp:x=1", "ramp");  // folded in from test_cli_simulate.cpp
  usage("UnknownOption", closed + "--plot", "--plot");
  usage("MissingOptionValue", closed + "--duration", "--duration");
  c.push_back({"Simulate_OutputInMissingFolder", "simulate --model @/model.json --gains @/gains.json -o @/no_such_dir/run.csv",
               {}, kExitDataError, "no_such_dir/run\\.csv: cannot write", {"no_such_dir"}, {}});
  c.push_back({"Simulate_OutputInUnwritableFolder", "simulate --model @/model.json --gains @/gains.json -o /proc/motortune_run.csv",
               {}, kExitDataError, "/proc/motortune_run\\.csv: cannot write", {}, {}});
  c.push_back({"Simulate_OutputIsAFolder", "simulate --model @/model.json --gains @/gains.json -o @/sub",
               {{"sub/keep.txt", "x"}}, kExitDataError, "sub: cannot write", {}, {}});
  c.push_back({"Simulate_ExistingOutputKeptOnBadModel", "simulate --model @/bad.json --gains @/gains.json -o @/old.csv",
               {{"bad.json", "{\"format\": 1}"}}, kExitDataError, "bad\\.json: format", {}, {"old.csv"}});
  c.push_back({"Simulate_ExistingOutputKeptOnUsageError", closed.substr(0, closed.find("-o")) + "-o @/old.csv --duration -1",
               {}, kExitUsage, "duration", {}, {"old.csv"}});
  // Numerical guards: a run that diverges is an error, never a CSV of inf/nan.
  const std::string unstable_gains = gains_with_controller(R"("kp": 1e6, "ki": 0, "kd": 0, "Ts": 0.01)");
  const std::string linear_model = model_with_plant(R"("K": 4.9, "tau": 0.085)");
  c.push_back({"Simulate_DivergingLoopIsAnError", "simulate --model @/linear.json --gains @/unstable.json -o @/old.csv",
               {{"linear.json", linear_model}, {"unstable.json", unstable_gains}}, kExitDataError,
               "diverge", {}, {"old.csv"}});
  // Without an output limit the controller's u = kp·1e308 overflows (with u_max = 12 the run is finite).
  c.push_back({"Simulate_HugeReferenceIsAnError",
               "simulate --model @/linear.json --gains @/unlimited.json --step 1e308 -o @/run.csv",
               {{"linear.json", linear_model},
                {"unlimited.json", gains_with_controller(R"("kp": 1.735, "ki": 0, "kd": 0.0735, "Ts": 0.001)")}},
               kExitDataError, "diverged: .* at t = ", out, {}});
  c.push_back({"Simulate_DivergingLoopToStdoutIsAnError", "simulate --model @/linear.json --gains @/unstable.json -o -",
               {{"linear.json", linear_model}, {"unstable.json", unstable_gains}}, kExitDataError, "diverge", {}, {}});
  // Issue #16: the output against the inputs, and outputs that are not regular files.
  c.push_back({"Simulate_OutputIsTheModel", closed.substr(0, closed.find("-o")) + "-o @/model.json", {}, kExitUsage,
               "--output '.*model\\.json' is --model", {}, {"model.json"}});
  c.push_back({"Simulate_OutputIsTheGains", closed.substr(0, closed.find("-o")) + "-o @/gains.json", {}, kExitUsage,
               "--output '.*gains\\.json' is --gains", {}, {"gains.json"}});
  c.push_back({"Simulate_OutputLinksToTheModel", closed.substr(0, closed.find("-o")) + "-o @/link.csv",
               {{"link.csv", symlink_to("model.json")}}, kExitUsage, "--output '.*link\\.csv' is --model", {},
               {"model.json"}});
  c.push_back({"Simulate_OutputIsACharacterDevice", closed.substr(0, closed.find("-o")) + "-o @/null",
               {{"null", kNullDevice}}, 0, "", {}, {}});
  c.push_back({"Simulate_OutputIsAFullDevice", closed.substr(0, closed.find("-o")) + "-o @/full",
               {{"full", kFullDevice}}, kExitDataError, "full: cannot write: No space left on device", {}, {}});
  c.push_back({"Simulate_OutputIsAFifoWithoutReader", closed.substr(0, closed.find("-o")) + "-o @/fifo",
               {{"fifo", kFifo}}, kExitDataError, "fifo: cannot write: a FIFO with no reader", {}, {}});
  c.push_back({"Simulate_OutputIsASymlink", closed.substr(0, closed.find("-o")) + "-o @/link.csv",
               {{"link.csv", symlink_to("target.csv")}}, 0, "", {}, {}});
  c.push_back({"Simulate_OutputIsASymlinkToAFolder", closed.substr(0, closed.find("-o")) + "-o @/link.csv",
               {{"link.csv", symlink_to("sub")}, {"sub/keep.txt", "x"}}, kExitDataError,
               "link\\.csv: cannot write: Is a directory", {}, {}});
  c.push_back({"Simulate_CsvToFullStdout", closed.substr(0, closed.find("-o")) + "-o - >/dev/full", {}, kExitDataError,
               "stdout: cannot write: No space left on device", {}, {}});
  c.push_back({"Simulate_CsvToClosedStdout", closed.substr(0, closed.find("-o")) + "-o - >&-", {}, kExitDataError,
               "stdout: cannot write: Bad file descriptor", {}, {}});
  // Bounds: a seed that is not a whole number >= 0, a run the CSV could not hold.
  usage("NegativeSeed", closed + "--seed -1", "--seed must be >= 0");
  usage("TooManySamples", closed + "--duration 1e6", "--duration 1e\\+06 s at the sample time 0\\.001 s .* at most 5e\\+06");
  usage("TooManyOpenLoopSamples", open + "--sample-time 1e-9 --input step:amplitude=1",
        "--duration 2 s at the sample time 1e-09 s \\(--sample-time\\)");
  for (const FileRow& row : model_range_rows())
    c.push_back({"Simulate_" + row.name, "simulate --gains @/gains.json -o @/run.csv --model @/bad.json",
                 {{"bad.json", row.content}}, kExitDataError, row.message, out, {}});
  for (const FileRow& row : gains_range_rows())
    c.push_back({"Simulate_" + row.name, "simulate --model @/model.json -o @/run.csv --gains @/bad_gains.json",
                 {{"bad_gains.json", row.content}}, kExitDataError, row.message, out, {}});
  return c;
}

std::vector<BadInputCase> metrics_cases() {
  std::vector<BadInputCase> c;
  add_log_cases(c, "Metrics", "metrics", "", {}, {}, true);
  const std::string run = "metrics @/step.csv ";
  auto usage = [&](const std::string& name, const std::string& args, const std::string& message) {
    c.push_back({"Metrics_" + name, run + args, {}, kExitUsage, message, {}, {}});
  };
  usage("ZeroUMax", "--u-max 0", "--u-max");
  usage("NegativeUMax", "--u-max -12", "--u-max");
  usage("NanUMax", "--u-max nan", "--u-max");
  usage("ZeroSettlingBand", "--settling-band 0", "--settling-band");
  usage("SettlingBandAboveOne", "--settling-band 1.5", "--settling-band");
  usage("NanSettlingBand", "--settling-band nan", "--settling-band");
  usage("TextSettlingBand", "--settling-band two", "--settling-band");
  usage("UnknownOption", "--plot", "--plot");
  usage("MissingOptionValue", "--reference", "--reference");
  c.push_back({"Metrics_NoLog", "metrics --json", {}, kExitUsage, "log", {}, {}});
  c.push_back({"Metrics_NoArguments", "metrics", {}, kExitUsage, "log", {}, {}});  // from test_cli_metrics.cpp
  c.push_back({"Metrics_UnknownInputColumn", run + "--input volts", {}, kExitDataError, "step\\.csv: unknown column 'volts'",
               {}, {}});
  c.push_back({"Metrics_NonNumericInput", "metrics @/bad.csv --input input",
               {{"bad.csv", step_log_with_row("0.003,1,x,0.7")}}, kExitDataError, "bad\\.csv:5:3: not a number", {}, {}});
  // Issue #16: what a message may quote of a cell, inputs that never end or are too large.
  c.push_back({"Metrics_HugeCellQuotedShortly", "metrics @/bad.csv",
               {{"bad.csv", step_log_with_row("0.003,1,1," + std::string(1000000, 'x'))}}, kExitDataError,
               "bad\\.csv:5:4: not a number: 'x{80}… \\(1000000 bytes\\)' in column 'output'", {}, {}});
  c.push_back({"Metrics_ControlCharactersEscaped", "metrics @/bad.csv",
               {{"bad.csv", step_log_with_row("0.003,1,1,\x1b[31m\x7f")}}, kExitDataError,
               "bad\\.csv:5:4: not a number: '\\\\x1B\\[31m\\\\x7F'", {}, {}});
  c.push_back({"Metrics_InvalidUtf8Escaped", "metrics @/bad.csv",
               {{"bad.csv", step_log_with_row("0.003,1,1,\xC3(\xE2\x82\xAC")}}, kExitDataError,
               "not a number: '\\\\xC3\\(€'", {}, {}});
  c.push_back({"Metrics_NulBytes", "metrics @/bad.csv",
               {{"bad.csv", "time,reference,input,output\n0,1,1," + std::string(2, '\0') + "\n"}}, kExitDataError,
               "bad\\.csv: not a text file: NUL byte at offset 34", {}, {}});
  c.push_back({"Metrics_Utf16Log", "metrics @/u16.csv", {{"u16.csv", std::string("\xFE\xFF\0t\0i\0m\0e\0\n", 12)}},
               kExitDataError, "u16\\.csv: the file is UTF-16 text", {}, {}});
  c.push_back({"Metrics_LogIsDevZero", "metrics /dev/zero", {}, kExitDataError, "/dev/zero: cannot read: a character device",
               {}, {}});
  c.push_back({"Metrics_LogIsACharacterDevice", "metrics @/dev", {{"dev", kNullDevice}}, kExitDataError,
               "dev: cannot read: a character device", {}, {}});
  c.push_back({"Metrics_LogLargerThanTheLimit", "metrics @/huge.csv", {{"huge.csv", sparse_file(257u << 20)}},
               kExitDataError, "huge\\.csv: cannot read: 257\\.0 MiB is more than the 256\\.0 MiB", {}, {}});
  c.push_back({"Metrics_UnknownColumnNamesQuotedShortly", "metrics @/step.csv --output " + std::string(500, 'y'), {},
               kExitDataError, "unknown column 'y{80}… \\(500 bytes\\)'", {}, {}});
  c.push_back({"Metrics_JsonToFullStdout", "metrics @/step.csv --json >/dev/full", {}, kExitDataError,
               "stdout: cannot write: No space left on device", {}, {}});
  c.push_back({"Metrics_TableToClosedStdout", "metrics @/step.csv >&-", {}, kExitDataError,
               "stdout: cannot write: Bad file descriptor", {}, {}});
  return c;
}

std::vector<BadInputCase> design_cases() {
  std::vector<BadInputCase> c;
  const std::vector<std::string> out = {"gains.json"};
  auto usage = [&](const std::string& name, const std::string& args, const std::string& message) {
    c.push_back({"Design_" + name, "design " + args + " -o @/gains.json", {}, kExitUsage, message, out, {}});
  };
  c.push_back({"Design_NoMethod", "design", {}, kExitUsage, "design needs a method: pd, pid or standard", {}, {}});
  usage("UnknownMethod", "lqr --q 1", "not expected: .*lqr");
  usage("PdMissingZeta", "pd --wn 15", "--zeta");
  usage("PdMissingWnValue", "pd --zeta 0.6 --wn", "--wn");
  usage("PdTextZeta", "pd --zeta high --wn 15", "--zeta");
  usage("PdNegativeZeta", "pd --zeta -0.6 --wn 15", "zeta");
  usage("PdNanZeta", "pd --zeta nan --wn 15", "zeta");
  usage("PdZeroWn", "pd --zeta 0.6 --wn 0", "wn");
  usage("PdInfiniteWn", "pd --zeta 0.6 --wn inf", "wn");
  usage("PdNotRealizable", "pd --zeta 0.1 --wn 1", "2·zeta·wn·tau > 1");
  // Folded in from test_cli_design.cpp: the message gives the numbers; a missing --wn.
  usage("PdNotRealizableGivesTheNumbers", "pd --zeta 0.5 --wn 5", "2·zeta·wn·tau > 1 \\(here 2·0\\.5·5·0\\.085 = 0\\.425\\)");
  usage("PdMissingWn", "pd --zeta 0.6", "--wn");
  usage("ZeroK", "pd --zeta 0.6 --wn 15 --K 0", "--K");
  usage("NanK", "pd --zeta 0.6 --wn 15 --K nan", "--K");
  usage("NegativeTau", "pd --zeta 0.6 --wn 15 --tau -0.085", "--tau");
  usage("NegativeDelay", "pd --zeta 0.6 --wn 15 --delay -0.01", "--delay");
  usage("ZeroTs", "pd --zeta 0.6 --wn 15 --Ts 0", "Ts");
  usage("NanTs", "pd --zeta 0.6 --wn 15 --Ts nan", "Ts");
  usage("NegativeTf", "pd --zeta 0.6 --wn 15 --Tf -0.001", "Tf");
  usage("ZeroUMax", "pd --zeta 0.6 --wn 15 --u-max 0", "u_max");
  usage("NanSetpointWeight", "pd --zeta 0.6 --wn 15 --setpoint-weight nan", "setpoint_weight");
  usage("UnknownAntiWindup", "pd --zeta 0.6 --wn 15 --anti-windup sometimes", "--anti-windup");
  usage("UnknownDerivativeOn", "pd --zeta 0.6 --wn 15 --derivative-on reference", "--derivative-on");
  usage("PdUnknownOption", "pd --zeta 0.6 --wn 15 --p0 2", "--p0");
  usage("PidMissingP0", "pid --zeta 0.6 --wn 15", "--p0");
  usage("PidNegativeP0", "pid --zeta 0.6 --wn 15 --p0 -1", "p0");
  usage("PidNotRealizable", "pid --zeta 0.1 --wn 1 --p0 0.5 --tau 0.085", "tau·\\(2·zeta·wn \\+ p0\\) > 1");
  usage("StandardMissingKp", "standard --Ti 0.31", "--kp");
  usage("StandardZeroKp", "standard --kp 0", "kp");
  usage("StandardZeroTi", "standard --kp 2.9 --Ti 0", "Ti");
  usage("StandardNegativeTd", "standard --kp 2.9 --Td -0.08", "Td");
  usage("StandardNanTd", "standard --kp 2.9 --Td nan", "Td");
  for (auto& k : model_file_cases("Design", "design pd --zeta 0.6 --wn 15 -o @/gains.json --model", "", out, {}))
    c.push_back(k);
  c.erase(c.end() - 10, c.end());
  c.push_back({"Design_OutputInMissingFolder", "design pd --zeta 0.6 --wn 15 -o @/no_such_dir/gains.json", {},
               kExitDataError, "no_such_dir/gains\\.json: cannot write", {"no_such_dir"}, {}});
  c.push_back({"Design_OutputInUnwritableFolder", "design pd --zeta 0.6 --wn 15 -o /proc/motortune_gains.json", {},
               kExitDataError, "/proc/motortune_gains\\.json: cannot write", {}, {}});
  c.push_back({"Design_OutputMissingValue", "design pd --zeta 0.6 --wn 15 -o", {}, kExitUsage, "--output", {}, {}});
  c.push_back({"Design_ExistingOutputKeptOnUsageError", "design pd --zeta 0.1 --wn 1 -o @/old.json", {}, kExitUsage,
               "zeta", {}, {"old.json"}});
  c.push_back({"Design_ExistingOutputKeptOnBadModel", "design pd --zeta 0.6 --wn 15 --model @/bad.json -o @/old.json",
               {{"bad.json", model_with_plant(R"("K": 4.9)")}}, kExitDataError, "bad\\.json: plant\\.tau: missing", {},
               {"old.json"}});
  // Issue #16: absurd values are refused by their option at once (the margin search never hangs).
  usage("AbsurdDelay", "pd --zeta 0.6 --wn 15 --delay 1e300", "--delay must be <= 1e9 s");
  usage("SubnormalK", "pd --zeta 0.6 --wn 15 --K 5e-324", "--K must be between 1e-15 and 1e15");
  usage("TinyTau", "pd --zeta 0.6 --wn 15 --tau 1e-300", "--tau must be between 1e-15 and 1e15");
  usage("AbsurdTs", "pd --zeta 0.6 --wn 15 --Ts 1e12", "--Ts: Ts must be between 1e-15 and 1e9 s");
  usage("TinyUMax", "pd --zeta 0.6 --wn 15 --u-max 1e-300", "--u-max: u_max must be between 1e-15 and 1e15");
  usage("HugeTf", "pd --zeta 0.6 --wn 15 --Tf 1e300", "--Tf: Tf must be <= 1e15");
  usage("StandardHugeKd", "standard --kp 1 --Td 1e100", "controller: the design gives kd must be within \\+-1e15");
  c.push_back({"Design_OutputIsTheModel", "design pd --zeta 0.6 --wn 15 --model @/model.json -o @/model.json", {},
               kExitUsage, "--output '.*model\\.json' is --model", {}, {"model.json"}});
  c.push_back({"Design_OutputIsAFullDevice", "design pd --zeta 0.6 --wn 15 -o @/full", {{"full", kFullDevice}},
               kExitDataError, "full: cannot write: No space left on device", {}, {}});
  c.push_back({"Design_OutputIsACharacterDevice", "design pd --zeta 0.6 --wn 15 -o @/null", {{"null", kNullDevice}},
               0, "", {}, {}});
  c.push_back({"Design_JsonToFullStdout", "design pd --zeta 0.6 --wn 15 --json -o @/gains.json >/dev/full", {},
               kExitDataError, "stdout: cannot write: No space left on device", out, {}});
  c.push_back({"Design_TableToClosedStdout", "design pd --zeta 0.6 --wn 15 -o @/gains.json >&-", {}, kExitDataError,
               "stdout: cannot write: Bad file descriptor", out, {}});
  c.push_back({"Design_HelpToFullStdout", "design pd --help >/dev/full", {}, kExitDataError,
               "stdout: cannot write: No space left on device", {}, {}});
  return c;
}

std::vector<BadInputCase> top_level_cases() {
  return {
      {"Cli_NoCommand", "", {}, kExitUsage, "subcommand", {}, {}},
      {"Cli_UnknownCommand", "fit @/log.csv", {}, kExitUsage, "fit", {}, {}},
      {"Cli_UnknownGlobalOption", "--verbose design pd --zeta 0.6 --wn 15", {}, kExitUsage, "--verbose", {}, {}},
  };
}

std::vector<BadInputCase> all_cases() {
  std::vector<BadInputCase> all;
  for (auto make : {identify_cases, tune_cases, report_cases, autotune_cases, simulate_cases, metrics_cases,
                    design_cases, top_level_cases})
    for (BadInputCase& c : make()) all.push_back(std::move(c));
  return all;
}

/// Makes the node a case asks for (see kSpecial); false when this machine does not allow it.
bool make_special(const fs::path& path, const std::string& what) {
  std::error_code ec;
  if (what.rfind("symlink:", 0) == 0) {
    fs::create_symlink(what.substr(8), path, ec);
    return !ec;
  }
  if (what == "fifo") return ::mkfifo(path.c_str(), 0666) == 0;
  if (what.rfind("chardev:", 0) == 0)
    return ::mknod(path.c_str(), S_IFCHR | 0666, makedev(1, static_cast<unsigned>(std::stoul(what.substr(8))))) == 0;
  if (what.rfind("sparse:", 0) == 0) {
    testing::write_text(path, "");
    fs::resize_file(path, std::stoull(what.substr(7)), ec);
    return !ec;
  }
  return false;
}

/// Whether the node is still what make_special made: a link to the same target, a FIFO, a device.
bool still_special(const fs::path& path, const std::string& what) {
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(path, ec);
  if (what.rfind("symlink:", 0) == 0) return fs::is_symlink(status) && fs::read_symlink(path, ec) == what.substr(8);
  if (what == "fifo") return fs::is_fifo(status);
  if (what.rfind("chardev:", 0) == 0) return fs::is_character_file(status);
  return fs::is_regular_file(status);
}

std::string substitute(std::string text, const std::string& folder) {
  for (std::size_t at = text.find('@'); at != std::string::npos; at = text.find('@', at + folder.size()))
    text.replace(at, 1, folder);
  return text;
}

class BadInput : public ::testing::TestWithParam<BadInputCase> {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(testing::scratch_dir("bad_input"));
    log_ = new std::string(good_log());
    step_log_ = new std::string(good_step_log());
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(*root_, ignored);
    delete root_;
    delete log_;
    delete step_log_;
  }

  static fs::path* root_;
  static std::string* log_;
  static std::string* step_log_;
};

fs::path* BadInput::root_ = nullptr;
std::string* BadInput::log_ = nullptr;
std::string* BadInput::step_log_ = nullptr;

TEST_P(BadInput, FailsWithItsCodeAndMessageAndWritesNothing) {
  const BadInputCase& c = GetParam();
  const fs::path dir = *root_ / c.name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  testing::write_text(dir / "log.csv", *log_);
  testing::write_text(dir / "step.csv", *step_log_);
  testing::write_text(dir / "model.json", kModel);
  testing::write_text(dir / "gains.json", kGains);
  if (c.args.find("/dev/full") != std::string::npos && !fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  std::vector<std::pair<fs::path, std::string>> specials;  // nodes made for the case, and what they are
  for (const auto& [name, content] : c.files) {
    fs::create_directories((dir / name).parent_path());
    if (!content.empty() && content.front() == kSpecial) {
      if (!make_special(dir / name, content.substr(1))) GTEST_SKIP() << "cannot make " << content.substr(1) << " here";
      specials.emplace_back(dir / name, content.substr(1));
    } else {
      testing::write_text(dir / name, content);
    }
  }
  std::vector<std::string> kept_content;
  for (const std::string& name : c.kept) {
    std::error_code missing;
    if (!fs::exists(fs::symlink_status(dir / name, missing))) {
      fs::create_directories((dir / name).parent_path());
      testing::write_text(dir / name, kPreviousOutput);
    }
    kept_content.push_back(testing::slurp(dir / name));
  }
  // Outputs named in `absent` may coincide with a fixture name (gains.json): remove them first.
  for (const std::string& name : c.absent) fs::remove_all(dir / name);

  const testing::CliRun run = testing::run_cli(substitute(c.args, dir.string()));

  EXPECT_NE(run.exit_code, -1) << "crashed; stderr:\n" << run.err;
  EXPECT_EQ(run.exit_code, c.exit_code) << "stderr:\n" << run.err << "stdout:\n" << run.out;
  const std::regex message(substitute(c.message, dir.string()));
  EXPECT_TRUE(std::regex_search(run.err, message)) << "stderr lacks /" << c.message << "/:\n" << run.err;
  EXPECT_EQ(run.err.find("internal error"), std::string::npos) << run.err;
  if (c.exit_code != 0 && (c.exit_code != kExitUsage || run.err.find("motortune: error:") != std::string::npos)) {
    // Library errors are one line "motortune: error: …"; CLI11's own usage messages have their format.
    EXPECT_NE(run.err.find("error"), std::string::npos) << run.err;
  }
  // A message quotes at most ~80 bytes of what it names: no line of stderr runs to kilobytes.
  EXPECT_LT(run.err.size(), 4000u) << run.err.substr(0, 4000);
  for (const std::string& name : c.absent) EXPECT_FALSE(fs::exists(dir / name)) << name << " was written";
  for (std::size_t i = 0; i < c.kept.size(); ++i)
    EXPECT_EQ(testing::slurp(dir / c.kept[i]), kept_content[i]) << c.kept[i] << " was changed by the run";
  for (const auto& [node, what] : specials) EXPECT_TRUE(still_special(node, what)) << node << " is no longer " << what;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name.find(".tmp") == std::string::npos && name.find(".bak.") == std::string::npos)
        << "temporary file left behind: " << entry.path();
  }
  for (const auto& entry : fs::directory_iterator("/proc", fs::directory_options::skip_permission_denied))
    if (entry.path().filename().string().find("motortune") != std::string::npos)
      ADD_FAILURE() << "left behind: " << entry.path();
}

INSTANTIATE_TEST_SUITE_P(Cli, BadInput, ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<BadInputCase>& case_info) { return case_info.param.name; });

TEST(BadInputMatrix, CoversEveryCommandAndHasUniqueNames) {
  const std::vector<BadInputCase> cases = all_cases();
  std::set<std::string> names;
  for (const BadInputCase& c : cases) EXPECT_TRUE(names.insert(c.name).second) << "duplicate case " << c.name;
  for (const char* command : {"identify", "tune", "report", "autotune", "simulate", "metrics", "design"}) {
    int count = 0;
    for (const BadInputCase& c : cases) count += c.args.rfind(command, 0) == 0 ? 1 : 0;
    EXPECT_GE(count, 15) << command;
  }
}

// ---- numerical guards --------------------------------------------------------------------------------

class NumericalGuards : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::scratch_dir(std::string("guards_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

TEST_F(NumericalGuards, JsonFileWriterRefusesNonFiniteNumbersNamingThePointer) {
  PlantModel plant;
  plant.K = std::numeric_limits<double>::quiet_NaN();  // what a diverged fit would hand over
  try {
    (void)io::dump_json_checked(io::model_to_json(plant), "model.json");
    ADD_FAILURE() << "a NaN K was written";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "model.json: /plant/K: nan is not a finite number (nothing written)");
  }
  nlohmann::json nested = {{"a", {{"b/c", {1.0, -std::numeric_limits<double>::infinity()}}}}};
  try {
    (void)io::dump_json_checked(nested, "x.json");
    ADD_FAILURE() << "-inf was written";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "x.json: /a/b~1c/1: -inf is not a finite number (nothing written)");
  }
  // An unlimited u_max is spelled null by the writer itself: that is not an error.
  EXPECT_NO_THROW((void)io::dump_json_checked(io::model_to_json(PlantModel{}), "model.json"));
}

TEST_F(NumericalGuards, IdentifyRefusesAnInputThatNeverChanges) {
  // A constant input: K and the offset cannot be told apart (the covariance would be singular).
  std::string log = "time,input,output\n";
  for (int k = 0; k < 200; ++k) log += std::to_string(0.001 * k) + ",2," + std::to_string(0.01 * k * k * 1e-3) + "\n";
  testing::write_text(path("constant.csv"), log);
  const testing::CliRun run =
      testing::run_cli("identify '" + path("constant.csv") + "' --friction none -o '" + path("model.json") + "'");
  EXPECT_EQ(run.exit_code, kExitDataError) << run.err;
  EXPECT_NE(run.err.find("constant.csv: the input"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("never changes"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(path("model.json")));
}

TEST_F(NumericalGuards, IdentifyFlagsParametersThatTheLogCannotSeparate) {
  // One positive step: the motor never reverses, so Coulomb friction and the input offset shift the
  // input by the same constant and cannot be separated (collinear columns of the Jacobian).
  PlantModel plant;
  plant.K = 4.9;  // lab report
  plant.tau = 0.085;
  plant.coulomb = 0.3;
  plant.static_friction = 0.3;
  SimulationOptions options;
  options.duration = 0.5;
  const Trajectory step = simulate_open_loop(plant, make_step(3.0, 0.1), 0.001, options);
  testing::write_text(path("step.csv"), io::format_csv({"time", "input", "output"}, {&step.time, &step.input, &step.output}));
  const testing::CliRun run =
      testing::run_cli("identify '" + path("step.csv") + "' --friction coulomb -o '" + path("model.json") + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json model = nlohmann::json::parse(testing::slurp(path("model.json")));
  // Never an unqualified stddev for coulomb and offset: either they are null and a warning names them
  // (the covariance, or the pair that cannot be told apart), or a warning names the near-singular
  // pair, or coulomb sits at its bound 0 and a warning says so. (Measured: a single step of one
  // amplitude shows only K·(3 − Vc − offset), a flat valley of exact fits; the fit ends at its edge
  // Vc = 0, where the Jacobian cannot see the valley beyond the bound, and says so; the motor never
  // reversing is warned about in every case.)
  IdentifyResult typed;  // (the typed warnings read back, asserted by kind)
  typed.warnings = io::warnings_from_json(model, "model.json");
  const std::string warnings = model["warnings"].dump(2);
  const nlohmann::json& stddev = model["stddev"];
  ASSERT_TRUE(stddev.contains("coulomb")) << model.dump(2);
  ASSERT_TRUE(stddev.contains("offset")) << model.dump(2);
  EXPECT_TRUE(typed.has_warning(WarningKind::kNoReversal)) << warnings;
  if (stddev["coulomb"].is_null() || stddev["offset"].is_null()) {
    EXPECT_TRUE(typed.has_warning(WarningKind::kCovarianceUnavailable) ||
                (typed.has_warning(WarningKind::kUnresolvedParameters, "coulomb") &&
                 typed.has_warning(WarningKind::kUnresolvedParameters, "offset")))
        << warnings;
    EXPECT_NE(run.out.find("warning: "), std::string::npos) << run.out;
  } else if (typed.has_warning(WarningKind::kParameterAtBound, "coulomb")) {
    EXPECT_NE(run.out.find("warning: coulomb is at its bound 0"), std::string::npos) << run.out;
  } else {
    EXPECT_TRUE(typed.has_warning(WarningKind::kHighCorrelation)) << warnings;
    EXPECT_NE(run.out.find("warning: |correlation("), std::string::npos) << run.out;
  }
  EXPECT_EQ(testing::slurp(path("model.json")).find("nan"), std::string::npos);
  EXPECT_EQ(testing::slurp(path("model.json")).find("inf"), std::string::npos);
}

TEST_F(NumericalGuards, TuneReportsAnEvaluationBudgetStopAsNotConverged) {
  testing::write_text(path("model.json"), kModel);
  const testing::CliRun run =
      testing::run_cli("tune '" + path("model.json") + "' --max-evaluations 12 -o '" + path("gains.json") + "'");
  ASSERT_TRUE(run.exit_code == 0 || run.exit_code == 3) << run.err;
  EXPECT_NE(run.out.find("note: the search did not converge (it ran out of evaluations)"), std::string::npos)
      << run.out;
  const nlohmann::json gains = nlohmann::json::parse(testing::slurp(path("gains.json")));
  EXPECT_EQ(gains["search"]["termination"], "budget");
  EXPECT_EQ(gains["search"]["converged"], false);
  EXPECT_LE(gains["evaluations"].get<int>(), 12);
}

// ---- issue #16: outputs a user can trust under faults (runs that succeed, timing, memory, races) ----

class OutputFaults : public NumericalGuards {};

/// Runs a shell command line; returns its exit code (-1: it did not exit normally).
int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string cli() { return std::string("'") + MOTORTUNE_CLI + "'"; }

TEST_F(OutputFaults, ASymlinkOutputIsKeptAndItsTargetWritten) {
  testing::write_text(path("model.json"), kModel);
  testing::write_text(path("gains.json"), kGains);
  testing::write_text(path("target.csv"), "old\n");
  fs::create_symlink("target.csv", path("link.csv"));
  const testing::CliRun run = testing::run_cli("simulate --model '" + path("model.json") + "' --gains '" +
                                               path("gains.json") + "' --duration 0.05 -o '" + path("link.csv") + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(path("link.csv"))));
  EXPECT_EQ(testing::slurp(path("target.csv")).rfind("time,reference,input,output,velocity\n", 0), 0u);
}

TEST_F(OutputFaults, AFifoOutputWithAReaderGetsTheWholeLog) {
  testing::write_text(path("model.json"), kModel);
  testing::write_text(path("gains.json"), kGains);
  ASSERT_EQ(::mkfifo(path("pipe").c_str(), 0666), 0);
  const int reader = ::open(path("pipe").c_str(), O_RDONLY | O_NONBLOCK);  // the reader is there first
  ASSERT_GE(reader, 0);
  // 0.05 s: 51 rows, well within the pipe's buffer, so the writer never waits for this reader.
  const testing::CliRun run = testing::run_cli("simulate --model '" + path("model.json") + "' --gains '" +
                                               path("gains.json") + "' --duration 0.05 -o '" + path("pipe") + "'");
  std::string got;
  char buffer[4096];
  for (ssize_t n; (n = ::read(reader, buffer, sizeof buffer)) > 0;) got.append(buffer, static_cast<std::size_t>(n));
  ::close(reader);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(std::count(got.begin(), got.end(), '\n'), 52);
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(path("pipe"))));
}

TEST_F(OutputFaults, ALongDelayIsSimulatedInLittleMemory) {
  // A model delay of 1e5 s used to size the delay line by the delay (10^8 samples, 0.8-2.6 GB) for a
  // 2 s run; it is sized by the run now. This test's process has no other children: the peak RSS of
  // the waited-for children is this run's.
  testing::write_text(path("delayed.json"), model_with_plant(R"("K": 4.9, "tau": 0.085, "delay": 1e5, "u_max": 12)"));
  testing::write_text(path("gains.json"), kGains);
  const int code = shell(cli() + " simulate --model '" + path("delayed.json") + "' --gains '" + path("gains.json") +
                         "' --duration 2 -o '" + path("run.csv") + "' >/dev/null 2>&1");
  ASSERT_EQ(code, 0);
  struct rusage usage{};
  ASSERT_EQ(::getrusage(RUSAGE_CHILDREN, &usage), 0);
  EXPECT_LT(usage.ru_maxrss, 400 * 1024) << "peak RSS " << usage.ru_maxrss / 1024 << " MB";  // KiB
  // The command never reaches the motor within the run: the angle stays 0.
  const std::string csv = testing::slurp(path("run.csv"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 2002);
  EXPECT_NE(csv.find("\n2,1,"), std::string::npos);
}

TEST_F(OutputFaults, TheMarginSearchEndsAtOnceWhateverTheDelayOrSampleTime) {
  const auto started = std::chrono::steady_clock::now();
  // Refused by name at once:
  testing::CliRun run = testing::run_cli("design pd --zeta 0.6 --wn 15 --delay 1e300");
  EXPECT_EQ(run.exit_code, kExitUsage) << run.err;
  // Accepted, and bounded (the phase winds through ~1e10 lines of -180 deg over the grid):
  for (const char* args : {"--Ts 1e6", "--delay 1e9", "--delay 1e6 --Ts 1e9"}) {
    run = testing::run_cli(std::string("design pd --zeta 0.6 --wn 15 --json ") + args);
    EXPECT_EQ(run.exit_code, 0) << args << ": " << run.err;
    EXPECT_TRUE(nlohmann::json::accept(run.out)) << args;
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), 10.0);
}

TEST_F(OutputFaults, ConcurrentAutotuneRunsIntoOneFolderLeaveOneRunsSet) {
  testing::write_text(path("log.csv"), good_log());
  const std::string out = path("out");
  // Two runs that differ in every file: the model's input unit, the gains' spec, the report's title.
  const auto command = [&](char run) {
    const std::string overshoot = run == 'A' ? "3" : "7";
    return cli() + " autotune '" + path("log.csv") + "' --out '" + out + "' -q --max-evaluations 20 --u-max 12" +
           " --input-unit V" + run + " --max-overshoot " + overshoot + " --title RUN-" + run + " >/dev/null 2>&1";
  };
  for (int round = 0; round < 3; ++round) {
    const std::string both = "(" + command('A') + "; echo $? > '" + path("rc_a") + "') & (" + command('B') +
                             "; echo $? > '" + path("rc_b") + "'); wait";
    ASSERT_EQ(shell(both), 0);
    for (const char* rc : {"rc_a", "rc_b"}) {
      const std::string code = testing::slurp(path(rc));
      EXPECT_TRUE(code == "0\n" || code == "3\n") << rc << " = " << code;
    }
    const nlohmann::json model = nlohmann::json::parse(testing::slurp(out + "/model.json"));
    const nlohmann::json gains = nlohmann::json::parse(testing::slurp(out + "/gains.json"));
    const std::string report = testing::slurp(out + "/report.html");
    const char run = model["units"]["input"] == "VA" ? 'A' : 'B';
    EXPECT_EQ(gains["spec"]["max_overshoot"].get<double>(), run == 'A' ? 3.0 : 7.0) << "round " << round;
    EXPECT_NE(report.find(std::string("RUN-") + run), std::string::npos) << "round " << round;
    EXPECT_EQ(report.find(std::string("RUN-") + (run == 'A' ? 'B' : 'A')), std::string::npos) << "round " << round;
    for (const auto& entry : fs::directory_iterator(out))
      EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  }
}

TEST_F(OutputFaults, AutotuneWithAnUnwritableReportLeavesTheOldSet) {
  // DIR/report.html a folder: refused before the work; the old model.json as it was, no gains.json.
  testing::write_text(path("log.csv"), good_log());
  fs::create_directories(path("out/report.html"));
  testing::write_text(path("out/model.json"), "old model\n");
  const testing::CliRun run =
      testing::run_cli("autotune '" + path("log.csv") + "' --out '" + path("out") + "' -q --max-evaluations 20 --u-max 12");
  EXPECT_EQ(run.exit_code, kExitDataError) << run.err;
  EXPECT_NE(run.err.find("report.html: cannot write"), std::string::npos) << run.err;
  EXPECT_EQ(testing::slurp(path("out/model.json")), "old model\n");
  EXPECT_FALSE(fs::exists(path("out/gains.json")));
}

}  // namespace
}  // namespace motortune
