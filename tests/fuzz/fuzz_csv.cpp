// Fuzz target: the CSV log reader (io::parse_csv: delimiter detection, header detection, quoting,
// column selection) and the log reader built on it (the CLI's options as an io::LogSpec, then
// io::append_experiments: scales, generated time, --segment grouping).
//
// Input: the CSV text. A first line "#fuzz|key=value|..." (a '#' comment, so the reader skips it)
// sets the log options: time, input, output, segment, sample_time, input_scale, output_scale,
// time_scale; without it the defaults time/input/output are selected.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_check.hpp"
#include "log_options.hpp"
#include "motortune/error.hpp"
#include "motortune/io/csv.hpp"
#include "motortune/io/log_reader.hpp"

namespace {

using motortune::io::CsvData;
using motortune::io::CsvRequest;

constexpr std::size_t kMaxIndexColumns = 16;  // columns selected by index in the structure check
const std::string kSource = "fuzz.csv";

motortune::cli::LogOptions options_from(std::string_view content) {
  motortune::cli::LogOptions o;
  if (content.rfind("#fuzz|", 0) != 0) return o;
  std::string_view line = content.substr(0, content.find('\n'));
  line.remove_prefix(6);
  while (!line.empty()) {
    const std::size_t bar = line.find('|');
    const std::string_view item = line.substr(0, bar);
    const std::size_t equals = item.find('=');
    if (equals != std::string_view::npos) {
      const std::string key(item.substr(0, equals));
      const std::string value(item.substr(equals + 1));
      if (key == "time") o.time = value;
      else if (key == "input") o.input = value;
      else if (key == "output") o.output = value;
      else if (key == "segment") o.segment = value;
      else if (key == "input_scale") o.input_scale = value;
      else if (key == "output_scale") o.output_scale = value;
      else if (key == "time_scale") o.time_scale = value;
      else if (key == "sample_time") o.sample_time = std::strtod(value.c_str(), nullptr);
    }
    if (bar == std::string_view::npos) break;
    line.remove_prefix(bar + 1);
  }
  return o;
}

void check_data(const CsvData& data, const CsvRequest& request) {
  FUZZ_CHECK(data.rows() >= 1);
  FUZZ_CHECK(data.numeric.size() == request.numeric.size());
  FUZZ_CHECK(data.numeric_names.size() == request.numeric.size());
  FUZZ_CHECK(data.delimiter == ',' || data.delimiter == ';' || data.delimiter == '\t' || data.delimiter == ' ');
  FUZZ_CHECK(data.has_header == !data.header.empty());
  for (const auto& column : data.numeric) {
    FUZZ_CHECK(column.size() == data.rows());
    for (double x : column) FUZZ_CHECK(std::isfinite(x));
  }
  FUZZ_CHECK(request.text.empty() ? data.text.empty() : data.text.size() == data.rows());
  for (std::size_t i = 0; i < data.rows(); ++i) {
    FUZZ_CHECK(data.line[i] >= 1);
    if (i > 0) FUZZ_CHECK(data.line[i] > data.line[i - 1]);
  }
}

// Every column by index, then format_csv → parse_csv must give the numbers back bit for bit.
void check_columns_round_trip(std::string_view content) {
  CsvData columns;
  CsvRequest request;
  for (std::size_t j = 1; j <= kMaxIndexColumns; ++j) {
    CsvRequest wider = request;
    wider.numeric.push_back(std::to_string(j));
    try {
      columns = motortune::io::parse_csv(content, kSource, wider);
    } catch (const motortune::DataError&) {
      break;  // past the last column, or a cell that is not a number
    }
    request = wider;
  }
  if (request.numeric.empty()) return;
  check_data(columns, request);
  std::vector<std::string> names;
  std::vector<const std::vector<double>*> pointers;
  for (std::size_t j = 0; j < columns.numeric.size(); ++j) {
    names.push_back("c" + std::to_string(j + 1));
    pointers.push_back(&columns.numeric[j]);
  }
  const std::string text = motortune::io::format_csv(names, pointers);
  const CsvData back = motortune::io::parse_csv(text, "round-trip.csv", CsvRequest{names, ""});
  FUZZ_CHECK(back.has_header && (names.size() == 1 || back.delimiter == ','));  // one column: no delimiter
  FUZZ_CHECK(back.rows() == columns.rows());
  for (std::size_t j = 0; j < names.size(); ++j) FUZZ_CHECK(back.numeric[j] == columns.numeric[j]);
}

void check_log_reader(std::string_view content) {
  const motortune::cli::LogOptions options = options_from(content);
  motortune::io::LogSpec spec;
  try {
    spec = motortune::cli::log_spec(options);
    motortune::io::validate_log_spec(spec);
  } catch (const motortune::InvalidArgument&) {
    return;
  }
  const CsvRequest request = motortune::io::log_csv_request(spec);
  CsvData data;
  try {
    data = motortune::io::parse_csv(content, kSource, request);
  } catch (const motortune::DataError&) {
    return;
  }
  check_data(data, request);
  std::vector<motortune::Experiment> experiments;
  motortune::io::append_experiments(spec, kSource, data, experiments);
  FUZZ_CHECK(!experiments.empty());
  std::size_t samples = 0;
  for (const motortune::Experiment& e : experiments) {
    FUZZ_CHECK(!e.time.empty());
    FUZZ_CHECK(e.input.size() == e.time.size() && e.output.size() == e.time.size() && e.line.size() == e.time.size());
    FUZZ_CHECK(e.input_column >= 1 && e.output_column >= 1);
    FUZZ_CHECK(options.sample_time != 0.0 ? e.time_column == 0 : e.time_column >= 1);
    if (data.has_header) {
      FUZZ_CHECK(e.input_column <= data.header.size() && e.output_column <= data.header.size());
      FUZZ_CHECK(e.time_column <= data.header.size());
    }
    samples += e.time.size();
  }
  FUZZ_CHECK(samples == data.rows());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const std::string_view content(reinterpret_cast<const char*>(bytes), size);
  try {
    const CsvData structure = motortune::io::parse_csv(content, kSource, CsvRequest{});
    check_data(structure, CsvRequest{});
  } catch (const motortune::DataError&) {
  }
  check_columns_round_trip(content);
  check_log_reader(content);
  return 0;
}
