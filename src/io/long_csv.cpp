#include "motortune/io/long_csv.hpp"

#include <algorithm>
#include <numeric>

#include "motortune/error.hpp"
#include "motortune/io/files.hpp"

namespace motortune::io {

std::vector<TimeSeries> parse_long_csv(std::string_view content, const std::string& source,
                                       const LongCsvRequest& request) {
  if (request.keys.empty()) throw InvalidArgument("parse_long_csv: no keys asked for");
  CsvRequest csv;
  csv.numeric = {request.time, request.value};
  csv.text = request.key;
  csv.keep = request.keys;
  const CsvData data = parse_csv(content, source, csv);
  std::vector<TimeSeries> out(request.keys.size());
  for (std::size_t j = 0; j < out.size(); ++j) out[j].name = request.keys[j];
  for (std::size_t i = 0; i < data.rows(); ++i) {
    const auto j = static_cast<std::size_t>(
        std::find(request.keys.begin(), request.keys.end(), data.text[i]) - request.keys.begin());
    out[j].time.push_back(data.numeric[0][i]);
    out[j].value.push_back(data.numeric[1][i]);
    out[j].where.push_back(data.line[i]);
  }
  for (TimeSeries& s : out) {
    if (s.time.empty())
      throw DataError(source + ": no row has key '" + quote_for_message(s.name) + "' (in column '" +
                      quote_for_message(request.key) + "')");
    if (std::is_sorted(s.time.begin(), s.time.end())) continue;
    std::vector<std::size_t> order(s.time.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.time[a] < s.time[b]; });
    TimeSeries sorted;
    sorted.name = s.name;
    for (std::size_t i : order) {
      sorted.time.push_back(s.time[i]);
      sorted.value.push_back(s.value[i]);
      sorted.where.push_back(s.where[i]);
    }
    s = std::move(sorted);
  }
  return out;
}

std::vector<TimeSeries> read_long_csv(const std::string& path, const LongCsvRequest& request) {
  return parse_long_csv(read_text_file(path, kMaxLogBytes), path, request);
}

}  // namespace motortune::io
