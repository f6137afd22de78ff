#include "motortune/io/json_files.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "motortune/error.hpp"
#include "motortune/io/files.hpp"

// Which keys are required and what the others default to is documented in the header. Optional keys
// default to the value a hand-written file most likely means, so a file needs only what defines the
// plant or the controller.

namespace motortune::io {

using nlohmann::json;

namespace {

/// 1-based line and column of the 1-based byte position `byte` (nlohmann: the last byte read).
std::string text_position(std::string_view text, std::size_t byte) {
  const std::size_t end = std::min(byte == 0 ? 0 : byte - 1, text.size());
  std::size_t line = 1;
  std::size_t column = 1;
  for (std::size_t i = 0; i < end; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return std::to_string(line) + ":" + std::to_string(column);
}

}  // namespace

json parse_json_text(std::string_view text, const std::string& source) {
  json document;
  try {
    document = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    // what() is "[json.exception.parse_error.101] parse error at line L, column C: <detail>".
    std::string detail = e.what();
    const std::size_t column = detail.find("column ");
    const std::size_t colon = column == std::string::npos ? std::string::npos : detail.find(": ", column);
    if (colon != std::string::npos) detail = detail.substr(colon + 2);
    // nlohmann's detail quotes the token it last read, which may be megabytes long.
    throw DataError(source + ":" + text_position(text, e.byte) + ": invalid JSON: " + quote_for_message(detail, 160));
  } catch (const json::out_of_range& e) {
    // A number beyond the double range: "[json.exception.out_of_range.406] number overflow parsing '1e999'".
    // nlohmann gives no position; the first occurrence of the literal is where it is.
    const std::string what = e.what();
    const std::size_t open = what.find('\'');
    const std::size_t close = open == std::string::npos ? std::string::npos : what.find('\'', open + 1);
    if (close == std::string::npos) throw DataError(source + ": invalid JSON: " + what);
    const std::string literal = what.substr(open + 1, close - open - 1);
    const std::size_t at = text.find(literal);
    const std::string position = at == std::string_view::npos ? "" : ":" + text_position(text, at + 1);
    throw DataError(source + position + ": number '" + quote_for_message(literal) + "' is not a finite double (out of range)");
  } catch (const json::exception& e) {
    throw DataError(source + ": invalid JSON: " + e.what());
  }
  return document;
}
namespace {

using nlohmann::json;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

const char* type_name(const json& value) {
  switch (value.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::string: return "a string";
    case json::value_t::array: return "an array";
    case json::value_t::object: return "an object";
    case json::value_t::binary: return "binary data";
    default: return "a number";
  }
}

/// Reads the keys of one JSON object (`section`, e.g. "plant") with messages "FILE: plant.key: …".
class Section {
 public:
  Section(const json& object, std::string source, std::string name)
      : object_(object), source_(std::move(source)), name_(std::move(name)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    throw DataError(source_ + ": " + name_ + "." + key + ": " + message);
  }

  const json* find(const std::string& key) const {
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }

  double number(const json& value, const std::string& key) const {
    if (!value.is_number()) {
      std::string found = type_name(value);
      if (value.is_string()) found += " \"" + quote_for_message(value.get_ref<const std::string&>()) + "\"";
      fail(key, std::string("must be a number, found ") + found);
    }
    const double x = value.get<double>();
    if (!std::isfinite(x)) fail(key, "must be a finite number (out of double range)");
    return x;
  }

  double required_number(const std::string& key) const {
    const json* value = find(key);
    if (value == nullptr) fail(key, "missing (a required number)");
    return number(*value, key);
  }

  void optional_number(const std::string& key, double& target) const {
    if (const json* value = find(key)) target = number(*value, key);
  }

  /// A limit: absent or null = no limit (+∞).
  void optional_limit(const std::string& key, double& target) const {
    const json* value = find(key);
    if (value == nullptr || value->is_null()) {
      target = kInfinity;
      return;
    }
    target = number(*value, key);
  }

  bool optional_string(const std::string& key, std::string& target) const {
    const json* value = find(key);
    if (value == nullptr) return false;
    if (!value->is_string()) fail(key, std::string("must be a string, found ") + type_name(*value));
    target = value->get<std::string>();
    return true;
  }

  /// Turns a validator message "tau must be …" into "FILE: plant.tau: must be …".
  void report_problem(const char* problem) const {
    const std::string text = problem;
    if (text.empty()) return;
    const std::size_t space = text.find(' ');
    if (space == std::string::npos) fail(text, "invalid");
    fail(text.substr(0, space), text.substr(space + 1));
  }

 private:
  const json& object_;
  std::string source_;
  std::string name_;
};

/// Parses `text` as a JSON object of the expected format.
json parse_document(std::string_view text, const std::string& source, const char* expected_format) {
  json document = parse_json_text(text, source);
  if (!document.is_object())
    throw DataError(source + ": the top level must be a JSON object, found " + type_name(document));
  const auto format = document.find("format");
  if (format == document.end())
    throw DataError(source + ": format: missing; expected \"format\": \"" + expected_format + "\"");
  if (!format->is_string()) {
    throw DataError(source + ": format: must be a string, found " + std::string(type_name(*format)) +
                    "; expected '" + expected_format + "'");
  }
  const std::string name = format->get<std::string>();
  if (name != expected_format)
    throw DataError(source + ": format is '" + name + "', expected '" + expected_format + "'");
  return document;
}

const json& require_object(const json& document, const std::string& source, const std::string& key,
                           const char* contents) {
  const auto it = document.find(key);
  if (it == document.end()) throw DataError(source + ": " + key + ": missing (an object with " + contents + ")");
  if (!it->is_object())
    throw DataError(source + ": " + key + ": must be an object, found " + std::string(type_name(*it)));
  return *it;
}

json limit_to_json(double limit) { return std::isinf(limit) ? json(nullptr) : json(limit); }

}  // namespace

ModelDocument parse_model_json(std::string_view text, const std::string& source) {
  ModelDocument out;
  out.document = parse_document(text, source, kModelFormat);
  const Section plant(require_object(out.document, source, "plant", "K, tau, …"), source, "plant");
  PlantModel& m = out.plant;
  m = PlantModel{};
  m.K = plant.required_number("K");
  m.tau = plant.required_number("tau");
  plant.optional_number("coulomb", m.coulomb);
  // Static friction defaults to the Coulomb level (pure Coulomb friction), so a file giving only
  // "coulomb" is valid.
  m.static_friction = m.coulomb;
  plant.optional_number("static", m.static_friction);
  plant.optional_number("offset", m.offset);
  plant.optional_number("delay", m.delay);
  plant.optional_limit("u_max", m.u_max);
  plant.optional_number("counts_per_unit", m.counts_per_unit);
  plant.report_problem(plant_model_problem(m));

  if (out.document.contains("units")) {
    const Section units(require_object(out.document, source, "units", "input, output, time"), source, "units");
    units.optional_string("input", out.units.input);
    units.optional_string("output", out.units.output);
    units.optional_string("time", out.units.time);
  }
  // The sensor as identified: only the noise σ is read here (the quantum is plant.counts_per_unit).
  if (out.document.contains("measurement") && !out.document["measurement"].is_null()) {
    const Section measurement(require_object(out.document, source, "measurement", "noise_stddev, …"), source,
                              "measurement");
    if (const json* noise = measurement.find("noise_stddev"); noise != nullptr && !noise->is_null()) {
      out.noise_stddev = measurement.number(*noise, "noise_stddev");
      if (out.noise_stddev < 0.0) measurement.fail("noise_stddev", "must be >= 0");
    }
    if (const json* refresh = measurement.find("refresh_period"); refresh != nullptr && !refresh->is_null()) {
      out.refresh_period = measurement.number(*refresh, "refresh_period");
      if (out.refresh_period < 0.0) measurement.fail("refresh_period", "must be >= 0 (or null: not held)");
    }
  }
  if (const auto w = out.document.find("fit_window"); w != out.document.end() && !w->is_null()) {
    const Section window(require_object(out.document, source, "fit_window", "start, end [s]"), source, "fit_window");
    for (const auto& [key, target] : {std::pair{"start", &out.fit_window_start}, std::pair{"end", &out.fit_window_end}}) {
      if (const json* v = window.find(key); v != nullptr && !v->is_null()) *target = window.number(*v, key);
    }
    if (!(out.fit_window_start < out.fit_window_end)) window.fail("end", "must be after fit_window.start");
  }
  if (const auto given = out.document.find("given"); given != out.document.end()) {
    static const char* const kKeys[] = {"K", "tau", "coulomb", "static", "offset", "delay", "u_max"};
    if (!given->is_array()) throw DataError(source + ": given: must be an array of plant keys, found " + type_name(*given));
    for (const json& name : *given) {
      const bool known = name.is_string() && std::any_of(std::begin(kKeys), std::end(kKeys), [&](const char* k) {
                           return name.get_ref<const std::string&>() == k;
                         });
      if (!known)
        throw DataError(source + ": given: " +
                        (name.is_string() ? "\"" + quote_for_message(name.get<std::string>()) + "\"" : std::string(type_name(name))) +
                        " is not a plant key (K, tau, coulomb, static, offset, delay, u_max)");
      out.given.push_back(name.get<std::string>());
    }
  }
  if (const auto id = out.document.find("identification"); id != out.document.end() && id->is_object()) {
    if (const auto ts = id->find("sample_time"); ts != id->end() && ts->is_number() && ts->get<double>() > 0.0 &&
                                                 std::isfinite(ts->get<double>()))
      out.log_sample_time = ts->get<double>();
  }
  return out;
}

ModelDocument read_model_file(const std::string& path) { return parse_model_json(read_text_file(path), path); }

json model_to_json(const PlantModel& plant, const Units& units) {
  json out;
  out["format"] = kModelFormat;
  out["plant"] = {{"K", plant.K},
                  {"tau", plant.tau},
                  {"coulomb", plant.coulomb},
                  {"static", plant.static_friction},
                  {"offset", plant.offset},
                  {"delay", plant.delay},
                  {"u_max", limit_to_json(plant.u_max)},
                  {"counts_per_unit", plant.counts_per_unit}};
  out["units"] = {{"input", units.input}, {"output", units.output}, {"time", units.time}};
  // What each parameter is measured in, from the units above (the plant is K/(s(τs+1)) from the input
  // to the output, so K is output per input-second: rad/(V·s) for a voltage drive, rad/(A·s) for a
  // current, rad/(N·m·s) for a torque). Written for the reader of the file; parse_model_json derives
  // them from "units" and does not read this object.
  out["parameter_units"] = {{"K", units.output + "/(" + units.input + "*" + units.time + ")"},
                            {"tau", units.time},
                            {"coulomb", units.input},
                            {"static", units.input},
                            {"offset", units.input},
                            {"delay", units.time},
                            {"u_max", units.input},
                            {"counts_per_unit", "counts/" + units.output}};
  return out;
}

GainsDocument parse_gains_json(std::string_view text, const std::string& source) {
  GainsDocument out;
  out.document = parse_document(text, source, kGainsFormat);
  const Section controller(require_object(out.document, source, "controller", "kp, ki, kd, Ts, …"), source,
                           "controller");
  PidGains& g = out.controller;
  g = PidGains{};
  g.kp = controller.required_number("kp");
  g.ki = controller.required_number("ki");
  g.kd = controller.required_number("kd");
  g.Ts = controller.required_number("Ts");
  controller.optional_number("Tf", g.Tf);
  controller.optional_limit("u_max", g.u_max);
  controller.optional_number("setpoint_weight", g.setpoint_weight);
  controller.optional_number("tracking_time", g.tracking_time);
  std::string name;
  if (controller.optional_string("anti_windup", name) && !parse_anti_windup(name, g.anti_windup))
    controller.fail("anti_windup", "unknown mode '" + name + "'; expected none, clamping or back-calculation");
  if (controller.optional_string("derivative_on", name) && !parse_derivative_on(name, g.derivative_on))
    controller.fail("derivative_on", "unknown signal '" + name + "'; expected measurement or error");
  controller.report_problem(pid_gains_problem(g));
  return out;
}

GainsDocument read_gains_file(const std::string& path) { return parse_gains_json(read_text_file(path), path); }

json gains_to_json(const PidGains& gains) {
  json out;
  out["format"] = kGainsFormat;
  out["controller"] = {{"kp", gains.kp},
                       {"ki", gains.ki},
                       {"kd", gains.kd},
                       {"Tf", gains.Tf},
                       {"Ts", gains.Ts},
                       {"u_max", limit_to_json(gains.u_max)},
                       {"anti_windup", to_string(gains.anti_windup)},
                       {"setpoint_weight", gains.setpoint_weight},
                       {"derivative_on", to_string(gains.derivative_on)},
                       {"tracking_time", gains.tracking_time}};
  return out;
}

namespace {

/// Finds the first non-finite number in `value`: its JSON pointer (RFC 6901) and the number.
bool find_non_finite(const json& value, std::string& pointer, double& found) {
  if (value.is_number_float()) {
    found = value.get<double>();
    return !std::isfinite(found);
  }
  if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (find_non_finite(value[i], pointer, found)) {
        std::string index = std::to_string(i);
        index.insert(index.begin(), '/');  // `"/" + index` trips a false -Wrestrict in GCC 12
        pointer.insert(0, index);
        return true;
      }
    }
  } else if (value.is_object()) {
    for (auto it = value.begin(); it != value.end(); ++it) {
      if (find_non_finite(it.value(), pointer, found)) {
        std::string key = it.key();
        for (std::size_t at = 0; (at = key.find_first_of("~/", at)) != std::string::npos; at += 2)
          key.replace(at, 1, key[at] == '~' ? "~0" : "~1");
        key.insert(key.begin(), '/');
        pointer.insert(0, key);
        return true;
      }
    }
  }
  return false;
}

}  // namespace

std::string dump_json_checked(const json& value, const std::string& destination) {
  std::string pointer;
  double found = 0.0;
  if (find_non_finite(value, pointer, found)) {
    throw Error(destination + ": " + pointer + ": " + (std::isnan(found) ? "nan" : found > 0 ? "inf" : "-inf") +
                " is not a finite number (nothing written)");
  }
  return dump_json(value);
}

std::string dump_json(const json& value) {
  // nlohmann writes non-finite numbers as null; invalid UTF-8 in strings is replaced rather than
  // failing the whole write.
  std::string text = value.dump(2, ' ', false, json::error_handler_t::replace);
  text.push_back('\n');
  return text;
}

}  // namespace motortune::io
