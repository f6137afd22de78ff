// motortune I/O — WPILib DataLog files (.wpilog: WPILib's DataLogManager, AdvantageKit, REV's URCL,
// CTRE hoot files after conversion).
//
// Format: "WPILib Data Log File Format Specification, Version 1.0" (wpilibsuite/allwpilib,
// wpiutil/doc/datalog.adoc, revision 0x0100 of 1/2/2022). Little endian throughout.
//   header : "WPILOG", u16 version (0x0100: major byte 1, minor 0), u32 length + extra header string;
//   records: one byte of field lengths (bits 0-1: entry id bytes − 1, bits 2-3: payload size bytes − 1,
//            bits 4-6: timestamp bytes − 1, bit 7 spare), then the entry id, the payload size, the
//            timestamp [µs] and the payload; no padding;
//   entry 0: control records, first payload byte the type — 0 Start (u32 id, then name, type and
//            metadata as u32 length + UTF-8), 1 Finish (u32 id), 2 Set Metadata (u32 id, metadata).
// Records need not be in time order (the spec says so); each series is returned sorted by time (stable,
// so records of one timestamp keep their file order).
//
// What is read: the entries named in the request, of type "double", "float" or "int64" (int64 values
// converted to double, exact up to 2^53). An entry named but of another type (boolean, string, arrays,
// structs) is refused naming the type; entries not named are skipped whatever their type. An entry id
// may be reused after a Finish: records of every Start of a requested name go into its series.
//
// Errors: DataError "FILE: record N (byte offset B): WHAT" (N 1-based, counting control records;
// B where the record starts) for a truncated record, a payload size that overruns the file, a data
// record for an entry never started, a payload of the wrong size for its type, a NaN or infinite value
// in a requested entry; "FILE: not a WPILib data log …" for a wrong magic; "FILE: unsupported WPILog
// version …" for another major version; "FILE: no entry named 'X' …; entries: …" listing what the log
// holds. Size limits: the file at most kMaxLogBytes (as the CSV readers); the extra header and every
// string at most the file's size (so a huge length is an overrun, not an allocation).
// Thread safety: pure functions; WpilogWriter is a plain value.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace motortune::io {

/// One entry (a Start control record) of a log.
struct WpilogEntry {
  std::uint32_t id = 0;      ///< entry id of the Start record [-]
  std::string name;          ///< entry name ("/SysId/voltage")
  std::string type;          ///< type string ("double", "int64", …)
  std::string metadata;      ///< metadata string, as last set (Start or Set Metadata)
  std::size_t records = 0;   ///< data records seen for this Start [-]
};

/// The records of one requested entry, in time order.
struct WpilogSeries {
  std::string name;                 ///< entry name as requested
  std::string type;                 ///< its type string
  std::vector<double> time;         ///< record timestamps [s] (µs / 10^6)
  std::vector<double> value;        ///< record values [entry's unit]
  std::vector<std::size_t> record;  ///< 1-based record number of each value (for messages)
};

struct WpilogData {
  std::string source;                ///< file name used in messages
  std::string extra_header;          ///< the header's extra string
  std::size_t records = 0;           ///< records in the file, control records included [-]
  std::vector<WpilogEntry> entries;  ///< every Start record, in file order
  std::vector<WpilogSeries> series;  ///< one per requested name, in request order
};

/// True when `bytes` starts with the WPILog magic "WPILOG" (how the CLI tells a WPILog from a CSV).
bool is_wpilog(std::string_view bytes);

/// Parses a whole log held in memory; `names` are the entries to return. Throws DataError (see above).
WpilogData parse_wpilog(std::string_view bytes, const std::string& source, const std::vector<std::string>& names);

/// Reads and parses a file (at most kMaxLogBytes). Throws DataError.
WpilogData read_wpilog(const std::string& path, const std::vector<std::string>& names);

/// A minimal writer, for tests and tools: entries are started, records appended with the fewest bytes
/// per field (as WPILib's writer does), the result is bytes().
class WpilogWriter {
 public:
  explicit WpilogWriter(const std::string& extra_header = "");

  /// Starts an entry and returns its id (1, 2, …). `timestamp_us` stamps the Start record.
  std::uint32_t start(const std::string& name, const std::string& type, const std::string& metadata = "",
                      std::uint64_t timestamp_us = 0);
  void finish(std::uint32_t id, std::uint64_t timestamp_us);
  void set_metadata(std::uint32_t id, const std::string& metadata, std::uint64_t timestamp_us);
  void append_double(std::uint32_t id, std::uint64_t timestamp_us, double value);
  void append_float(std::uint32_t id, std::uint64_t timestamp_us, float value);
  void append_int64(std::uint32_t id, std::uint64_t timestamp_us, std::int64_t value);
  void append_boolean(std::uint32_t id, std::uint64_t timestamp_us, bool value);
  /// Any payload for any entry id (also malformed ones, for tests of the reader).
  void append_raw(std::uint32_t id, std::uint64_t timestamp_us, std::string_view payload);

  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
  std::uint32_t next_id_ = 1;
};

}  // namespace motortune::io
