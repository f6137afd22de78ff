// motortune I/O (internal) — reading one section of a JSON document with errors that name the file and
// the key: model_sections.cpp and gains_sections.cpp. A number written null reads as NaN (dump_json
// spells NaN and ±∞ null); an absent optional key reads as NaN / empty / the given default.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "motortune/error.hpp"

namespace motortune::io::detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One JSON object, read key by key; `where` is "SOURCE: path" ("model.json: fit").
class SectionReader {
 public:
  /// `separator` ": " for the document itself ("SOURCE: key"), "." for a section ("SOURCE: fit.key").
  SectionReader(const nlohmann::json& object, std::string where, const char* separator = ".")
      : j_(object), where_(std::move(where)), sep_(separator) {
    if (!j_.is_object()) fail("", "must be an object");
  }
  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    throw DataError(where_ + (key.empty() ? "" : sep_ + key) + ": " + message);
  }
  bool has(const char* key) const { return j_.contains(key); }
  const nlohmann::json& raw(const char* key) const { return j_[key]; }
  std::string path(const std::string& key) const { return where_ + sep_ + key; }
  /// A number (null: NaN); absent: a DataError when required, else NaN.
  double number(const char* key, bool required = true) const {
    if (!j_.contains(key)) {
      if (required) fail(key, "missing");
      return kNaN;
    }
    const nlohmann::json& v = j_[key];
    if (v.is_null()) return kNaN;
    if (!v.is_number()) fail(key, "must be a number");
    return v.get<double>();
  }
  /// A whole number >= 0; absent: a DataError when required, else `fallback`.
  std::size_t count(const char* key, bool required = true, std::size_t fallback = 0) const {
    if (!j_.contains(key)) {
      if (required) fail(key, "missing");
      return fallback;
    }
    const nlohmann::json& v = j_[key];
    if (!v.is_number_integer() || v.get<long long>() < 0) fail(key, "must be a whole number >= 0");
    return v.get<std::size_t>();
  }
  std::string text(const char* key, bool required = true) const {
    if (!j_.contains(key)) {
      if (required) fail(key, "missing");
      return "";
    }
    if (!j_[key].is_string()) fail(key, "must be a string");
    return j_[key].get<std::string>();
  }
  /// A boolean; absent: a DataError when required, else `fallback`.
  bool flag(const char* key, bool required = true, bool fallback = false) const {
    if (!j_.contains(key)) {
      if (required) fail(key, "missing");
      return fallback;
    }
    if (!j_[key].is_boolean()) fail(key, "must be true or false");
    return j_[key].get<bool>();
  }
  /// An array of numbers (null entries NaN); absent: empty (a DataError when required).
  std::vector<double> numbers(const char* key, bool required = true) const {
    std::vector<double> out;
    if (!j_.contains(key)) {
      if (required) fail(key, "missing");
      return out;
    }
    if (!j_[key].is_array()) fail(key, "must be an array of numbers");
    for (const nlohmann::json& v : j_[key]) {
      if (!v.is_null() && !v.is_number()) fail(key, "must be an array of numbers");
      out.push_back(v.is_number() ? v.get<double>() : kNaN);
    }
    return out;
  }
  std::vector<std::string> texts(const char* key, bool required = true) const {
    std::vector<std::string> out;
    if (!j_.contains(key)) {
      if (required) fail(key, "missing");
      return out;
    }
    if (!j_[key].is_array()) fail(key, "must be an array of strings");
    for (const nlohmann::json& v : j_[key]) {
      if (!v.is_string()) fail(key, "must be an array of strings");
      out.push_back(v.get<std::string>());
    }
    return out;
  }
  /// A sub-object's reader; absent or null: nullopt (a DataError when required).
  std::optional<SectionReader> object(const char* key, bool required = false) const {
    if (!j_.contains(key) || j_[key].is_null()) {
      if (required) fail(key, "missing");
      return std::nullopt;
    }
    return SectionReader(j_[key], where_ + sep_ + key);
  }
  /// An array's entries as readers "where.key[i]"; absent or null: none.
  std::vector<SectionReader> objects(const char* key) const {
    std::vector<SectionReader> out;
    if (!j_.contains(key) || j_[key].is_null()) return out;
    if (!j_[key].is_array()) fail(key, "must be an array");
    for (std::size_t i = 0; i < j_[key].size(); ++i)
      out.emplace_back(j_[key][i], where_ + sep_ + key + "[" + std::to_string(i) + "]");
    return out;
  }

 private:
  const nlohmann::json& j_;
  std::string where_;
  std::string sep_;
};

/// The document's top-level section `key` as a reader "SOURCE: key"; absent or null: nullopt.
inline std::optional<SectionReader> top_section(const nlohmann::json& document, const char* key,
                                                const std::string& source) {
  if (!document.is_object() || !document.contains(key) || document[key].is_null()) return std::nullopt;
  return SectionReader(document[key], source + ": " + key);
}

}  // namespace motortune::io::detail
