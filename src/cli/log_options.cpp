#include "log_options.hpp"

#include <cctype>
#include <cmath>
#include <map>

#include "motortune/error.hpp"
#include "motortune/io/csv.hpp"

namespace motortune::cli {
namespace {

double parse_scale(const std::string& text, const char* option) {
  auto number = [&](const std::string& part) {
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != part.size() || !std::isfinite(value))
      throw InvalidArgument(std::string(option) + ": '" + text + "' is not a number or a quotient A/B");
    return value;
  };
  const auto slash = text.find('/');
  const double value = slash == std::string::npos ? number(text)
                                                  : number(text.substr(0, slash)) / number(text.substr(slash + 1));
  if (!std::isfinite(value) || value == 0.0)
    throw InvalidArgument(std::string(option) + ": scale must be finite and non-zero");
  return value;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// 1-based column of a selector for messages (the reader has validated it already), resolved in the
// reader's order: a header name (exact, then case-insensitive) before a 1-based index, so a header
// named "2" is that column, not column 2.
std::size_t column_of(const std::string& selector, const io::CsvData& data) {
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

void add_log_options(CLI::App& cmd, LogOptions& o, bool files_required) {
  auto* files = cmd.add_option("files", o.files, "CSV log(s); several files are fitted jointly");
  if (files_required) files->required();
  cmd.add_option("--time", o.time, "time column (name or 1-based index)")->capture_default_str();
  cmd.add_option("--input", o.input, "input column (e.g. voltage)")->capture_default_str();
  cmd.add_option("--output", o.output, "output column (angle, or velocity with --output-kind velocity)")
      ->capture_default_str();
  cmd.add_option("--output-kind", o.output_kind, "position | velocity")->capture_default_str();
  cmd.add_option("--input-scale", o.input_scale, "factor applied to the input (e.g. 12/255: PWM → V)")
      ->capture_default_str();
  cmd.add_option("--output-scale", o.output_scale, "factor applied to the output (e.g. 0.0174533: deg → rad)")
      ->capture_default_str();
  cmd.add_option("--time-scale", o.time_scale, "factor converting the time column to seconds (1e-6 for µs)")
      ->capture_default_str();
  cmd.add_option("--sample-time", o.sample_time, "no time column: sample i is at i·TS [s]");
  cmd.add_option("--segment", o.segment, "column whose values label separate experiments in one file");
}

OutputKind log_output_kind(const LogOptions& o) {
  OutputKind kind;
  if (!parse_output_kind(o.output_kind, kind))
    throw InvalidArgument("--output-kind: '" + o.output_kind + "' is not position or velocity");
  return kind;
}

std::vector<Experiment> read_experiments(const LogOptions& o) { return read_experiments(o, o.files); }

void validate_log_options(const LogOptions& o) {
  (void)parse_scale(o.input_scale, "--input-scale");
  (void)parse_scale(o.output_scale, "--output-scale");
  (void)parse_scale(o.time_scale, "--time-scale");
  if (o.sample_time != 0.0 && !(std::isfinite(o.sample_time) && o.sample_time > 0.0))
    throw InvalidArgument("--sample-time must be finite and > 0");
  (void)log_output_kind(o);
}

io::CsvRequest log_csv_request(const LogOptions& o) {
  io::CsvRequest request;
  if (o.sample_time == 0.0) request.numeric.push_back(o.time);
  request.numeric.push_back(o.input);
  request.numeric.push_back(o.output);
  request.text = o.segment;
  return request;
}

void append_experiments(const LogOptions& o, const std::string& path, const io::CsvData& data,
                        std::vector<Experiment>& experiments) {
  const double input_scale = parse_scale(o.input_scale, "--input-scale");
  const double output_scale = parse_scale(o.output_scale, "--output-scale");
  const double time_scale = parse_scale(o.time_scale, "--time-scale");
  const bool generated_time = o.sample_time != 0.0;
  const std::size_t time_index = 0;
  const std::size_t input_index = generated_time ? 0 : 1;
  const std::size_t output_index = input_index + 1;
  // Rows grouped by segment label, in order of first appearance; file order within a group.
  std::vector<std::string> labels;
  std::map<std::string, std::size_t> group;
  for (std::size_t i = 0; i < data.rows(); ++i) {
    const std::string label = o.segment.empty() ? std::string() : data.text[i];
    auto [it, inserted] = group.emplace(label, experiments.size() + labels.size());
    if (inserted) labels.push_back(label);
  }
  for (const std::string& label : labels) {
    Experiment e;
    e.source = o.segment.empty() ? path : path + " [" + o.segment + "=" + label + "]";
    e.time_column = generated_time ? 0 : column_of(o.time, data);
    e.input_column = column_of(o.input, data);
    e.output_column = column_of(o.output, data);
    experiments.push_back(std::move(e));
  }
  for (std::size_t i = 0; i < data.rows(); ++i) {
    const std::string label = o.segment.empty() ? std::string() : data.text[i];
    Experiment& e = experiments[group.at(label)];
    e.time.push_back(generated_time ? static_cast<double>(i) * o.sample_time
                                    : data.numeric[time_index][i] * time_scale);
    e.input.push_back(data.numeric[input_index][i] * input_scale);
    e.output.push_back(data.numeric[output_index][i] * output_scale);
    e.line.push_back(data.line[i]);
  }
}

std::vector<Experiment> read_experiments(const LogOptions& o, const std::vector<std::string>& files) {
  if (files.empty()) throw InvalidArgument("give at least one CSV log");
  validate_log_options(o);
  const io::CsvRequest request = log_csv_request(o);
  std::vector<Experiment> experiments;
  for (const std::string& path : files) append_experiments(o, path, io::read_csv(path, request), experiments);
  return experiments;
}

}  // namespace motortune::cli
