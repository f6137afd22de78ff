// motortune I/O — long-format CSV logs: one row per sample of one signal, `timestamp,key,value`
// (AdvantageScope's and many loggers' export). The header names the three columns (selected by name or
// 1-based index, as in csv.hpp); rows of keys not asked for are skipped before their value is read, so
// their values may be text ("true", strings). Each key asked for becomes a TimeSeries in file order,
// sorted stably by time (equal timestamps keep their file order).
// Errors: DataError "FILE:LINE:COLUMN: …" for a bad cell of a selected row (as csv.hpp), "FILE: no row
// has 'KEY' …" for a key that never appears.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "motortune/io/join.hpp"

namespace motortune::io {

struct LongCsvRequest {
  std::string time = "timestamp";  ///< selector of the time column
  std::string key = "key";         ///< selector of the key (signal name) column
  std::string value = "value";     ///< selector of the value column
  std::vector<std::string> keys;   ///< the signals to return, in this order
};

std::vector<TimeSeries> parse_long_csv(std::string_view content, const std::string& source, const LongCsvRequest& request);

/// Reads a file (at most kMaxLogBytes) and parses it.
std::vector<TimeSeries> read_long_csv(const std::string& path, const LongCsvRequest& request);

}  // namespace motortune::io
