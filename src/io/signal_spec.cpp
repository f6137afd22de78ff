#include "motortune/io/signal_spec.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "motortune/error.hpp"

namespace motortune::io {
namespace {

struct KindKeys {
  const char* kind;
  std::vector<std::string_view> required;
  std::vector<std::string_view> optional;
};

const std::vector<KindKeys>& kinds() {
  static const std::vector<KindKeys> table = {
      {"step", {"amplitude"}, {"time"}},
      {"staircase", {"levels", "hold"}, {"start"}},
      {"prbs", {"amplitude", "period"}, {"order", "seed", "start", "bias"}},
      {"chirp", {"amplitude", "f0", "f1", "duration"}, {"start", "bias"}},
  };
  return table;
}

// Motion profiles (--reference): the same key=value language.
const std::vector<KindKeys>& profile_kinds() {
  static const std::vector<KindKeys> table = {
      {"trapezoid", {"distance", "velocity", "acceleration"}, {}},
      {"s-curve", {"distance", "velocity", "acceleration", "jerk"}, {}},
  };
  return table;
}

std::string_view trim(std::string_view s) {
  const auto blank = [](char c) { return c == ' ' || c == '\t'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

std::string join(const std::vector<std::string_view>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += ", ";
    out += names[i];
  }
  return out;
}

/// Whole-string C-locale number; false for text, trailing characters, overflow, nan and inf.
bool parse_finite(std::string_view text, double& value) {
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (!text.empty() && (text.front() == '-' || text.front() == '+')) return false;
  }
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && ptr == text.data() + text.size() && std::isfinite(value);
}

template <typename Integer>
bool parse_integer(std::string_view text, Integer& value) {
  int base = 10;
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    text.remove_prefix(2);
    base = 16;
  }
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value, base);
  return ec == std::errc() && ptr == text.data() + text.size();
}

class SpecParser {
 public:
  explicit SpecParser(const std::string& spec, const std::vector<KindKeys>& table = kinds(),
                      const char* what = "signal spec",
                      const char* expected = "step, staircase, prbs, chirp (e.g. step:amplitude=1)")
      : prefix_(std::string(what) + " '" + spec + "': ") {
    const std::string_view text = trim(spec);
    const std::size_t colon = text.find(':');
    const std::string_view kind = trim(text.substr(0, colon));
    const auto it = std::find_if(table.begin(), table.end(), [&](const KindKeys& k) { return kind == k.kind; });
    if (it == table.end()) {
      fail((kind.empty() ? std::string("missing kind") : "unknown kind '" + std::string(kind) + "'") +
           "; expected one of " + expected);
    }
    keys_ = &*it;
    if (colon != std::string_view::npos) read_pairs(text.substr(colon + 1));
    for (std::string_view key : keys_->required) {
      if (find(key) == nullptr) {
        fail("missing required key '" + std::string(key) + "'; " + keys_->kind + " needs " +
             join(keys_->required));
      }
    }
  }

  std::string_view kind() const { return keys_->kind; }

  [[noreturn]] void fail(const std::string& message) const { throw InvalidArgument(prefix_ + message); }

  bool has(std::string_view key) const { return find(key) != nullptr; }

  double number(std::string_view key, double fallback = 0.0) const {
    const std::string_view* text = find(key);
    if (text == nullptr) return fallback;
    double value = 0.0;
    if (!parse_finite(*text, value))
      fail("key '" + std::string(key) + "': '" + std::string(*text) + "' is not a finite number");
    return value;
  }

  std::vector<double> levels(std::string_view key) const {
    const std::string_view text = *find(key);
    std::vector<double> out;
    std::size_t pos = 0;
    while (true) {
      const std::size_t slash = text.find('/', pos);
      const std::string_view item = trim(text.substr(pos, slash == std::string_view::npos ? slash : slash - pos));
      double value = 0.0;
      if (!parse_finite(item, value)) {
        fail("key '" + std::string(key) + "': level " + std::to_string(out.size() + 1) + " '" +
             std::string(item) + "' is not a finite number (levels are separated by '/')");
      }
      out.push_back(value);
      if (slash == std::string_view::npos) return out;
      pos = slash + 1;
    }
  }

  template <typename Integer>
  Integer integer(std::string_view key, Integer fallback, const char* what) const {
    const std::string_view* text = find(key);
    if (text == nullptr) return fallback;
    Integer value{};
    if (!parse_integer(*text, value))
      fail("key '" + std::string(key) + "': '" + std::string(*text) + "' is not " + what);
    return value;
  }

 private:
  void read_pairs(std::string_view body) {
    if (trim(body).empty()) return;
    std::vector<std::string_view> allowed = keys_->required;
    allowed.insert(allowed.end(), keys_->optional.begin(), keys_->optional.end());
    std::size_t pos = 0;
    while (true) {
      const std::size_t comma = body.find(',', pos);
      const std::string_view item =
          trim(body.substr(pos, comma == std::string_view::npos ? comma : comma - pos));
      if (item.empty()) fail("empty item (a doubled or trailing comma?); expected key=value");
      const std::size_t equals = item.find('=');
      if (equals == std::string_view::npos)
        fail(std::string(1, '\'').append(item) + "' is not key=value; keys of " + keys_->kind + ": " +
             join(allowed));
      const std::string_view key = trim(item.substr(0, equals));
      const std::string_view value = trim(item.substr(equals + 1));
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
        fail("unknown key '" + std::string(key) + "'; expected one of " + join(allowed));
      if (find(key) != nullptr) fail("key '" + std::string(key) + "' given twice");
      if (value.empty()) fail("key '" + std::string(key) + "' has no value");
      pairs_.emplace_back(key, value);
      if (comma == std::string_view::npos) return;
      pos = comma + 1;
    }
  }

  const std::string_view* find(std::string_view key) const {
    for (const auto& [k, v] : pairs_) {
      if (k == key) return &v;
    }
    return nullptr;
  }

  std::string prefix_;
  const KindKeys* keys_ = nullptr;
  std::vector<std::pair<std::string_view, std::string_view>> pairs_;  // views into the caller's spec
};

}  // namespace

Signal parse_signal_spec(const std::string& spec) {
  const SpecParser p(spec);
  const std::string_view kind = p.kind();
  try {
    if (kind == "step") return make_step(p.number("amplitude"), p.number("time", 0.0));
    if (kind == "staircase") return make_staircase(p.levels("levels"), p.number("hold"), p.number("start", 0.0));
    if (kind == "prbs") {
      const Signal defaults;
      return make_prbs(p.number("amplitude"), p.number("period"), p.integer("order", defaults.order, "an integer"),
                       p.integer("seed", defaults.seed, "a non-negative integer"), p.number("start", 0.0),
                       p.number("bias", 0.0));
    }
    return make_chirp(p.number("amplitude"), p.number("f0"), p.number("f1"), p.number("duration"),
                      p.number("start", 0.0), p.number("bias", 0.0));
  } catch (const InvalidArgument& e) {
    const std::string message = e.what();
    if (message.rfind("signal spec '", 0) == 0) throw;  // already names the spec
    p.fail(message);
  }
}

MotionProfile parse_motion_profile(const std::string& spec) {
  const SpecParser p(spec, profile_kinds(), "reference profile",
                     "trapezoid, s-curve (e.g. trapezoid:distance=2,velocity=20,acceleration=400)");
  MotionProfile profile;
  profile.kind = p.kind() == "trapezoid" ? MotionProfile::Kind::kTrapezoid : MotionProfile::Kind::kSCurve;
  profile.distance = p.number("distance");
  profile.velocity = p.number("velocity");
  profile.acceleration = p.number("acceleration");
  if (profile.kind == MotionProfile::Kind::kSCurve) profile.jerk = p.number("jerk");
  const std::string problem = motion_profile_problem(profile);
  if (!problem.empty()) p.fail(problem);
  return profile;
}

}  // namespace motortune::io
