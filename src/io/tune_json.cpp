#include "motortune/io/tune_json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "motortune/error.hpp"
#include "motortune/io/files.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/tune.hpp"
#include "motortune/tune_fields.hpp"

namespace motortune::io {
namespace {

using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();

const char* type_name(const json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return "a number";
}

class SpecReader {
 public:
  explicit SpecReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    throw DataError(source_ + ": " + key + ": " + message);
  }

  double number(const json& v, const std::string& key) const {
    if (!v.is_number()) fail(key, std::string("must be a number, found ") + type_name(v));
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(key, "must be a finite number");
    return x;
  }

  // A row of the field table (tune_fields.hpp): null as the row says, a number within its domain.
  double field(const SpecField& f, const json& v, const std::string& key) const {
    double x = 0.0;
    if (!v.is_null() || f.null_means == NullMeans::kRejected) x = number(v, key);
    else if (f.null_means == NullMeans::kInfinity) x = kInf;
    else if (f.null_means == NullMeans::kAutomatic) x = TuneSpec::kNaN;
    const std::string problem = field_problem(f, x, FieldSource::kJson);
    if (!problem.empty()) fail(key, problem);
    return x;
  }

 private:
  std::string source_;
};

std::string normalized(const std::string& key) {
  std::string out = key;
  for (char& c : out)
    if (c == '-') c = '_';
  return out;
}

json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

// spec.json's keys: the table's rows, then the structured keys read by hand.
std::string known_keys() {
  std::string keys;
  for (const SpecField& f : spec_fields())
    if (f.json) keys += std::string(keys.empty() ? "" : ", ") + f.key;
  return keys + ", tf, anti_windup, disturbance, uncertainty, format";
}


}  // namespace

TuneSpec parse_tune_spec_json(std::string_view text, const std::string& source, const TuneSpec& base) {
  const json document = parse_json_text(text, source);
  if (!document.is_object()) throw DataError(source + ": must be a JSON object of spec fields");
  const SpecReader r(source);
  TuneSpec s = base;
  for (auto it = document.begin(); it != document.end(); ++it) {
    const std::string key = normalized(it.key());
    const json& v = it.value();
    if (const SpecField* field = find_spec_field(key); field != nullptr && field->json) {
      set_field(*field, s, r.field(*field, v, it.key()));
    } else if (key == "format") {
      if (!v.is_string() || v.get<std::string>() != kSpecFormat)
        r.fail(it.key(), std::string("must be \"") + kSpecFormat + "\"");
    } else if (key == "tf") {
      if (v.is_string() && v.get<std::string>() == "auto") {
        s.tune_filter = true;
      } else {
        if (!v.is_number()) r.fail(it.key(), std::string("must be a number >= 0 or \"auto\", found ") + type_name(v));
        s.Tf = r.number(v, it.key());
        s.tune_filter = false;
        const std::string problem = field_problem(*find_spec_field(&TuneSpec::Tf), s.Tf, FieldSource::kJson);
        if (!problem.empty()) r.fail(it.key(), problem + " or \"auto\"");
      }
    } else if (key == "anti_windup") {
      if (!v.is_string() || !parse_anti_windup(v.get<std::string>(), s.anti_windup))
        r.fail(it.key(), "must be \"none\", \"clamping\" or \"back-calculation\"");
    } else if (key == "disturbance") {
      const SpecField& time = *find_spec_field(&TuneSpec::disturbance_time);
      const SpecField& amplitude = *find_spec_field(&TuneSpec::disturbance_amplitude);
      if (v.is_null()) {
        s.disturbance_time = kInf;
        s.disturbance_amplitude = 0.0;
      } else if (v.is_array() && v.size() == 2) {
        s.disturbance_time = r.field(time, v[0], it.key() + "[0]");
        s.disturbance_amplitude = r.field(amplitude, v[1], it.key() + "[1]");
      } else if (v.is_object() && v.contains("time") && v.contains("amplitude") && v.size() == 2) {
        s.disturbance_time = r.field(time, v["time"], it.key() + ".time");
        s.disturbance_amplitude = r.field(amplitude, v["amplitude"], it.key() + ".amplitude");
      } else {
        r.fail(it.key(), "must be [TIME, AMPLITUDE] or {\"time\": T, \"amplitude\": A}");
      }
    } else if (key == "uncertainty") {
      if (v.is_string()) {
        try {
          apply_uncertainty_spec(v.get<std::string>(), s);
        } catch (const InvalidArgument& e) {
          r.fail(it.key(), e.what());
        }
      } else if (v.is_null()) {
        s.unmodelled = false;
      } else if (v.is_object()) {
        s.unmodelled = true;
        for (auto u = v.begin(); u != v.end(); ++u) {
          const std::string name = it.key() + "." + u.key();
          double TuneSpec::*member = u.key() == "K"       ? &TuneSpec::gain_uncertainty
                                     : u.key() == "tau"   ? &TuneSpec::tau_uncertainty
                                     : u.key() == "delay" ? &TuneSpec::extra_delay
                                     : u.key() == "lag"   ? &TuneSpec::actuator_lag
                                                          : nullptr;
          if (member == nullptr) r.fail(name, "unknown key (known: K, tau, delay [s], lag [s])");
          s.*member = r.field(*find_spec_field(member), u.value(), name);
        }
      } else {
        r.fail(it.key(), "must be {\"K\", \"tau\", \"delay\", \"lag\"}, a string such as \"K=20%,tau=20%,delay=1,lag=0.001\", or null");
      }
    } else {
      r.fail(it.key(), "unknown key (known: " + known_keys() + ")");
    }
  }
  if (!(s.weight_iae + s.weight_itae + s.weight_effort > 0.0))
    r.fail("weight_iae, weight_itae, weight_effort", "at least one objective weight must be > 0");
  return s;
}

TuneSpec read_tune_spec_file(const std::string& path, const TuneSpec& base) {
  return parse_tune_spec_json(read_text_file(path), path, base);
}

bool read_plant_uncertainty(const json& document, const std::string& source, PlantUncertainty& u,
                            bool& correlated) {
  u = PlantUncertainty{};
  correlated = false;
  if (!document.is_object() || !document.contains("stddev") || document["stddev"].is_null()) return false;
  const json& stddev = document["stddev"];
  if (!stddev.is_object()) throw DataError(source + ": stddev: must be an object {\"K\": sigma, ...}");
  for (auto it = stddev.begin(); it != stddev.end(); ++it) {
    if (it.value().is_null()) continue;  // not available (identify could not estimate it)
    if (!it.value().is_number() || !std::isfinite(it.value().get<double>()) || it.value().get<double>() < 0.0)
      throw DataError(source + ": stddev." + it.key() + ": must be a number >= 0 (or null)");
    u.names.push_back(it.key());
    u.stddev.push_back(it.value().get<double>());
  }
  if (!document.contains("correlation") || document["correlation"].is_null()) return true;
  const json& c = document["correlation"];
  if (!c.is_object() || !c.contains("names") || !c.contains("matrix") || !c["names"].is_array() ||
      !c["matrix"].is_array())
    throw DataError(source + ": correlation: must be {\"names\": [...], \"matrix\": [[...]]}");
  const json& names = c["names"];
  const json& matrix = c["matrix"];
  const std::size_t m = names.size();
  if (matrix.size() != m)
    throw DataError(source + ": correlation.matrix: must have one row per name (" + std::to_string(m) + ")");
  std::vector<std::string> cnames;
  for (std::size_t i = 0; i < m; ++i) {
    if (!names[i].is_string()) throw DataError(source + ": correlation.names[" + std::to_string(i) + "]: must be a string");
    cnames.push_back(names[i].get<std::string>());
    if (!matrix[i].is_array() || matrix[i].size() != m)
      throw DataError(source + ": correlation.matrix[" + std::to_string(i) + "]: must have " + std::to_string(m) +
                      " entries");
  }
  // Reorder into the stddev order; an unavailable (null) entry is treated as uncorrelated.
  const std::size_t n = u.names.size();
  u.correlation.assign(n * n, 0.0);
  for (std::size_t a = 0; a < n; ++a) {
    u.correlation[a * n + a] = 1.0;
    const auto ia = std::find(cnames.begin(), cnames.end(), u.names[a]);
    if (ia == cnames.end()) continue;
    for (std::size_t b = 0; b < n; ++b) {
      if (a == b) continue;
      const auto ib = std::find(cnames.begin(), cnames.end(), u.names[b]);
      if (ib == cnames.end()) continue;
      const json& entry = matrix[static_cast<std::size_t>(ia - cnames.begin())][static_cast<std::size_t>(ib - cnames.begin())];
      if (entry.is_null()) continue;
      if (!entry.is_number() || std::fabs(entry.get<double>()) > 1.0 + 1e-9)
        throw DataError(source + ": correlation.matrix: entry (" + u.names[a] + ", " + u.names[b] +
                        ") must be a number in [-1, 1] (or null)");
      u.correlation[a * n + b] = entry.get<double>();
    }
  }
  correlated = true;
  return true;
}

json tune_metrics_to_json(const TuneMetrics& m) {
  json j;
  j["unstable"] = m.unstable;
  j["overshoot"] = number_or_null(m.overshoot_percent);
  j["rise_time"] = number_or_null(m.rise_time);
  j["settling_time"] = number_or_null(m.settling_time);
  j["steady_state_error"] = number_or_null(m.steady_state_error);
  j["peak"] = number_or_null(m.peak);
  j["peak_time"] = number_or_null(m.peak_time);
  j["final_value"] = number_or_null(m.final_value);
  j["iae"] = number_or_null(m.iae);
  j["itae"] = number_or_null(m.itae);
  j["effort"] = number_or_null(m.effort);
  j["max_abs_input"] = number_or_null(m.max_abs_input);
  j["saturated_fraction"] = number_or_null(m.saturated_fraction);
  j["hold_reversals"] = m.hold_reversals;
  j["hunting"] = m.hunting;
  if (m.noise_figures)
    j["standstill"] = {{"input_noise_predicted", number_or_null(m.input_noise)},
                       {"input_stddev", number_or_null(m.hold_input_stddev)},
                       {"input_total_variation", number_or_null(m.hold_total_variation)},
                       {"rail_fraction", number_or_null(m.hold_rail_fraction)}};
  else
    j["standstill"] = nullptr;
  if (!std::isnan(m.tracking_error)) j["tracking_error"] = m.tracking_error;
  if (m.disturbance_run) {
    j["disturbance"] = {{"peak", number_or_null(m.disturbance_peak)},
                        {"recovery_time", number_or_null(m.recovery_time)},
                        {"iae", number_or_null(m.disturbance_iae)}};
  } else {
    j["disturbance"] = nullptr;
  }
  return j;
}

json margins_to_json(const LoopMargins& m) {
  return {{"gain_margin", number_or_null(m.gain_margin)},
          {"gain_margin_db", number_or_null(m.gain_margin_db)},
          {"phase_margin", number_or_null(m.phase_margin)},
          {"crossover", number_or_null(m.crossover)},
          {"phase_crossover", number_or_null(m.phase_crossover)},
          {"ms", number_or_null(m.ms)}};
}

json spec_to_json(const TuneSpec& s) {
  json j;
  j["format"] = kSpecFormat;
  for (const SpecField& f : spec_fields()) {
    if (!f.json) continue;
    if (f.whole != nullptr) j[f.key] = s.*f.whole;
    else j[f.key] = number_or_null(s.*f.number);
  }
  j["tf"] = s.tune_filter ? json("auto") : json(s.Tf);
  j["anti_windup"] = to_string(s.anti_windup);
  j["disturbance"] = std::isfinite(s.disturbance_time) ? json::array({s.disturbance_time, s.disturbance_amplitude})
                                                       : json(nullptr);
  if (s.unmodelled)
    j["uncertainty"] = {{"K", s.gain_uncertainty}, {"tau", s.tau_uncertainty},
                        {"delay", std::isnan(s.extra_delay) ? json(nullptr) : json(s.extra_delay)},
                        {"lag", std::isnan(s.actuator_lag) ? json(nullptr) : json(s.actuator_lag)}};
  else
    j["uncertainty"] = nullptr;
  return j;
}

json tradeoff_to_json(const std::vector<TradeoffPoint>& front) {
  json out = json::array();
  for (const TradeoffPoint& p : front) {
    const TuneResult& r = p.result;
    out.push_back({{"max_input_noise", p.max_input_noise},
                   {"satisfied", r.satisfied},
                   {"kp", r.gains.kp},
                   {"ki", r.gains.ki},
                   {"kd", r.gains.kd},
                   {"Tf", r.gains.Tf},
                   {"settling_time", number_or_null(r.metrics.settling_time)},
                   {"overshoot", number_or_null(r.metrics.overshoot_percent)},
                   {"input_noise", number_or_null(r.metrics.input_noise)},
                   {"hold_input_stddev", number_or_null(r.metrics.hold_input_stddev)},
                   {"ms", number_or_null(r.margins.ms)},
                   {"chosen", p.chosen}});
  }
  return out;
}

void apply_uncertainty_spec(const std::string& text, TuneSpec& s) {
  if (text == "none") {
    s.unmodelled = false;
    return;
  }
  s.unmodelled = true;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    const std::string item = text.substr(begin, end - begin);
    const std::size_t eq = item.find('=');
    const std::string name = eq == std::string::npos ? item : item.substr(0, eq);
    std::string value = eq == std::string::npos ? std::string() : item.substr(eq + 1);
    const bool percent = !value.empty() && value.back() == '%';
    if (percent) value.pop_back();
    double x = 0.0;
    std::size_t used = 0;
    try {
      x = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (value.empty() || used != value.size() || !std::isfinite(x) || x < 0.0)
      throw InvalidArgument("'" + item + "' is not NAME=VALUE with a number >= 0 (e.g. K=20%,tau=20%,delay=1,lag=0.001, or none)");
    if (name == "K" || name == "tau") {
      const double fraction = percent ? x / 100.0 : x;
      if (!(fraction < 0.9)) throw InvalidArgument("'" + item + "': must be below 90 %");
      (name == "K" ? s.gain_uncertainty : s.tau_uncertainty) = fraction;
    } else if (name == "delay") {
      // delay=N: N controller samples (resolved against sample_time when the spec is complete).
      if (percent) throw InvalidArgument("'" + item + "': delay is in samples, not a percentage");
      s.extra_delay = x * s.sample_time;
    } else if (name == "lag") {
      if (percent) throw InvalidArgument("'" + item + "': lag is in seconds, not a percentage");
      s.actuator_lag = x;
    } else {
      throw InvalidArgument("'" + item + "': unknown name '" + name + "' (K, tau, delay [samples], lag [s], or none)");
    }
    begin = end + 1;
  }
}

std::string search_termination(const TuneResult& r) {
  const std::string& message = r.optimizer_message;
  const std::size_t colon = message.rfind(": ");
  const std::string last = colon == std::string::npos ? message : message.substr(colon + 2);
  if (last == "ftol reached" || last == "xtol reached" || last == "success" || last == "stopval reached")
    return "converged";
  if (last == "evaluation budget reached" || last == "skipped (budget)") return "budget";
  return "other";
}

namespace {

// Largest |e| of a tracking-error series while the profile moves (t ≤ duration).
double largest_error(const std::vector<double>& time, const std::vector<double>& error, double duration) {
  double largest = 0.0;
  for (std::size_t k = 0; k < error.size() && k < time.size(); ++k)
    if (time[k] <= duration + 1e-9) largest = std::max(largest, std::fabs(error[k]));
  return largest;
}

}  // namespace

json cascade_to_json(const CascadeGains& c) {
  return {{"position_p", c.position_p},         {"velocity_p", c.velocity_p},
          {"velocity_i", c.velocity_i},         {"velocity_d", c.velocity_d},
          {"output_ramp", c.output_ramp},       {"velocity_filter_tf", c.velocity_filter_tf},
          {"velocity_limit", number_or_null(c.velocity_limit)},
          {"output_limit", number_or_null(c.output_limit)},
          {"Ts", c.Ts},                         {"integral", to_string(c.integral)}};
}

void add_structure_json(const TuneResult& r, const TuneSpec& spec, json& j) {
  j["structure"] = spec.structure == TuneSpec::Structure::kCascade ? "cascade" : "pid";
  j["loop"] = spec.loop == TuneSpec::Loop::kVelocity ? "velocity" : "position";
  if (spec.structure == TuneSpec::Structure::kCascade || spec.loop == TuneSpec::Loop::kVelocity)
    j["cascade"] = cascade_to_json(r.cascade);
  if (spec.reference.kind == MotionProfile::Kind::kNone) return;
  const MotionProfile& p = spec.reference;
  const MotionPlan plan(p);
  json reference = {{"kind", to_string(p.kind)}, {"distance", p.distance}, {"velocity", p.velocity},
                    {"acceleration", p.acceleration}, {"duration", plan.duration()},
                    {"max_tracking_error", number_or_null(spec.max_tracking_error)}};
  if (p.kind == MotionProfile::Kind::kSCurve) reference["jerk"] = p.jerk;
  j["reference"] = reference;
  // The feedforward the tuning simulated (u_ff = kG + kS·sign v + kV·v + kA·a, before the clamp), and
  // the tuned controller's tracking error with and without it on the nominal model, noise-free.
  j["tracking"] = {
      {"feedforward", spec.feedforward},
      {"convention", "u = PID + kG + kS*sign(v_ref) + kV*v_ref + kA*a_ref, added before the output clamp"},
      {"kS", spec.ff_static},
      {"kV", spec.ff_velocity},
      {"kA", spec.ff_acceleration},
      {"kG", spec.ff_offset},
      {"max_error_feedforward", largest_error(r.tracking_time, r.tracking_error_feedforward, plan.duration())},
      {"max_error_feedback_only", largest_error(r.tracking_time, r.tracking_error_feedback_only, plan.duration())},
      {"time", r.tracking_time},
      {"error_feedforward", r.tracking_error_feedforward},
      {"error_feedback_only", r.tracking_error_feedback_only}};
}

json tune_result_to_json(const TuneResult& r, const TuneSpec& spec, const TuneOptions& options, bool correlated) {
  json j = gains_to_json(r.gains);
  j["satisfied"] = r.satisfied;
  j["status"] = to_string(r.status);
  j["cost"] = r.cost;
  j["objective"] = r.nominal_score.objective;
  j["evaluations"] = r.evaluations;
  j["history"] = r.history;
  j["metrics"] = tune_metrics_to_json(r.metrics);
  j["margins"] = margins_to_json(r.margins);
  json requirements = json::array();
  for (const Requirement& q : r.requirements)
    requirements.push_back({{"name", q.name}, {"unit", q.unit}, {"limit", number_or_null(q.limit)},
                            {"achieved", number_or_null(q.achieved)}, {"miss", number_or_null(q.miss)},
                            {"met", q.met}});
  j["requirements"] = requirements;
  json baselines = json::array();
  for (const Baseline& b : r.baselines) {
    json e = {{"name", b.name}, {"kp", b.gains.kp}, {"ki", b.gains.ki}, {"kd", b.gains.kd}};
    if (b.applicable) {
      e["metrics"] = tune_metrics_to_json(b.metrics);
      e["margins"] = margins_to_json(b.margins);
      e["satisfied"] = b.score.satisfied;
      e["cost"] = b.score.cost;
    } else {
      e["metrics"] = nullptr;
      e["satisfied"] = false;
      e["cost"] = nullptr;
      e["note"] = b.note;
    }
    baselines.push_back(e);
  }
  j["baselines"] = baselines;
  j["spec"] = spec_to_json(spec);
  j["search"] = {{"algorithm", options.algorithm},
                 {"local_algorithm", options.local_algorithm},
                 {"max_evaluations", options.max_evaluations},
                 {"seed", options.seed},
                 {"message", r.optimizer_message},
                 {"termination", search_termination(r)},
                 {"converged", search_termination(r) == "converged"},
                 {"log10_lower", {r.lower[0], r.lower[1], r.lower[2], r.lower[3]}},
                 {"log10_upper", {r.upper[0], r.upper[1], r.upper[2], r.upper[3]}}};
  json set = json::array();
  for (const SetMember& member : r.uncertainty_set) {
    json misses = json::array();
    for (const Requirement& q : member.requirements)
      if (!q.met) misses.push_back(q.name);
    set.push_back({{"name", member.name}, {"K", member.plant.K}, {"tau", member.plant.tau},
                   {"delay", member.plant.delay}, {"actuator_lag", member.path.actuator_lag},
                   {"metrics", tune_metrics_to_json(member.metrics)}, {"satisfied", member.satisfied},
                   {"missed", misses}});
  }
  j["uncertainty_set"] = set;
  j["notes"] = r.bound_notes;
  if (r.robust_plants > 0)
    j["robust"] = {{"plants", r.robust_plants}, {"fraction_satisfied", r.robust_fraction}, {"correlated", correlated}};
  add_structure_json(r, spec, j);
  return j;
}

}  // namespace motortune::io
