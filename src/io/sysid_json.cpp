#include "motortune/io/sysid_json.hpp"

#include <cmath>

#include "motortune/error.hpp"
#include "motortune/io/files.hpp"
#include "motortune/io/json_files.hpp"

namespace motortune::io {
namespace {

constexpr const char* kTests[] = {"slow-forward", "slow-backward", "fast-forward", "fast-backward"};

}  // namespace

bool looks_like_sysid_json(std::string_view text) {
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos || text[first] != '{') return false;
  const std::string_view head = text.substr(0, 4096);
  if (head.find("\"sysid\"") != std::string_view::npos) return true;
  for (const char* test : kTests) {
    std::string key(1, '"');
    key += test;
    key += '"';
    if (head.find(key) != std::string_view::npos) return true;
  }
  return false;
}

SysIdData parse_sysid_json(std::string_view text, const std::string& source, const std::string& side) {
  const nlohmann::json doc = parse_json_text(text, source);
  if (!doc.is_object()) throw DataError(source + ": a SysId JSON must be an object at the top level");
  SysIdData data;
  data.source = source;
  if (doc.contains("test") && doc["test"].is_string()) data.mechanism = doc["test"].get<std::string>();
  if (doc.contains("units") && doc["units"].is_string()) data.units = doc["units"].get<std::string>();
  if (doc.contains("unitsPerRotation") && doc["unitsPerRotation"].is_number())
    data.units_per_rotation = doc["unitsPerRotation"].get<double>();
  const bool drivetrain = data.mechanism.rfind("Drivetrain", 0) == 0;
  if (drivetrain && side != "left" && side != "right")
    throw InvalidArgument("SysId drivetrain side must be left or right, got '" + quote_for_message(side) + "'");
  const std::size_t width = drivetrain ? 9 : 4;
  // Columns of voltage, position, velocity in a row.
  const std::size_t right = side == "right" ? 1 : 0;
  const std::size_t cv = drivetrain ? 1 + right : 1, cx = drivetrain ? 3 + right : 2, cw = drivetrain ? 5 + right : 3;
  for (const char* test : kTests) {
    if (!doc.contains(test)) continue;
    const nlohmann::json& rows = doc[test];
    const std::string pointer = std::string("/") + test;
    if (!rows.is_array()) throw DataError(source + ": " + pointer + ": must be an array of rows [t, V, position, velocity]");
    SysIdRun run;
    run.test = test;
    run.time.reserve(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const nlohmann::json& row = rows[i];
      const std::string at = source + ": " + pointer + "/" + std::to_string(i);
      if (!row.is_array() || row.size() != width)
        throw DataError(at + ": a row must be an array of " + std::to_string(width) + " numbers (" +
                        (drivetrain ? "t, V_left, V_right, x_left, x_right, v_left, v_right, angle, rate"
                                    : "t, V, position, velocity") + ")" +
                        (row.is_array() ? ", found " + std::to_string(row.size()) : ""));
      double values[9] = {};
      for (std::size_t j = 0; j < width; ++j) {
        if (!row[j].is_number() || !std::isfinite(row[j].get<double>()))
          throw DataError(at + "/" + std::to_string(j) + ": must be a finite number, found " +
                          quote_for_message(row[j].dump(), 40));
        values[j] = row[j].get<double>();
      }
      if (!run.time.empty() && !(values[0] > run.time.back()))
        throw DataError(at + "/0: time " + std::to_string(values[0]) + " is not after the previous row's " +
                        std::to_string(run.time.back()));
      run.time.push_back(values[0]);
      run.voltage.push_back(values[cv]);
      run.position.push_back(values[cx]);
      run.velocity.push_back(values[cw]);
      run.row.push_back(i);
    }
    if (run.time.empty()) continue;
    data.runs.push_back(std::move(run));
  }
  if (data.runs.empty())
    throw DataError(source + ": no SysId test data: none of slow-forward, slow-backward, fast-forward, "
                    "fast-backward holds a row");
  return data;
}

SysIdData read_sysid_json(const std::string& path, const std::string& side) {
  return parse_sysid_json(read_text_file(path, kMaxLogBytes), path, side);
}

}  // namespace motortune::io
