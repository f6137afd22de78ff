#include "motortune/io/identify_json.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "motortune/error.hpp"
#include "motortune/io/model_sections.hpp"
#include "motortune/io/csv.hpp"

namespace motortune::io {
namespace {

// NaN has no JSON spelling; an unavailable figure is null.
nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); }

}  // namespace

nlohmann::json measurement_to_json(const MeasurementModel& m) {
  return {{"counts_per_unit", m.counts_per_unit},
          {"quantum", m.quantum},
          {"quantum_method", m.quantum_method},
          {"noise_stddev", m.noise_stddev},
          {"noise_method", m.noise_method},
          {"refresh_period", number_or_null(m.refresh_period)},
          {"velocity_lag", number_or_null(m.velocity_lag)}};
}

nlohmann::json fit_figures_to_json(const FitFigures& f) {
  return {{"rmse", f.rmse},
          {"nrmse_fit_percent", f.nrmse_fit_percent},
          {"samples", f.samples},
          {"segments", f.segments},
          {"horizon", f.horizon}};
}

nlohmann::json validation_to_json(const ValidationFigures& v) {
  return {{"prediction_rmse", v.prediction_rmse},
          {"prediction_nrmse_percent", v.prediction_nrmse_percent},
          {"prediction_samples", v.prediction_samples},
          {"prediction_segments", v.prediction_segments},
          {"horizon", v.horizon},
          {"state_window", v.state_window},
          {"fit_rmse", v.fit.rmse},
          {"fit_nrmse_percent", v.fit.nrmse_fit_percent},
          {"fit_samples", v.fit.samples},
          {"fit_segments", v.fit.segments},
          {"fit_horizon", v.fit.horizon},
          {"lags", v.lags},
          {"outside_fraction", v.outside_fraction},
          {"ljung_box_q", v.ljung_box_q},
          {"p_value", v.p_value},
          {"white", v.white},
          {"verdict", v.verdict}};
}

nlohmann::json identify_result_to_json(const IdentifyResult& r, const Units& units,
                                       const std::vector<std::string>& sources, const ValidationFigures* validation) {
  nlohmann::json out = model_to_json(r.plant, units);
  nlohmann::json stddev = nlohmann::json::object();
  for (std::size_t i = 0; i < r.names.size(); ++i) stddev[r.names[i]] = number_or_null(r.stddev[i]);
  out["stddev"] = stddev;
  // (A result made before the empirical σ, or by hand, may lack the per-source sets: then none are written.)
  if (r.stddev_source.size() == r.names.size() && r.stddev_linearized.size() == r.names.size() &&
      r.stddev_empirical.size() == r.names.size()) {
    nlohmann::json source = nlohmann::json::object(), linearized = nlohmann::json::object(),
                   empirical = nlohmann::json::object();
    for (std::size_t i = 0; i < r.names.size(); ++i) {
      source[r.names[i]] = to_string(r.stddev_source[i]);
      linearized[r.names[i]] = number_or_null(r.stddev_linearized[i]);
      empirical[r.names[i]] = number_or_null(r.stddev_empirical[i]);
    }
    out["stddev_source"] = source;
    out["stddev_linearized"] = linearized;
    out["stddev_empirical"] = empirical;
  }
  nlohmann::json matrix = nlohmann::json::array();
  for (const auto& row : r.correlation) {
    nlohmann::json values = nlohmann::json::array();
    for (double c : row) values.push_back(number_or_null(c));
    matrix.push_back(values);
  }
  out["correlation"] = {{"names", r.names}, {"matrix", matrix}};
  nlohmann::json fit = fit_figures_to_json(r.fit);
  fit["iterations"] = r.iterations;
  fit["termination"] = r.termination;
  fit["status"] = to_string(r.status);
  fit["residual_stddev"] = r.residual_stddev;
  out["fit"] = fit;
  nlohmann::json id = {{"friction", to_string(r.friction)},
                       {"output_kind", to_string(r.output_kind)},
                       {"delay", r.plant.delay},
                       {"delay_step", r.delay_step},
                       {"delay_samples", r.delay_samples},
                       {"sample_time", r.sample_time},
                       {"epsilon", r.epsilon},
                       {"stddev_groups", r.stddev_groups},
                       {"sources", sources}};
  if (r.friction == FrictionModel::kAsymmetric) {
    id["coulomb_positive"] = r.coulomb_positive;
    id["coulomb_negative"] = r.coulomb_negative;
  }
  out["identification"] = id;
  const SamplingSummary& sm = r.sampling;
  out["sampling"] = {{"rows", sm.rows},
                     {"fitted_samples", sm.fitted_samples},
                     {"median_interval", sm.median_interval},
                     {"min_interval", sm.min_interval},
                     {"max_interval", sm.max_interval},
                     {"histogram", {{"edges", sm.histogram_edges}, {"counts", sm.histogram_counts}}},
                     {"gap_threshold", sm.gap_threshold},
                     {"gaps", sm.gaps},
                     {"refresh_period", number_or_null(sm.refresh_period)}};
  // The fit window as given (null: the whole log; an open side null), and the parameters the user fixed.
  const bool windowed = std::isfinite(r.window_start) || std::isfinite(r.window_end);
  out["fit_window"] = windowed ? nlohmann::json{{"start", number_or_null(r.window_start)}, {"end", number_or_null(r.window_end)}}
                               : nlohmann::json();
  out["given"] = r.given;
  if (validation) out["validation"] = validation_to_json(*validation);
  if (!r.model_choice.candidates.empty()) out["model_choice"] = model_choice_to_json(r.model_choice);
  nlohmann::json warnings = nlohmann::json::array();
  for (const Warning& w : r.warnings) warnings.push_back(warning_to_json(w));
  out["warnings"] = warnings;
  return out;
}

namespace {

// One of the per-parameter objects {"K": …, …}; false when absent.
template <typename Read>
bool read_per_parameter(const nlohmann::json& document, const char* key, const std::string& source, Read&& read) {
  if (!document.contains(key) || document[key].is_null()) return false;
  const nlohmann::json& object = document[key];
  if (!object.is_object()) throw DataError(source + ": " + key + ": must be an object {\"K\": …, …}");
  for (const auto& [name, value] : object.items()) read(name, value, source + ": " + key + "." + name);
  return true;
}

}  // namespace

bool stddev_sets_from_json(const nlohmann::json& document, const std::string& source, StddevSets& out) {
  out = StddevSets{};
  if (!document.is_object()) return false;
  auto number = [](const nlohmann::json& value, const std::string& where) {
    if (value.is_null()) return std::numeric_limits<double>::quiet_NaN();
    if (!value.is_number() || !(value.get<double>() >= 0.0) || !std::isfinite(value.get<double>()))
      throw DataError(where + ": must be a number >= 0 (or null)");
    return value.get<double>();
  };
  const bool has_source = read_per_parameter(
      document, "stddev_source", source, [&](const std::string& name, const nlohmann::json& value, const std::string& where) {
        StddevSource s;
        if (!value.is_string() || !parse_stddev_source(value.get<std::string>(), s))
          throw DataError(where + ": must be \"linearized\" or \"empirical\"");
        out.source[name] = s;
      });
  const bool has_linearized = read_per_parameter(
      document, "stddev_linearized", source,
      [&](const std::string& name, const nlohmann::json& value, const std::string& where) {
        out.linearized[name] = number(value, where);
      });
  const bool has_empirical = read_per_parameter(
      document, "stddev_empirical", source,
      [&](const std::string& name, const nlohmann::json& value, const std::string& where) {
        out.empirical[name] = number(value, where);
      });
  return has_source || has_linearized || has_empirical;
}

nlohmann::json warning_to_json(const Warning& w) {
  nlohmann::json parameters = nlohmann::json::object();
  for (const auto& [name, value] : w.parameters) parameters[name] = number_or_null(value);
  return {{"kind", to_string(w.kind)}, {"subjects", w.subjects}, {"parameters", parameters}, {"message", w.message}};
}

std::vector<Warning> warnings_from_json(const nlohmann::json& document, const std::string& source) {
  std::vector<Warning> out;
  if (!document.is_object() || !document.contains("warnings")) return out;
  const nlohmann::json& list = document["warnings"];
  if (!list.is_array()) throw DataError(source + ": \"warnings\" must be an array");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const nlohmann::json& entry = list[i];
    const std::string where = source + ": warnings[" + std::to_string(i) + "]";
    Warning w;
    if (entry.is_string()) {  // (a file from before the typed warnings)
      w.message = entry.get<std::string>();
      out.push_back(std::move(w));
      continue;
    }
    if (!entry.is_object() || !entry.contains("kind") || !entry["kind"].is_string() || !entry.contains("message") ||
        !entry["message"].is_string())
      throw DataError(where + ": expected a string or an object with \"kind\" and \"message\" strings");
    if (!parse_warning_kind(entry["kind"].get<std::string>(), w.kind))
      throw DataError(where + ": unknown kind \"" + entry["kind"].get<std::string>() + "\"");
    w.message = entry["message"].get<std::string>();
    if (entry.contains("subjects")) {
      if (!entry["subjects"].is_array()) throw DataError(where + ": \"subjects\" must be an array of names");
      for (const nlohmann::json& s : entry["subjects"]) {
        if (!s.is_string()) throw DataError(where + ": \"subjects\" must be an array of names");
        w.subjects.push_back(s.get<std::string>());
      }
    }
    if (entry.contains("parameters")) {
      if (!entry["parameters"].is_object()) throw DataError(where + ": \"parameters\" must be an object");
      for (const auto& [name, value] : entry["parameters"].items()) {
        if (value.is_null()) w.parameters[name] = std::numeric_limits<double>::quiet_NaN();
        else if (value.is_number()) w.parameters[name] = value.get<double>();
        else throw DataError(where + ": parameter \"" + name + "\" must be a number");
      }
    }
    out.push_back(std::move(w));
  }
  return out;
}

bool sampling_from_json(const nlohmann::json& document, const std::string& source, SamplingSummary& out) {
  if (!document.is_object() || !document.contains("sampling") || document["sampling"].is_null()) return false;
  const nlohmann::json& s = document["sampling"];
  const auto fail = [&](const std::string& key, const std::string& message) {
    throw DataError(source + ": sampling." + key + ": " + message);
  };
  if (!s.is_object()) fail("", "must be an object");
  const auto number = [&](const char* key, bool nullable) {
    if (!s.contains(key) || (nullable && s[key].is_null())) return std::numeric_limits<double>::quiet_NaN();
    if (!s[key].is_number() || !std::isfinite(s[key].get<double>()) || s[key].get<double>() < 0.0)
      fail(key, nullable ? "must be a number >= 0 or null" : "must be a number >= 0");
    return s[key].get<double>();
  };
  const auto count = [&](const nlohmann::json& v, const std::string& key) {
    if (!v.is_number_integer() || v.get<long long>() < 0) fail(key, "must be a whole number >= 0");
    return v.get<std::size_t>();
  };
  SamplingSummary r;
  if (s.contains("rows")) r.rows = count(s["rows"], "rows");
  if (s.contains("fitted_samples")) r.fitted_samples = count(s["fitted_samples"], "fitted_samples");
  if (s.contains("gaps")) r.gaps = count(s["gaps"], "gaps");
  r.median_interval = number("median_interval", false);
  r.min_interval = number("min_interval", false);
  r.max_interval = number("max_interval", false);
  r.gap_threshold = number("gap_threshold", false);
  r.refresh_period = number("refresh_period", true);
  for (double* v : {&r.median_interval, &r.min_interval, &r.max_interval, &r.gap_threshold})
    if (std::isnan(*v)) *v = 0.0;  // absent
  if (s.contains("histogram")) {
    const nlohmann::json& h = s["histogram"];
    if (!h.is_object() || !h.contains("edges") || !h.contains("counts") || !h["edges"].is_array() || !h["counts"].is_array())
      fail("histogram", "must be {\"edges\": [...], \"counts\": [...]}");
    for (const nlohmann::json& c : h["counts"]) r.histogram_counts.push_back(count(c, "histogram.counts"));
    for (const nlohmann::json& e : h["edges"]) {
      if (!e.is_number() || !std::isfinite(e.get<double>()) || (!r.histogram_edges.empty() && !(e.get<double>() >= r.histogram_edges.back())))
        fail("histogram.edges", "must be non-decreasing finite numbers");
      r.histogram_edges.push_back(e.get<double>());
    }
    if (r.histogram_edges.size() != (r.histogram_counts.empty() ? r.histogram_edges.size() : r.histogram_counts.size() + 1))
      fail("histogram.edges", "must have one more entry than histogram.counts");
  }
  out = std::move(r);
  return true;
}

std::string fit_traces_to_csv(const std::vector<FitTrace>& traces) {
  std::vector<double> index, time, measured, simulated, residual;
  for (std::size_t i = 0; i < traces.size(); ++i) {
    const FitTrace& t = traces[i];
    for (std::size_t k = 0; k < t.time.size(); ++k) {
      index.push_back(static_cast<double>(i + 1));
      time.push_back(t.time[k]);
      measured.push_back(t.measured[k]);
      simulated.push_back(t.simulated[k]);
      residual.push_back(t.measured[k] - t.simulated[k]);
    }
  }
  return format_csv({"experiment", "time", "measured", "simulated", "residual"},
                    {&index, &time, &measured, &simulated, &residual});
}

}  // namespace motortune::io
