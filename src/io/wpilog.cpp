#include "motortune/io/wpilog.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <unordered_map>

#include "motortune/error.hpp"
#include "motortune/io/files.hpp"

namespace motortune::io {
namespace {

constexpr std::string_view kMagic = "WPILOG";
constexpr std::uint16_t kVersion = 0x0100;
constexpr std::size_t kHeaderBytes = 12;  // magic, version, extra-header length
constexpr std::size_t kMaxListedEntries = 20;
constexpr std::uint8_t kControlStart = 0, kControlFinish = 1, kControlSetMetadata = 2;

/// Little-endian unsigned integer of `n` (1..8) bytes at p.
std::uint64_t read_le(const unsigned char* p, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

std::string at_record(const std::string& source, std::size_t record, std::size_t offset) {
  return source + ": record " + std::to_string(record) + " (byte offset " + std::to_string(offset) + "): ";
}

enum class ValueType { kDouble, kFloat, kInt64, kOther };

ValueType value_type(const std::string& type) {
  if (type == "double") return ValueType::kDouble;
  if (type == "float") return ValueType::kFloat;
  if (type == "int64") return ValueType::kInt64;
  return ValueType::kOther;
}

std::size_t value_size(ValueType t) { return t == ValueType::kFloat ? 4 : 8; }

/// Reads "u32 length + string" from a control payload; false when it overruns the payload.
bool read_string(std::string_view payload, std::size_t& pos, std::string& out) {
  if (payload.size() - pos < 4) return false;
  const auto length = read_le(reinterpret_cast<const unsigned char*>(payload.data() + pos), 4);
  pos += 4;
  if (length > payload.size() - pos) return false;
  out.assign(payload.substr(pos, static_cast<std::size_t>(length)));
  pos += static_cast<std::size_t>(length);
  return true;
}

/// An entry id currently started: its index in WpilogData::entries and its requested series (or -1).
struct Active {
  std::size_t entry = 0;
  int series = -1;
  ValueType type = ValueType::kOther;
};

std::string list_entries(const std::vector<WpilogEntry>& entries) {
  if (entries.empty()) return "the log has no entries";
  std::string out = "entries: ";
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (i > 0) out += ", ";
    if (i == kMaxListedEntries) {
      out += "… (" + std::to_string(entries.size()) + " entries)";
      break;
    }
    out += "'" + quote_for_message(entries[i].name, 60) + "' (" + quote_for_message(entries[i].type, 20) + ")";
  }
  return out;
}

void append_le(std::string& out, std::uint64_t v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

/// Fewest bytes (1..max) that hold v.
std::size_t bytes_for(std::uint64_t v, std::size_t max) {
  std::size_t n = 1;
  while (n < max && (v >> (8 * n)) != 0) ++n;
  return n;
}

}  // namespace

bool is_wpilog(std::string_view bytes) { return bytes.substr(0, kMagic.size()) == kMagic; }

namespace {

// The file header: magic, version, extra header. Returns the offset of the first record.
std::size_t read_header(std::string_view bytes, const std::string& source, WpilogData& data) {
  if (!is_wpilog(bytes)) {
    throw DataError(source + ": not a WPILib data log: the file does not start with \"WPILOG\" (starts with '" +
                    quote_for_message(bytes.substr(0, 8), 20) + "')");
  }
  if (bytes.size() < kHeaderBytes)
    throw DataError(source + ": truncated WPILog header (" + std::to_string(bytes.size()) + " bytes, need " +
                    std::to_string(kHeaderBytes) + ")");
  const auto* u = reinterpret_cast<const unsigned char*>(bytes.data());
  const auto version = static_cast<std::uint16_t>(read_le(u + 6, 2));
  if ((version >> 8) != (kVersion >> 8)) {
    char text[16];
    std::snprintf(text, sizeof text, "0x%04x", static_cast<unsigned>(version));
    throw DataError(source + ": unsupported WPILog version " + text + " (this reader knows version 1.x, 0x0100)");
  }
  const std::uint64_t extra = read_le(u + 8, 4);
  if (extra > bytes.size() - kHeaderBytes)
    throw DataError(source + ": WPILog extra header of " + std::to_string(extra) + " bytes overruns the file (" +
                    std::to_string(bytes.size()) + " bytes): truncated or not a WPILog");
  data.extra_header.assign(bytes.substr(kHeaderBytes, static_cast<std::size_t>(extra)));
  return kHeaderBytes + static_cast<std::size_t>(extra);
}

// A control record (entry id 0): Start, Finish or Set Metadata; record and start name it in messages.
void control_record(std::string_view payload, const std::string& source, std::size_t record, std::size_t start,
                    const std::vector<std::string>& names, WpilogData& data,
                    std::unordered_map<std::uint32_t, Active>& active) {
  if (payload.empty()) throw DataError(at_record(source, record, start) + "empty control record");
  const auto kind = static_cast<std::uint8_t>(payload[0]);
  if (payload.size() < 5)
    throw DataError(at_record(source, record, start) + "control record of " + std::to_string(payload.size()) +
                    " bytes is too short for an entry id");
  const auto target = static_cast<std::uint32_t>(read_le(reinterpret_cast<const unsigned char*>(payload.data()) + 1, 4));
  std::size_t p = 5;
  if (kind == kControlStart) {
    WpilogEntry entry;
    entry.id = target;
    if (!read_string(payload, p, entry.name) || !read_string(payload, p, entry.type) ||
        !read_string(payload, p, entry.metadata))
      throw DataError(at_record(source, record, start) + "Start record's strings overrun its payload of " +
                      std::to_string(payload.size()) + " bytes");
    if (target == 0) throw DataError(at_record(source, record, start) + "Start record for entry id 0 (reserved)");
    Active a;
    a.entry = data.entries.size();
    for (std::size_t j = 0; j < names.size(); ++j) {
      if (names[j] != entry.name) continue;
      a.series = static_cast<int>(j);
      a.type = value_type(entry.type);
      WpilogSeries& s = data.series[j];
      if (a.type == ValueType::kOther)
        throw DataError(source + ": entry '" + quote_for_message(entry.name) + "' has type '" +
                        quote_for_message(entry.type) +
                        "'; only double, float and int64 entries can be read as a signal (record " +
                        std::to_string(record) + ")");
      if (!s.type.empty() && s.type != entry.type)
        throw DataError(at_record(source, record, start) + "entry '" + quote_for_message(entry.name) +
                        "' started again with type '" + quote_for_message(entry.type) + "' after '" +
                        quote_for_message(s.type) + "'");
      s.type = entry.type;
      break;
    }
    active[target] = a;  // a Start without Finish replaces the id (the spec leaves it unspecified)
    data.entries.push_back(std::move(entry));
  } else if (kind == kControlFinish) {
    active.erase(target);
  } else if (kind == kControlSetMetadata) {
    std::string metadata;
    if (!read_string(payload, p, metadata))
      throw DataError(at_record(source, record, start) + "Set Metadata string overruns its payload");
    const auto it = active.find(target);
    if (it != active.end()) data.entries[it->second.entry].metadata = std::move(metadata);
  } else {
    throw DataError(at_record(source, record, start) + "unknown control record type " +
                    std::to_string(static_cast<unsigned>(kind)) + " (1.0 knows 0 Start, 1 Finish, 2 Set Metadata)");
  }
}

// A data record's value, decoded by the entry's type (payload size already checked).
double decode_value(std::string_view payload, ValueType type) {
  const auto* v = reinterpret_cast<const unsigned char*>(payload.data());
  double value = 0.0;
  switch (type) {
    case ValueType::kDouble:
      value = std::bit_cast<double>(read_le(v, 8));
      break;
    case ValueType::kFloat:
      value = static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(read_le(v, 4))));
      break;
    case ValueType::kInt64:
      value = static_cast<double>(static_cast<std::int64_t>(read_le(v, 8)));
      break;
    case ValueType::kOther:
      break;
  }
  return value;
}

// Every requested series exists and has data; records out of time order are sorted, stably (equal
// timestamps keep their file order), as the spec allows them.
void finish_series(WpilogData& data, const std::vector<std::string>& names, const std::vector<bool>& sorted) {
  for (std::size_t j = 0; j < names.size(); ++j) {
    WpilogSeries& s = data.series[j];
    if (s.type.empty())
      throw DataError(data.source + ": no entry named '" + quote_for_message(names[j]) + "'; " + list_entries(data.entries));
    if (s.time.empty())
      throw DataError(data.source + ": entry '" + quote_for_message(names[j]) + "' has no data records");
    if (sorted[j]) continue;
    std::vector<std::size_t> order(s.time.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.time[a] < s.time[b]; });
    WpilogSeries out;
    out.name = s.name;
    out.type = s.type;
    out.time.reserve(order.size());
    out.value.reserve(order.size());
    out.record.reserve(order.size());
    for (std::size_t i : order) {
      out.time.push_back(s.time[i]);
      out.value.push_back(s.value[i]);
      out.record.push_back(s.record[i]);
    }
    s = std::move(out);
  }
}

}  // namespace

WpilogData parse_wpilog(std::string_view bytes, const std::string& source, const std::vector<std::string>& names) {
  WpilogData data;
  data.source = source;
  std::size_t pos = read_header(bytes, source, data);
  const auto* u = reinterpret_cast<const unsigned char*>(bytes.data());
  data.series.resize(names.size());
  for (std::size_t j = 0; j < names.size(); ++j) data.series[j].name = names[j];
  std::vector<bool> sorted(names.size(), true);
  std::unordered_map<std::uint32_t, Active> active;

  std::size_t record = 0;
  const std::size_t size = bytes.size();
  while (pos < size) {
    ++record;
    const std::size_t start = pos;
    const unsigned bits = u[pos];
    const std::size_t id_len = (bits & 0x3u) + 1, size_len = ((bits >> 2) & 0x3u) + 1,
                      ts_len = ((bits >> 4) & 0x7u) + 1;
    const std::size_t head = 1 + id_len + size_len + ts_len;
    if (size - pos < head)
      throw DataError(at_record(source, record, start) + "truncated record header (" + std::to_string(size - pos) +
                      " bytes left, need " + std::to_string(head) + "): the log was cut off");
    const auto id = static_cast<std::uint32_t>(read_le(u + pos + 1, id_len));
    const std::uint64_t payload_size = read_le(u + pos + 1 + id_len, size_len);
    const std::uint64_t timestamp = read_le(u + pos + 1 + id_len + size_len, ts_len);
    pos += head;
    if (payload_size > size - pos)
      throw DataError(at_record(source, record, start) + "payload of " + std::to_string(payload_size) +
                      " bytes overruns the file (" + std::to_string(size - pos) +
                      " bytes left): the log was cut off or is corrupt");
    const std::string_view payload = bytes.substr(pos, static_cast<std::size_t>(payload_size));
    pos += static_cast<std::size_t>(payload_size);

    if (id == 0) {  // control record
      control_record(payload, source, record, start, names, data, active);
      continue;
    }
    const auto it = active.find(id);
    if (it == active.end())
      throw DataError(at_record(source, record, start) + "data record for entry id " + std::to_string(id) +
                      " that no Start record has opened (or that was finished)");
    Active& a = it->second;
    ++data.entries[a.entry].records;
    if (a.series < 0) continue;
    WpilogSeries& s = data.series[static_cast<std::size_t>(a.series)];
    if (payload.size() != value_size(a.type))
      throw DataError(at_record(source, record, start) + "entry '" + quote_for_message(s.name) + "' (" + s.type +
                      ") has a payload of " + std::to_string(payload.size()) + " bytes, expected " +
                      std::to_string(value_size(a.type)));
    const double value = decode_value(payload, a.type);
    if (!std::isfinite(value))
      throw DataError(at_record(source, record, start) + "non-finite value (" +
                      (std::isnan(value) ? std::string("nan") : value > 0 ? "inf" : "-inf") + ") in entry '" +
                      quote_for_message(s.name) + "'");
    const double t = static_cast<double>(timestamp) * 1e-6;
    if (!s.time.empty() && t < s.time.back()) sorted[static_cast<std::size_t>(a.series)] = false;
    s.time.push_back(t);
    s.value.push_back(value);
    s.record.push_back(record);
  }
  data.records = record;

  finish_series(data, names, sorted);
  return data;
}

WpilogData read_wpilog(const std::string& path, const std::vector<std::string>& names) {
  return parse_wpilog(read_text_file(path, kMaxLogBytes), path, names);
}

// ---- writer -----------------------------------------------------------------------------------------

WpilogWriter::WpilogWriter(const std::string& extra_header) {
  bytes_.append(kMagic);
  append_le(bytes_, kVersion, 2);
  append_le(bytes_, extra_header.size(), 4);
  bytes_.append(extra_header);
}

void WpilogWriter::append_raw(std::uint32_t id, std::uint64_t timestamp_us, std::string_view payload) {
  const std::size_t id_len = bytes_for(id, 4), size_len = bytes_for(payload.size(), 4),
                    ts_len = bytes_for(timestamp_us, 8);
  bytes_.push_back(static_cast<char>((id_len - 1) | ((size_len - 1) << 2) | ((ts_len - 1) << 4)));
  append_le(bytes_, id, id_len);
  append_le(bytes_, payload.size(), size_len);
  append_le(bytes_, timestamp_us, ts_len);
  bytes_.append(payload);
}

std::uint32_t WpilogWriter::start(const std::string& name, const std::string& type, const std::string& metadata,
                                  std::uint64_t timestamp_us) {
  const std::uint32_t id = next_id_++;
  std::string payload;
  payload.push_back(static_cast<char>(kControlStart));
  append_le(payload, id, 4);
  for (const std::string* s : {&name, &type, &metadata}) {
    append_le(payload, s->size(), 4);
    payload += *s;
  }
  append_raw(0, timestamp_us, payload);
  return id;
}

void WpilogWriter::finish(std::uint32_t id, std::uint64_t timestamp_us) {
  std::string payload(1, static_cast<char>(kControlFinish));
  append_le(payload, id, 4);
  append_raw(0, timestamp_us, payload);
}

void WpilogWriter::set_metadata(std::uint32_t id, const std::string& metadata, std::uint64_t timestamp_us) {
  std::string payload(1, static_cast<char>(kControlSetMetadata));
  append_le(payload, id, 4);
  append_le(payload, metadata.size(), 4);
  payload += metadata;
  append_raw(0, timestamp_us, payload);
}

void WpilogWriter::append_double(std::uint32_t id, std::uint64_t timestamp_us, double value) {
  std::string payload;
  append_le(payload, std::bit_cast<std::uint64_t>(value), 8);
  append_raw(id, timestamp_us, payload);
}

void WpilogWriter::append_float(std::uint32_t id, std::uint64_t timestamp_us, float value) {
  std::string payload;
  append_le(payload, std::bit_cast<std::uint32_t>(value), 4);
  append_raw(id, timestamp_us, payload);
}

void WpilogWriter::append_int64(std::uint32_t id, std::uint64_t timestamp_us, std::int64_t value) {
  std::string payload;
  append_le(payload, static_cast<std::uint64_t>(value), 8);
  append_raw(id, timestamp_us, payload);
}

void WpilogWriter::append_boolean(std::uint32_t id, std::uint64_t timestamp_us, bool value) {
  append_raw(id, timestamp_us, std::string_view(value ? "\x01" : "\x00", 1));
}

}  // namespace motortune::io
