// motortune I/O — signals logged at their own instants, joined into one log on time.
//
// A WPILog entry, a key of a long-format CSV or a second CSV file each give one signal with its own
// timestamps. identify needs rows of (t, u, y): they are made at the OUTPUT's timestamps, the input
// sample-and-hold — u at t is the input's latest sample at or before t, which is what a motor
// controller applied then (a command holds until the next one). So:
//   * output samples before the input's first sample are dropped (no command known yet);
//   * output samples with equal timestamps keep the last one (time must increase strictly);
//   * the input is never interpolated, and the output never held (a held copy would be a stale
//     measurement).
// Both series must be sorted by time (the readers sort them). O(n_input + n_output).
// Throws DataError "SOURCE: …" when no output sample has an input before it.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "motortune/io/csv.hpp"

namespace motortune::io {

/// One signal at its own instants.
struct TimeSeries {
  std::string name;                ///< signal name for messages and column names
  std::vector<double> time;        ///< sample instants, non-decreasing [s or the log's time unit]
  std::vector<double> value;       ///< sample values
  std::vector<std::size_t> where;  ///< 1-based line or record number of each sample (for messages)
};

/// The joined log as a table: numeric = {time, input, output} (names "time", input.name, output.name),
/// line = the output sample's line/record. `source` names it in messages.
CsvData join_on_time(const std::string& source, const TimeSeries& input, const TimeSeries& output);

}  // namespace motortune::io
