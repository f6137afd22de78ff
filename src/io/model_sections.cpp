#include "motortune/io/model_sections.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "motortune/error.hpp"
#include "motortune/io/identify_json.hpp"
#include "section_reader.hpp"

namespace motortune::io {
namespace {

using detail::kNaN;
using detail::SectionReader;
using detail::top_section;

constexpr const char* kPlantKeys[] = {"K", "tau", "coulomb", "static", "offset", "delay", "u_max"};

FrictionModel friction_of(const SectionReader& r, const char* key) {
  FrictionModel model = FrictionModel::kCoulomb;
  const std::string name = r.text(key);
  if (!parse_friction_model(name, model)) r.fail(key, "unknown friction model \"" + name + "\"");
  return model;
}

IdentificationInfo identification_of(const SectionReader& r) {
  IdentificationInfo id;
  id.friction = friction_of(r, "friction");
  const std::string kind = r.text("output_kind");
  if (!parse_output_kind(kind, id.output_kind)) r.fail("output_kind", "must be \"position\" or \"velocity\"");
  id.sample_time = r.number("sample_time", false);
  id.delay_samples = r.number("delay_samples", false);
  id.sources = r.texts("sources", false);
  return id;
}

FitSection fit_of(const SectionReader& r) {
  FitSection f;
  f.figures.rmse = r.number("rmse");
  f.figures.nrmse_fit_percent = r.number("nrmse_fit_percent");
  f.figures.samples = r.count("samples");
  f.figures.segments = r.count("segments");
  f.figures.horizon = r.number("horizon");
  f.iterations = r.number("iterations", false);
  f.termination = r.text("termination", false);
  return f;
}

CorrelationSection correlation_of(const SectionReader& r) {
  CorrelationSection c;
  c.names = r.texts("names");
  if (!r.has("matrix") || !r.raw("matrix").is_array()) r.fail("matrix", r.has("matrix") ? "must be an array of rows" : "missing");
  for (const nlohmann::json& row : r.raw("matrix")) {
    if (!row.is_array() || row.size() != c.names.size()) r.fail("matrix", "must be " + std::to_string(c.names.size()) + " rows of " + std::to_string(c.names.size()) + " numbers");
    std::vector<double> values;
    for (const nlohmann::json& v : row) {
      if (!v.is_null() && !v.is_number()) r.fail("matrix", "must hold numbers");
      values.push_back(v.is_number() ? v.get<double>() : kNaN);
    }
    c.matrix.push_back(values);
  }
  if (c.matrix.size() != c.names.size()) r.fail("matrix", "must have one row per name");
  return c;
}

MeasurementModel measurement_of(const SectionReader& r) {
  MeasurementModel m;
  m.counts_per_unit = r.number("counts_per_unit");
  m.quantum = r.number("quantum");
  m.quantum_method = r.text("quantum_method");
  m.noise_stddev = r.number("noise_stddev");
  m.noise_method = r.text("noise_method");
  m.refresh_period = r.number("refresh_period");
  m.velocity_lag = r.number("velocity_lag");
  return m;
}

ValidationSection validation_of(const SectionReader& r) {
  ValidationSection s;
  ValidationFigures& v = s.figures;
  s.open_loop = r.has("prediction_rmse");
  if (!s.open_loop) {  // (a model.json from before the open-loop validation)
    v.fit.rmse = r.number("rmse");
    v.fit.nrmse_fit_percent = r.number("nrmse_fit_percent");
    return s;
  }
  v.prediction_rmse = r.number("prediction_rmse");
  v.prediction_nrmse_percent = r.number("prediction_nrmse_percent");
  v.prediction_samples = r.count("prediction_samples", false);
  v.prediction_segments = r.count("prediction_segments", false);
  v.horizon = r.number("horizon");
  v.state_window = r.number("state_window");
  v.fit.rmse = r.number("fit_rmse");
  v.fit.nrmse_fit_percent = r.number("fit_nrmse_percent");
  v.fit.samples = r.count("fit_samples", false);
  v.fit.segments = r.count("fit_segments", false);
  v.fit.horizon = r.number("fit_horizon", false);
  v.lags = static_cast<int>(r.count("lags"));
  v.outside_fraction = r.number("outside_fraction");
  v.ljung_box_q = r.number("ljung_box_q");
  v.p_value = r.number("p_value");
  v.white = r.flag("white", false, v.p_value >= 0.05);
  v.verdict = r.text("verdict");
  return s;
}

ModelChoice model_choice_of(const SectionReader& r) {
  ModelChoice c;
  for (const SectionReader& m : r.objects("candidates")) {
    ModelCandidate candidate;
    candidate.friction = friction_of(m, "friction");
    candidate.rmse = m.number("rmse");
    candidate.samples = m.count("samples", false);
    candidate.parameters = static_cast<int>(m.count("parameters", false));
    candidate.bic = m.number("bic");
    candidate.prediction_rmse = m.number("prediction_rmse", false);
    candidate.from_subset = m.flag("from_subset", false);
    c.candidates.push_back(candidate);
  }
  if (!r.has("candidates")) r.fail("candidates", "missing");
  c.chosen = friction_of(r, "chosen");
  c.criterion = r.text("criterion");
  c.reason = r.text("reason");
  return c;
}

}  // namespace

ModelSections model_sections_from_json(const nlohmann::json& document, const std::string& source) {
  ModelSections s;
  const auto plant = top_section(document, "plant", source);
  if (!plant) throw DataError(source + ": plant: missing");
  for (const char* key : kPlantKeys)
    if (plant->has(key)) s.plant_written[key] = plant->number(key);
  if (const auto r = top_section(document, "identification", source)) s.identification = identification_of(*r);
  if (const auto r = top_section(document, "fit", source)) s.fit = fit_of(*r);
  s.stddev_written = document.contains("stddev");
  if (s.stddev_written && !document["stddev"].is_null()) {
    const SectionReader r(document["stddev"], source + ": stddev");
    std::map<std::string, double> sigma;
    for (const auto& [name, value] : document["stddev"].items()) sigma[name] = r.number(name.c_str());
    s.stddev = sigma;
  } else if (!s.stddev_written) {
    s.stddev = std::map<std::string, double>{};  // (no key: nothing fitted with a σ, and nothing unavailable)
  }
  if (const auto r = top_section(document, "correlation", source)) s.correlation = correlation_of(*r);
  s.warnings = warnings_from_json(document, source);
  if (const auto r = top_section(document, "measurement", source)) s.measurement = measurement_of(*r);
  SamplingSummary sampling;
  if (sampling_from_json(document, source, sampling)) s.sampling = sampling;
  if (const auto r = top_section(document, "validation", source)) s.validation = validation_of(*r);
  if (const auto r = top_section(document, "model_choice", source)) s.model_choice = model_choice_of(*r);
  s.given_written = document.contains("given") && document["given"].is_array();
  return s;
}

nlohmann::json model_choice_to_json(const ModelChoice& choice) {
  nlohmann::json candidates = nlohmann::json::array();
  for (const ModelCandidate& c : choice.candidates)
    candidates.push_back({{"friction", to_string(c.friction)},
                          {"rmse", c.rmse},
                          {"samples", c.samples},
                          {"parameters", c.parameters},
                          {"bic", c.bic},
                          {"prediction_rmse", std::isfinite(c.prediction_rmse) ? nlohmann::json(c.prediction_rmse) : nlohmann::json()},
                          {"from_subset", c.from_subset}});
  return {{"candidates", candidates},
          {"chosen", to_string(choice.chosen)},
          {"criterion", choice.criterion},
          {"reason", choice.reason}};
}

}  // namespace motortune::io
