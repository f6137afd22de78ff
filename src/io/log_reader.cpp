#include "motortune/io/log_reader.hpp"

#include <cctype>
#include <cmath>
#include <map>
#include <string_view>

#include "motortune/error.hpp"
#include "motortune/format.hpp"
#include "motortune/io/files.hpp"
#include "motortune/io/join.hpp"
#include "motortune/io/long_csv.hpp"
#include "motortune/io/sampling.hpp"
#include "motortune/io/signal_spec.hpp"
#include "motortune/io/sysid_json.hpp"
#include "motortune/io/wpilog.hpp"

namespace motortune::io {
namespace {

constexpr std::string_view kAutoTime = "time=auto";

/// The input signal spec with "time=auto" replaced by `onset` [s] (or 0 to validate the syntax).
std::string resolved_signal_spec(const std::string& spec, double onset) {
  std::string out = spec;
  const std::size_t at = out.find(kAutoTime);
  if (at == std::string::npos) return out;
  out.replace(at, kAutoTime.size(), "time=" + format_number(onset, 17));
  return out;
}

bool auto_time(const std::string& spec) { return spec.find(kAutoTime) != std::string::npos; }

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// 1-based column of a selector for messages (the reader has validated it already), resolved in the
// reader's order: a header name (exact, then case-insensitive) before a 1-based index, so a header
// named "2" is that column, not column 2.
std::size_t column_of(const std::string& selector, const CsvData& data) {
  const std::size_t begin = selector.find_first_not_of(" \t");
  const std::size_t end = selector.find_last_not_of(" \t");
  const std::string wanted = begin == std::string::npos ? std::string() : selector.substr(begin, end - begin + 1);
  for (std::size_t j = 0; j < data.header.size(); ++j)
    if (data.header[j] == wanted) return j + 1;
  for (std::size_t j = 0; j < data.header.size(); ++j)
    if (lower(data.header[j]) == lower(wanted)) return j + 1;
  const bool digits = !wanted.empty() && wanted.find_first_not_of("0123456789") == std::string::npos;
  if (digits) {
    try {
      return static_cast<std::size_t>(std::stoul(wanted));
    } catch (const std::exception&) {
      return 0;
    }
  }
  return 0;
}

}  // namespace

void validate_log_spec(const LogSpec& o) {
  const auto check_scale = [](double scale, const char* flag) {
    if (!(std::isfinite(scale) && scale != 0.0)) throw InvalidArgument(std::string(flag) + " must be finite and non-zero");
  };
  check_scale(o.input_scale, "--input-scale");
  check_scale(o.output_scale, "--output-scale");
  check_scale(o.time_scale, "--time-scale");
  if (o.sample_time != 0.0 && !(std::isfinite(o.sample_time) && o.sample_time > 0.0))
    throw InvalidArgument("--sample-time must be finite and > 0");
  if (!o.input_signal.empty()) {
    try {
      (void)parse_signal_spec(resolved_signal_spec(o.input_signal, 0.0));
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(std::string("--input-signal: ") + e.what());
    }
  }
  if (o.long_format) {
    if (!o.output_file.empty()) throw InvalidArgument("--long and --output-file cannot be combined");
    if (o.sample_time != 0.0) throw InvalidArgument("--long and --sample-time cannot be combined: the file has timestamps");
  }
  if (!o.output_file.empty() && o.sample_time != 0.0)
    throw InvalidArgument("--output-file and --sample-time cannot be combined: the files are joined on their time columns");
}

CsvRequest log_csv_request(const LogSpec& o) {
  CsvRequest request;
  if (o.sample_time == 0.0) {
    request.numeric.push_back(o.time);
    request.blanks.push_back(BlankCells::kReject);
  }
  if (o.input_signal.empty()) {
    request.numeric.push_back(o.input);
    request.blanks.push_back(BlankCells::kForwardFill);  // a command holds until the next one
  }
  request.numeric.push_back(o.output);
  request.blanks.push_back(BlankCells::kDropRow);  // a measurement is only known where it was taken
  request.text = o.segment;
  return request;
}

void append_experiments(const LogSpec& o, const std::string& path, const CsvData& data,
                        std::vector<Experiment>& experiments) {
  const bool generated_time = o.sample_time != 0.0;
  const bool signal_input = !o.input_signal.empty();
  const std::size_t time_index = 0;
  const std::size_t input_index = generated_time ? 0 : 1;
  const std::size_t output_index = signal_input ? input_index : input_index + 1;
  // Rows grouped by segment label, in order of first appearance; file order within a group.
  std::vector<std::string> labels;
  std::map<std::string, std::size_t> group;
  const std::size_t first_new = experiments.size();
  for (std::size_t i = 0; i < data.rows(); ++i) {
    const std::string label = o.segment.empty() ? std::string() : data.text[i];
    auto [it, inserted] = group.emplace(label, experiments.size() + labels.size());
    if (inserted) labels.push_back(label);
  }
  for (const std::string& label : labels) {
    Experiment e;
    e.source = o.segment.empty() ? path : path + " [" + o.segment + "=" + label + "]";
    e.time_column = generated_time ? 0 : column_of(o.time, data);
    e.input_column = signal_input ? 0 : column_of(o.input, data);
    e.output_column = column_of(o.output, data);
    experiments.push_back(std::move(e));
  }
  for (std::size_t i = 0; i < data.rows(); ++i) {
    const std::string label = o.segment.empty() ? std::string() : data.text[i];
    Experiment& e = experiments[group.at(label)];
    e.time.push_back(generated_time ? static_cast<double>(i) * o.sample_time
                                    : data.numeric[time_index][i] * o.time_scale);
    if (!signal_input) e.input.push_back(data.numeric[input_index][i] * o.input_scale);
    e.output.push_back(data.numeric[output_index][i] * o.output_scale);
    e.line.push_back(data.line[i]);
  }
  if (!signal_input) return;
  // The input is the signal at each sample's time (seconds, after --time-scale); time=auto is the onset
  // of motion of each run's output. The signal is in input units: --input-scale applies to it too.
  const bool position = o.output_kind == OutputKind::kPosition;
  for (std::size_t x = first_new; x < experiments.size(); ++x) {
    Experiment& e = experiments[x];
    double onset = 0.0;
    if (auto_time(o.input_signal)) {
      onset = detect_motion_onset(e.time, e.output, position);
      if (!std::isfinite(onset))
        throw DataError(e.source + ": --input-signal time=auto: the output never moves from its first value, "
                        "so there is no onset of motion to place the step at; give time=SECONDS");
    }
    // The signal's clock starts at the run's first sample (a micros() log starts at power-up): a
    // step at time=1 is one second into the log.
    const double t0 = e.time.empty() ? 0.0 : e.time.front();
    const Signal signal = parse_signal_spec(resolved_signal_spec(o.input_signal, onset - t0));
    e.input.reserve(e.time.size());
    for (double t : e.time) e.input.push_back(signal.at(t - t0) * o.input_scale);
  }
}

namespace {

/// A series as a two-column table {time, value} (an output with --input-signal).
CsvData series_table(const std::string& source, const TimeSeries& s) {
  CsvData data;
  data.source = source;
  data.has_header = true;
  data.header = {"time", s.name};
  data.numeric_names = data.header;
  data.numeric = {s.time, s.value};
  data.line = s.where;
  std::size_t kept = 0;  // equal timestamps: the last one counts (as join_on_time does)
  for (std::size_t i = 0; i < data.line.size(); ++i) {
    if (kept > 0 && data.numeric[0][kept - 1] == data.numeric[0][i]) --kept;
    data.numeric[0][kept] = data.numeric[0][i];
    data.numeric[1][kept] = data.numeric[1][i];
    data.line[kept] = data.line[i];
    ++kept;
  }
  data.numeric[0].resize(kept);
  data.numeric[1].resize(kept);
  data.line.resize(kept);
  return data;
}

/// Experiments of signals read at their own instants (WPILog entries, long-format keys, two files):
/// joined, then the usual scales and --input-signal. `line_numbers`: the table's numbers are file
/// lines (CSV) rather than record numbers (WPILog), so messages may cite them.
void append_joined(const LogSpec& o, const std::string& path, const TimeSeries* input,
                   const TimeSeries& output, bool line_numbers, std::vector<Experiment>& experiments) {
  LogSpec joined = o;
  joined.sample_time = 0.0;
  joined.segment.clear();
  // Move-assigned (not copied from a literal: gcc 12 -O3 then warns a false -Wrestrict).
  joined.time = std::string("1");
  joined.output = std::string(input ? "3" : "2");
  joined.input = std::string("2");
  const CsvData data = input ? join_on_time(path, *input, output) : series_table(path, output);
  const std::size_t first = experiments.size();
  append_experiments(joined, path, data, experiments);
  for (std::size_t x = first; x < experiments.size(); ++x) {
    Experiment& e = experiments[x];
    e.time_column = e.input_column = e.output_column = 0;  // the table's columns are not the file's
    if (!line_numbers) e.line.clear();  // record numbers: messages say "sample N", not a misleading line
  }
}

void append_wpilog(const LogSpec& o, const std::string& path, std::string_view bytes,
                   std::vector<Experiment>& experiments) {
  if (o.sample_time != 0.0) throw InvalidArgument("--sample-time: " + path + " is a WPILog, whose records have timestamps");
  if (!o.segment.empty()) throw InvalidArgument("--segment: " + path + " is a WPILog; it has no segment column");
  const bool signal_input = !o.input_signal.empty();
  if (!signal_input && o.input == o.output)
    throw InvalidArgument("--input and --output name the same entry '" + o.input + "'");
  std::vector<std::string> names;
  if (!signal_input) names.push_back(o.input);
  names.push_back(o.output);
  const WpilogData log = parse_wpilog(bytes, path, names);
  auto to_series = [](const WpilogSeries& s) {
    TimeSeries t;
    t.name = s.name;
    t.time = s.time;
    t.value = s.value;
    t.where = s.record;
    return t;
  };
  const TimeSeries output = to_series(log.series.back());
  if (signal_input) {
    append_joined(o, path, nullptr, output, false, experiments);
  } else {
    const TimeSeries input = to_series(log.series.front());
    append_joined(o, path, &input, output, false, experiments);
  }
}

void append_sysid(const LogSpec& o, const std::string& path, std::string_view text,
                  std::vector<Experiment>& experiments) {
  const SysIdData sysid = parse_sysid_json(text, path);
  const bool velocity = o.output_kind == OutputKind::kVelocity;
  for (const SysIdRun& run : sysid.runs) {
    Experiment e;
    e.source = path + " [test=" + run.test + "]";
    const std::vector<double>& y = velocity ? run.velocity : run.position;
    for (std::size_t i = 0; i < run.time.size(); ++i) {
      e.time.push_back(run.time[i] * o.time_scale);
      e.input.push_back(run.voltage[i] * o.input_scale);
      e.output.push_back(y[i] * o.output_scale);
    }
    experiments.push_back(std::move(e));
  }
}

void append_long(const LogSpec& o, const std::string& path, std::vector<Experiment>& experiments) {
  LongCsvRequest request;
  request.time = o.long_format->time;
  request.key = o.long_format->key;
  request.value = o.long_format->value;
  const bool signal_input = !o.input_signal.empty();
  if (!signal_input) {
    if (o.input == o.output) throw InvalidArgument("--input and --output name the same key '" + o.input + "'");
    request.keys.push_back(o.input);
  }
  request.keys.push_back(o.output);
  const std::vector<TimeSeries> series = read_long_csv(path, request);
  append_joined(o, path, signal_input ? nullptr : &series.front(), series.back(), true, experiments);
}

/// The main file (time, input) and --output-file (time, output), joined.
void append_two_files(const LogSpec& o, const std::string& path, const std::string& input_text,
                      std::vector<Experiment>& experiments) {
  if (!o.segment.empty()) throw InvalidArgument("--segment cannot be combined with --output-file");
  auto read_one = [&](std::string_view text, const std::string& source, const std::string& column,
                      BlankCells blank) {
    CsvRequest request;
    request.numeric = {o.time, column};
    request.blanks = {BlankCells::kReject, blank};
    const CsvData data = parse_csv(text, source, request);
    TimeSeries s;
    s.name = data.numeric_names[1];
    s.time = data.numeric[0];
    s.value = data.numeric[1];
    s.where = data.line;
    for (std::size_t i = 1; i < s.time.size(); ++i)
      if (s.time[i] < s.time[i - 1])
        throw DataError(source + ":" + std::to_string(s.where[i]) + ": time " + std::to_string(s.time[i]) +
                        " is before the previous row's " + std::to_string(s.time[i - 1]) +
                        "; a file joined on time must be in time order");
    return s;
  };
  const TimeSeries output =
      read_one(read_text_file(o.output_file, kMaxLogBytes), o.output_file, o.output, BlankCells::kDropRow);
  const std::string source = path + " + " + o.output_file;
  if (!o.input_signal.empty()) {
    append_joined(o, source, nullptr, output, false, experiments);
    return;
  }
  const TimeSeries input = read_one(input_text, path, o.input, BlankCells::kForwardFill);
  append_joined(o, source, &input, output, false, experiments);
}

}  // namespace

std::vector<Experiment> read_logs(const LogSpec& o, const std::vector<std::string>& files) {
  if (files.empty()) throw InvalidArgument("give at least one log");
  validate_log_spec(o);
  const CsvRequest request = log_csv_request(o);
  std::vector<Experiment> experiments;
  for (const std::string& path : files) {
    if (o.long_format) {
      append_long(o, path, experiments);
      continue;
    }
    const std::string content = read_text_file(path, kMaxLogBytes);
    if (is_wpilog(content)) {
      append_wpilog(o, path, content, experiments);
    } else if (looks_like_sysid_json(content)) {
      append_sysid(o, path, content, experiments);
    } else if (!o.output_file.empty()) {
      append_two_files(o, path, content, experiments);
    } else {
      append_experiments(o, path, parse_csv(content, path, request), experiments);
    }
  }
  return experiments;
}

}  // namespace motortune::io
