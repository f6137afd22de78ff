// motortune I/O — reading logs from CSV files and writing trajectories to CSV.
//
// Accepted input:
//   * an optional header row naming the columns (detected: a first row with a non-numeric field);
//   * delimiter detected from the first non-comment line (the header when there is one): the most
//     frequent of comma, semicolon and tab, else runs of spaces/tabs; spaces around fields are dropped
//     and a field may be double-quoted ("a, b"; "" inside is one quote);
//   * every data row has as many fields as the header (or the first data row): shorter and longer
//     rows are rejected, a trailing delimiter counts as an extra empty field;
//   * lines starting with '#' (after optional spaces) and empty lines are skipped;
//   * numbers in C locale ("1.5e-3", "-2", "inf"/"nan" are rejected as non-finite);
//   * CRLF line endings and a UTF-8 byte-order mark.
//   * blank numeric cells (sparse rows, as robotics tools export them when a signal did not change)
//     are refused unless the request says otherwise, per column: kForwardFill gives a blank cell the
//     column's previous value (rows before the column's first value are dropped: nothing to hold),
//     kDropRow drops the row (a measurement known only at its own samples);
//   * a request may keep only the rows whose text column holds one of some values (the long format:
//     rows of other keys are skipped before their cells are converted).
// Columns are selected by header name or by 1-based index ("3"). Only the selected columns are
// converted, so a file is read in one pass in time proportional to its size.
// Every error is a DataError whose message starts "FILE:LINE:COLUMN: " (LINE and COLUMN 1-based,
// COLUMN the field index), or "FILE: " when it concerns the whole file.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace motortune::io {

/// What a blank numeric cell means (see above).
enum class BlankCells { kReject, kForwardFill, kDropRow };

struct CsvRequest {
  std::vector<std::string> numeric;  ///< selectors of the columns to convert to numbers
  std::string text;                  ///< selector of one column kept as text (e.g. a segment label); "" = none
  std::vector<BlankCells> blanks{};  ///< per numeric selector (missing entries: kReject)
  std::vector<std::string> keep{};   ///< non-empty: only rows whose `text` cell is one of these are read
};

struct CsvData {
  std::string source;                        ///< file name used in messages
  char delimiter = ',';                      ///< detected delimiter (' ' for whitespace)
  bool has_header = false;
  std::vector<std::string> header;           ///< column names (empty when there is no header)
  std::vector<std::string> numeric_names;    ///< resolved name of each numeric request ("column 3" without header)
  std::vector<std::vector<double>> numeric;  ///< numeric[j][i]: request j, data row i
  std::vector<std::string> text;             ///< the text column, one entry per data row (if requested)
  std::vector<std::size_t> line;             ///< 1-based file line of each data row
  std::size_t filled_cells = 0;              ///< blank cells forward-filled [-]
  std::size_t dropped_rows = 0;              ///< rows dropped for blank cells (before a first value, kDropRow) [-]
  std::size_t rows() const { return line.size(); }
};

/// Parses CSV text. `source` names it in messages. Throws DataError.
CsvData parse_csv(std::string_view content, const std::string& source, const CsvRequest& request);

/// Reads and parses a file. Throws DataError (missing, unreadable, empty, malformed).
CsvData read_csv(const std::string& path, const CsvRequest& request);

/// Formats columns as CSV with a header row; numbers with 17 significant digits (round-trip exact).
std::string format_csv(const std::vector<std::string>& header,
                       const std::vector<const std::vector<double>*>& columns);

}  // namespace motortune::io
