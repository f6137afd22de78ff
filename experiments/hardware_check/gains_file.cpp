#include "gains_file.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace hwcheck {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& message) {
  throw InputError(source + ": " + key + ": " + message);
}

double number(const json& object, const char* name, const std::string& source, const std::string& prefix,
              bool required, double fallback) {
  const std::string key = prefix + name;
  if (!object.contains(name)) {
    if (required) fail(source, key, "missing (a number is required)");
    return fallback;
  }
  const json& v = object[name];
  if (!v.is_number()) fail(source, key, "must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(source, key, "must be a finite number");
  return x;
}

// A recorded spec figure: a finite number, or NaN for null / absent / not a number.
double optional_figure(const json& spec, const char* name) {
  if (!spec.contains(name) || !spec[name].is_number()) return std::numeric_limits<double>::quiet_NaN();
  const double x = spec[name].get<double>();
  return std::isfinite(x) ? x : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

GainsFile parse_gains_text(const std::string& text, const std::string& source) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(source + ": invalid JSON: " + e.what());
  }
  if (!doc.is_object()) throw InputError(source + ": must be a JSON object");
  if (doc.contains("format") && (!doc["format"].is_string() || doc["format"].get<std::string>() != "motortune.gains/1"))
    fail(source, "format", "must be \"motortune.gains/1\"");
  if (!doc.contains("controller") || !doc["controller"].is_object())
    fail(source, "controller", "missing (an object with kp, ki, kd, Ts is required)");
  const json& c = doc["controller"];
  const std::string p = "controller.";
  GainsFile f;
  Gains& g = f.gains;
  g.kp = number(c, "kp", source, p, true, 0.0);
  g.ki = number(c, "ki", source, p, true, 0.0);
  g.kd = number(c, "kd", source, p, true, 0.0);
  g.Ts = number(c, "Ts", source, p, true, 0.0);
  g.Tf = number(c, "Tf", source, p, false, 0.0);
  g.setpoint_weight = number(c, "setpoint_weight", source, p, false, 1.0);
  g.tracking_time = number(c, "tracking_time", source, p, false, 0.0);
  if (!(g.Ts > 0.0)) fail(source, p + "Ts", "must be > 0");
  if (g.Tf < 0.0) fail(source, p + "Tf", "must be >= 0");
  if (g.tracking_time < 0.0) fail(source, p + "tracking_time", "must be >= 0");
  if (g.kp < 0.0 || g.ki < 0.0 || g.kd < 0.0) fail(source, p + (g.kp < 0.0 ? "kp" : g.ki < 0.0 ? "ki" : "kd"), "must be >= 0");
  g.u_max = kInf;
  if (c.contains("u_max") && !c["u_max"].is_null()) {
    g.u_max = number(c, "u_max", source, p, true, 0.0);
    if (!(g.u_max > 0.0)) fail(source, p + "u_max", "must be > 0 (or null)");
  }
  if (c.contains("anti_windup")) {
    const json& v = c["anti_windup"];
    const std::string s = v.is_string() ? v.get<std::string>() : "";
    if (s == "none") g.anti_windup = AntiWindup::kNone;
    else if (s == "clamping") g.anti_windup = AntiWindup::kClamping;
    else if (s == "back-calculation") g.anti_windup = AntiWindup::kBackCalculation;
    else fail(source, p + "anti_windup", "must be \"none\", \"clamping\" or \"back-calculation\"");
  }
  if (c.contains("derivative_on")) {
    const json& v = c["derivative_on"];
    const std::string s = v.is_string() ? v.get<std::string>() : "";
    if (s == "measurement") g.derivative_on = DerivativeOn::kMeasurement;
    else if (s == "error") g.derivative_on = DerivativeOn::kError;
    else fail(source, p + "derivative_on", "must be \"measurement\" or \"error\"");
  }
  // The step the gains were tuned for: spec.step (what tune writes), else a top-level "step".
  const json* step_holder = nullptr;
  if (doc.contains("spec") && doc["spec"].is_object() && doc["spec"].contains("step")) step_holder = &doc["spec"];
  else if (doc.contains("step")) step_holder = &doc;
  if (step_holder) {
    const std::string key = step_holder == &doc ? "" : "spec.";
    f.step = number(*step_holder, "step", source, key, true, 1.0);
    if (f.step == 0.0) fail(source, key + "step", "must be non-zero");
    f.step_recorded = true;
  }
  if (doc.contains("spec") && doc["spec"].is_object()) {
    const json& s = doc["spec"];
    f.spec_overshoot = optional_figure(s, "max_overshoot");
    f.spec_settling = optional_figure(s, "max_settling_time");
    f.spec_sse = optional_figure(s, "max_steady_state_error");
  }
  return f;
}

GainsFile read_gains_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_gains_text(text.str(), path);
}

}  // namespace hwcheck
