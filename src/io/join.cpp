#include "motortune/io/join.hpp"

#include "motortune/error.hpp"
#include "motortune/io/files.hpp"

namespace motortune::io {

CsvData join_on_time(const std::string& source, const TimeSeries& input, const TimeSeries& output) {
  CsvData data;
  data.source = source;
  data.has_header = true;
  data.header = {"time", input.name, output.name};
  data.numeric_names = data.header;
  data.numeric.assign(3, {});
  for (auto& column : data.numeric) column.reserve(output.time.size());
  data.line.reserve(output.time.size());
  std::size_t next_input = 0;  // first input sample after the current output instant
  for (std::size_t i = 0; i < output.time.size(); ++i) {
    const double t = output.time[i];
    while (next_input < input.time.size() && input.time[next_input] <= t) ++next_input;
    if (next_input == 0) continue;  // before the first input sample: nothing to hold
    const std::size_t where = i < output.where.size() ? output.where[i] : i + 1;
    if (!data.line.empty() && data.numeric[0].back() == t) {  // equal timestamps: the last one counts
      data.numeric[1].back() = input.value[next_input - 1];
      data.numeric[2].back() = output.value[i];
      data.line.back() = where;
      continue;
    }
    data.numeric[0].push_back(t);
    data.numeric[1].push_back(input.value[next_input - 1]);
    data.numeric[2].push_back(output.value[i]);
    data.line.push_back(where);
  }
  if (data.line.empty()) {
    const std::string first_input = input.time.empty() ? "none" : std::to_string(input.time.front());
    const std::string last_output = output.time.empty() ? "none" : std::to_string(output.time.back());
    throw DataError(source + ": no '" + quote_for_message(output.name) + "' sample comes at or after the first '" +
                    quote_for_message(input.name) + "' sample (first input at " + first_input +
                    ", last output at " + last_output + "): the signals do not overlap in time");
  }
  return data;
}

}  // namespace motortune::io
