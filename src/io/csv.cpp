#include "motortune/io/csv.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <system_error>

#include "motortune/error.hpp"
#include "motortune/io/files.hpp"

namespace motortune::io {
namespace {

constexpr char kWhitespaceDelimiter = ' ';
constexpr std::size_t kMaxListedNames = 20;  // columns listed in an "unknown column" message

/// One field of a row: a view into the line. Quoted fields keep their "" escapes (see unquote()).
struct Field {
  std::string_view text;
  bool quoted = false;
};

bool is_blank(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  std::size_t begin = 0;
  std::size_t end = s.size();
  while (begin < end && is_blank(s[begin])) ++begin;
  while (end > begin && is_blank(s[end - 1])) --end;
  return s.substr(begin, end - begin);
}

/// The field's value as a string ("" inside a quoted field is one quote).
std::string unquote(const Field& field) {
  if (!field.quoted) return std::string(field.text);
  std::string out;
  out.reserve(field.text.size());
  for (std::size_t i = 0; i < field.text.size(); ++i) {
    out.push_back(field.text[i]);
    if (field.text[i] == '"' && i + 1 < field.text.size() && field.text[i + 1] == '"') ++i;
  }
  return out;
}

/// Where a quoted field is malformed: 1-based field index and what is wrong.
struct SplitProblem {
  std::size_t field = 0;
  const char* what = "";
};

/// Reads a quoted field starting at line[pos] == '"'. On success sets `field` and returns the index
/// just past the closing quote; returns npos when the closing quote is missing.
std::size_t read_quoted(std::string_view line, std::size_t pos, Field& field) {
  const std::size_t begin = pos + 1;
  std::size_t i = begin;
  while (i < line.size()) {
    if (line[i] == '"') {
      if (i + 1 < line.size() && line[i + 1] == '"') {
        i += 2;
        continue;
      }
      field.text = line.substr(begin, i - begin);
      field.quoted = true;
      return i + 1;
    }
    ++i;
  }
  return std::string_view::npos;
}

/// Splits one non-empty line into `fields` (cleared first; its capacity is reused between rows).
/// Fields are trimmed of spaces and tabs; a field may be quoted ("a, b" or "say ""hi""").
bool split_line(std::string_view line, char delimiter, std::vector<Field>& fields, SplitProblem& problem) {
  fields.clear();
  const std::size_t n = line.size();
  std::size_t pos = 0;
  if (delimiter == kWhitespaceDelimiter) {
    while (true) {
      while (pos < n && is_blank(line[pos])) ++pos;
      if (pos >= n) return true;
      Field field;
      if (line[pos] == '"') {
        const std::size_t after = read_quoted(line, pos, field);
        if (after == std::string_view::npos) {
          problem = {fields.size() + 1, "quoted field has no closing quote"};
          return false;
        }
        if (after < n && !is_blank(line[after])) {
          problem = {fields.size() + 1, "text after the closing quote of a quoted field"};
          return false;
        }
        pos = after;
      } else {
        const std::size_t begin = pos;
        while (pos < n && !is_blank(line[pos])) ++pos;
        field.text = line.substr(begin, pos - begin);
      }
      fields.push_back(field);
    }
  }
  while (true) {
    while (pos < n && is_blank(line[pos])) ++pos;
    Field field;
    std::size_t next;  // index of the delimiter ending this field, or npos
    if (pos < n && line[pos] == '"') {
      std::size_t after = read_quoted(line, pos, field);
      if (after == std::string_view::npos) {
        problem = {fields.size() + 1, "quoted field has no closing quote"};
        return false;
      }
      while (after < n && is_blank(line[after])) ++after;
      if (after < n && line[after] != delimiter) {
        problem = {fields.size() + 1, "text after the closing quote of a quoted field"};
        return false;
      }
      next = after < n ? after : std::string_view::npos;
    } else {
      const void* hit = pos < n ? std::memchr(line.data() + pos, delimiter, n - pos) : nullptr;
      next = hit ? static_cast<std::size_t>(static_cast<const char*>(hit) - line.data())
                 : std::string_view::npos;
      const std::size_t end = next == std::string_view::npos ? n : next;
      field.text = trim(line.substr(pos, end - pos));
    }
    fields.push_back(field);
    if (next == std::string_view::npos) return true;
    pos = next + 1;
  }
}

enum class NumberStatus { kOk, kEmpty, kNotNumber, kNonFinite };

/// C-locale number, whole field. "nan"/"inf" and overflow are kNonFinite; underflow gives the
/// nearest subnormal or zero, as strtod does.
NumberStatus parse_number(std::string_view text, double& value) {
  if (text.empty()) return NumberStatus::kEmpty;
  const char* first = text.data();
  const char* const last = first + text.size();
  if (*first == '+') {  // from_chars does not accept a leading '+'
    ++first;
    if (first == last || *first == '-' || *first == '+') return NumberStatus::kNotNumber;
  }
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ptr != last) return NumberStatus::kNotNumber;
  if (ec == std::errc::result_out_of_range) {
    const std::string copy(first, last);
    value = std::strtod(copy.c_str(), nullptr);
    return std::isfinite(value) ? NumberStatus::kOk : NumberStatus::kNonFinite;
  }
  if (ec != std::errc()) return NumberStatus::kNotNumber;
  return std::isfinite(value) ? NumberStatus::kOk : NumberStatus::kNonFinite;
}

/// Delimiter of a line: the most frequent of ',', ';', '\t' (ties in that order), else whitespace.
char detect_delimiter(std::string_view line) {
  const char candidates[] = {',', ';', '\t'};
  char best = kWhitespaceDelimiter;
  std::size_t best_count = 0;
  for (char c : candidates) {
    const auto count = static_cast<std::size_t>(std::count(line.begin(), line.end(), c));
    if (count > best_count) {
      best = c;
      best_count = count;
    }
  }
  return best;
}

/// Successive lines of the text without their "\n" / "\r\n", counting 1-based line numbers.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}

  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const void* hit = std::memchr(text_.data() + pos_, '\n', text_.size() - pos_);
    const std::size_t end =
        hit ? static_cast<std::size_t>(static_cast<const char*>(hit) - text_.data()) : text_.size();
    line = text_.substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end + 1;
    ++number_;
    return true;
  }

  /// The next line that is neither empty (blanks only) nor a '#' comment.
  bool next_significant(std::string_view& line) {
    while (next(line)) {
      std::size_t i = 0;
      while (i < line.size() && is_blank(line[i])) ++i;
      if (i < line.size() && line[i] != '#') return true;
    }
    return false;
  }

  std::size_t number() const { return number_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t number_ = 0;
};

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  }
  return true;
}

std::string where(const std::string& source, std::size_t line, std::size_t column) {
  return source + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
}

std::string list_names(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += ", ";
    if (i == kMaxListedNames) {
      out += "… (" + std::to_string(names.size()) + " columns)";
      break;
    }
    out += "'" + quote_for_message(names[i], 40) + "'";
  }
  return out;
}

/// 0-based column of a selector: header name (exact, then case-insensitive) or 1-based index.
std::size_t resolve_column(const std::string& selector, const std::string& source,
                           const std::vector<std::string>& header, std::size_t column_count) {
  const std::string_view wanted = trim(selector);
  if (wanted.empty()) throw DataError(source + ": empty column selector");
  const auto find_unique = [&](auto&& matches) -> std::size_t {
    std::size_t found = std::string::npos;
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (!matches(header[i])) continue;
      if (found != std::string::npos) {
        throw DataError(source + ": column name '" + quote_for_message(wanted) + "' is ambiguous (columns " +
                        std::to_string(found + 1) + " and " + std::to_string(i + 1) +
                        "); select the column by its 1-based index");
      }
      found = i;
    }
    return found;
  };
  std::size_t index = find_unique([&](const std::string& name) { return name == wanted; });
  if (index != std::string::npos) return index;
  index = find_unique([&](const std::string& name) { return iequals(name, wanted); });
  if (index != std::string::npos) return index;

  if (std::all_of(wanted.begin(), wanted.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    std::size_t number = 0;
    const auto [ptr, ec] = std::from_chars(wanted.data(), wanted.data() + wanted.size(), number);
    if (ec != std::errc() || number < 1 || number > column_count) {
      throw DataError(source + ": column index " + quote_for_message(wanted) + " is out of range: the file has " +
                      std::to_string(column_count) + " columns (1.." + std::to_string(column_count) + ")");
    }
    return number - 1;
  }
  if (header.empty()) {
    throw DataError(source + ": unknown column '" + quote_for_message(wanted) +
                    "': the file has no header row; select columns by 1-based index (1.." +
                    std::to_string(column_count) + ")");
  }
  throw DataError(source + ": unknown column '" + quote_for_message(wanted) + "'; available: " + list_names(header));
}

std::string column_label(const std::vector<std::string>& header, std::size_t index) {
  if (index < header.size() && !header[index].empty()) return header[index];
  return "column " + std::to_string(index + 1);
}

[[noreturn]] void throw_field_count(const std::string& source, std::size_t line, std::size_t found,
                                    std::size_t expected, const std::string& reference,
                                    const std::vector<Field>& fields) {
  std::string message = where(source, line, std::min(found, expected) + 1) + "row has " +
                        std::to_string(found) + " fields, expected " + std::to_string(expected) + " (" +
                        reference + ")";
  if (found > expected) {
    const bool extra_empty = std::all_of(fields.begin() + static_cast<std::ptrdiff_t>(expected), fields.end(),
                                         [](const Field& f) { return f.text.empty(); });
    message += "; rows with more fields than that are rejected";
    if (extra_empty) message += " (a trailing delimiter?)";
  }
  throw DataError(message);
}

}  // namespace

CsvData parse_csv(std::string_view content, const std::string& source, const CsvRequest& request) {
  CsvData data;
  data.source = source;
  if (content.size() >= 3 && content.substr(0, 3) == "\xEF\xBB\xBF") content.remove_prefix(3);
  // UTF-16 (a spreadsheet's "Unicode text"): every other byte is NUL, which no cell may hold; said as
  // what it is instead of a row of escaped bytes.
  if (content.size() >= 2 && (content.substr(0, 2) == "\xFF\xFE" || content.substr(0, 2) == "\xFE\xFF"))
    throw DataError(source + ": the file is UTF-16 text (byte-order mark " +
                    quote_for_message(content.substr(0, 2)) + "); save it as UTF-8 or ASCII CSV");
  if (const std::size_t nul = content.substr(0, std::min<std::size_t>(content.size(), 4096)).find('\0');
      nul != std::string_view::npos) {
    const bool utf16 = nul + 1 < content.size() && (nul % 2 == 1 || content[nul + 1] != '\0');
    throw DataError(source + ": not a text file: NUL byte at offset " + std::to_string(nul) +
                    (utf16 ? " (UTF-16 text? save it as UTF-8 or ASCII CSV)" : ""));
  }

  LineReader reader(content);
  std::string_view line;
  if (!reader.next_significant(line)) {
    throw DataError(source + (content.empty() ? ": file is empty"
                                              : ": file has no data (only blank or '#' comment lines)"));
  }
  data.delimiter = detect_delimiter(line);

  std::vector<Field> fields;
  SplitProblem problem;
  const auto split = [&](std::string_view text) {
    if (!split_line(text, data.delimiter, fields, problem))
      throw DataError(where(source, reader.number(), problem.field) + problem.what);
  };
  split(line);

  data.has_header = std::any_of(fields.begin(), fields.end(), [](const Field& f) {
    double ignored;
    return parse_number(f.text, ignored) == NumberStatus::kNotNumber;
  });
  std::size_t expected = fields.size();
  std::string expected_reference;
  if (data.has_header) {
    for (const Field& f : fields) data.header.push_back(unquote(f));
    expected_reference = "as in the header, line " + std::to_string(reader.number());
    const std::size_t header_line = reader.number();
    if (!reader.next_significant(line)) {
      throw DataError(source + ": no data rows after the header (line " + std::to_string(header_line) + ")");
    }
    split(line);
  } else {
    expected_reference = "as in the first data row, line " + std::to_string(reader.number());
  }

  std::vector<std::size_t> numeric_columns;
  for (const std::string& selector : request.numeric) {
    const std::size_t index = resolve_column(selector, source, data.header, expected);
    numeric_columns.push_back(index);
    data.numeric_names.push_back(column_label(data.header, index));
  }
  const bool want_text = !request.text.empty();
  const std::size_t text_column = want_text ? resolve_column(request.text, source, data.header, expected) : 0;
  if (!request.keep.empty() && !want_text) throw InvalidArgument("parse_csv: a row filter (keep) needs a text column");

  // Rows are about as long as the first one: reserve once instead of growing ~20 times.
  const std::size_t estimate = content.size() / (line.size() + 1) + 1;
  data.numeric.assign(numeric_columns.size(), {});
  for (auto& column : data.numeric) column.reserve(estimate);
  data.line.reserve(estimate);
  if (want_text) data.text.reserve(estimate);

  const auto blank_rule = [&](std::size_t j) {
    return j < request.blanks.size() ? request.blanks[j] : BlankCells::kReject;
  };
  std::vector<double> row(numeric_columns.size()), last(numeric_columns.size());
  std::vector<bool> seen(numeric_columns.size(), false);
  while (true) {
    const std::size_t line_number = reader.number();
    if (fields.size() != expected)
      throw_field_count(source, line_number, fields.size(), expected, expected_reference, fields);
    if (!request.keep.empty() &&
        std::find(request.keep.begin(), request.keep.end(), unquote(fields[text_column])) == request.keep.end()) {
      if (!reader.next_significant(line)) break;
      split(line);
      continue;
    }
    bool drop = false;
    for (std::size_t j = 0; j < numeric_columns.size(); ++j) {
      const std::size_t column = numeric_columns[j];
      double value = 0.0;
      NumberStatus status = parse_number(fields[column].text, value);
      if (status == NumberStatus::kEmpty && blank_rule(j) != BlankCells::kReject) {
        if (blank_rule(j) == BlankCells::kForwardFill && seen[j]) {
          value = last[j];
          ++data.filled_cells;
        } else {
          drop = true;  // kDropRow, or nothing to hold yet
        }
        status = NumberStatus::kOk;
      } else if (status == NumberStatus::kOk) {
        last[j] = value;
        seen[j] = true;
      }
      switch (status) {
        case NumberStatus::kOk:
          break;
        case NumberStatus::kEmpty:
          throw DataError(where(source, line_number, column + 1) + "empty cell in column '" +
                          quote_for_message(data.numeric_names[j]) + "'");
        case NumberStatus::kNotNumber:
          throw DataError(where(source, line_number, column + 1) + "not a number: '" +
                          quote_for_message(fields[column].text) + "' in column '" +
                          quote_for_message(data.numeric_names[j]) + "'");
        case NumberStatus::kNonFinite:
          throw DataError(where(source, line_number, column + 1) + "non-finite value '" +
                          quote_for_message(fields[column].text) + "' in column '" +
                          quote_for_message(data.numeric_names[j]) + "'");
      }
      row[j] = value;
    }
    if (drop) {
      ++data.dropped_rows;
    } else {
      for (std::size_t j = 0; j < numeric_columns.size(); ++j) data.numeric[j].push_back(row[j]);
      if (want_text) data.text.push_back(unquote(fields[text_column]));
      data.line.push_back(line_number);
    }
    if (!reader.next_significant(line)) break;
    split(line);
  }
  if (data.rows() == 0) {
    // Every row was skipped: name why, so that the user is not left with "too few samples".
    if (!request.keep.empty())
      throw DataError(source + ": no row has '" + quote_for_message(request.text) + "' equal to " +
                      (request.keep.size() == 1 ? "'" + quote_for_message(request.keep[0]) + "'"
                                                : "any of the " + std::to_string(request.keep.size()) + " keys asked for"));
    for (std::size_t j = 0; j < numeric_columns.size(); ++j)
      if (!seen[j]) throw DataError(source + ": column '" + quote_for_message(data.numeric_names[j]) + "' has no values (every cell is blank)");
    throw DataError(source + ": every data row has a blank cell in a column that must have a value");
  }
  return data;
}

CsvData read_csv(const std::string& path, const CsvRequest& request) {
  return parse_csv(read_text_file(path, kMaxLogBytes), path, request);
}

namespace {

bool needs_quotes(const std::string& name) {
  if (name.empty()) return false;
  if (name.front() == '#' || is_blank(name.front()) || is_blank(name.back())) return true;
  return name.find_first_of(",;\t\"\r\n") != std::string::npos;
}

void append_name(std::string& out, const std::string& name) {
  if (!needs_quotes(name)) {
    out += name;
    return;
  }
  out.push_back('"');
  for (char c : name) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
}

}  // namespace

std::string format_csv(const std::vector<std::string>& header,
                       const std::vector<const std::vector<double>*>& columns) {
  if (columns.empty()) throw InvalidArgument("format_csv: no columns to write");
  if (header.size() != columns.size()) {
    throw InvalidArgument("format_csv: " + std::to_string(header.size()) + " header names for " +
                          std::to_string(columns.size()) + " columns");
  }
  for (std::size_t j = 0; j < columns.size(); ++j) {
    if (columns[j] == nullptr) throw InvalidArgument("format_csv: column '" + header[j] + "' is null");
    if (columns[j]->size() != columns[0]->size()) {
      throw InvalidArgument("format_csv: column '" + header[j] + "' has " + std::to_string(columns[j]->size()) +
                            " rows, column '" + header[0] + "' has " + std::to_string(columns[0]->size()));
    }
  }
  const std::size_t rows = columns[0]->size();
  std::string out;
  out.reserve((rows + 1) * columns.size() * 24);
  for (std::size_t j = 0; j < header.size(); ++j) {
    if (j > 0) out.push_back(',');
    append_name(out, header[j]);
  }
  out.push_back('\n');
  char buffer[64];
  for (std::size_t i = 0; i < rows; ++i) {
    for (std::size_t j = 0; j < columns.size(); ++j) {
      const double value = (*columns[j])[i];
      if (!std::isfinite(value)) {
        throw InvalidArgument("format_csv: column '" + header[j] + "', row " + std::to_string(i + 1) +
                              ": non-finite value " + (std::isnan(value) ? "nan" : value > 0 ? "inf" : "-inf") +
                              " (CSV output holds finite numbers only)");
      }
      if (j > 0) out.push_back(',');
      const auto result = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 17);
      out.append(buffer, result.ptr);
    }
    out.push_back('\n');
  }
  return out;
}

}  // namespace motortune::io
