// motortune I/O — model.json's sections beyond the plant, typed (what the report reads), symmetric to
// identify_json.hpp's writers (identify_result_to_json, fit_figures_to_json, validation_to_json,
// measurement_to_json, warning_to_json, model_choice_to_json).
//
// Contract of model_sections_from_json(document, source):
//   * an absent section (and one written null) is an absent field: std::nullopt, an empty list, false —
//     a model.json from before the section, or written by hand, still reads;
//   * a present section must be an object (an array where a list is written) holding the keys its writer
//     always writes; a missing one, or one of the wrong type, is a DataError naming the file and the key
//     ("model.json: fit.rmse: missing", "model.json: validation.lags: must be a number");
//   * a number written null (a figure that does not exist, dump_json's spelling of NaN/∞) reads as NaN.
// Keys the writers add only sometimes (fit.iterations, fit.termination, a candidate's prediction_rmse),
// and counts no page shows (validation.prediction_samples, …_segments, fit_samples, fit_segments,
// fit_horizon, white), are optional but still type-checked. Unknown keys are ignored, as every
// model.json reader does.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "motortune/identify_types.hpp"
#include "motortune/measurement_model.hpp"

namespace motortune::io {

/// "identification": how the model was fitted.
struct IdentificationInfo {
  FrictionModel friction = FrictionModel::kCoulomb;  ///< the friction model fitted (the chosen one for auto)
  OutputKind output_kind = OutputKind::kPosition;    ///< what the log's output column measures
  double sample_time = 0.0;                          ///< the log's sample time [s]; NaN when null
  double delay_samples = 0.0;                        ///< the delay in samples [-]; NaN when absent
  std::vector<std::string> sources;                  ///< the logs fitted (absent: none)
};

/// "fit": the fit figures (fit_figures_to_json) with identify's additions.
struct FitSection {
  FitFigures figures;                ///< rmse [out], nrmse_fit_percent [%], samples, segments, horizon [s]
  double iterations = 0.0;           ///< solver iterations [-]; NaN when absent
  std::string termination;           ///< the solver's message; empty when absent
};

/// "correlation": {"names": [...], "matrix": [[...]]} (NaN for a null entry).
struct CorrelationSection {
  std::vector<std::string> names;
  std::vector<std::vector<double>> matrix;  ///< [-]
};

/// "validation" (validation_to_json); a file from before the open-loop prediction wrote only the fit
/// figures with the states refitted, as "rmse" and "nrmse_fit_percent".
struct ValidationSection {
  bool open_loop = true;      ///< the current form (prediction_rmse present); false: the older one
  ValidationFigures figures;  ///< the older form fills figures.fit.rmse and .nrmse_fit_percent only
};

/// Every section of model.json the report shows, typed. The plant itself is ModelDocument::plant.
struct ModelSections {
  /// The plant keys as written ("K", "tau", "coulomb", "static", "offset", "delay", "u_max"): a key
  /// absent from the file is absent here, one written null (no saturation) is NaN.
  std::map<std::string, double> plant_written;
  std::optional<IdentificationInfo> identification;
  std::optional<FitSection> fit;
  /// "stddev": σ per fitted parameter (NaN: null, unavailable); `stddev_written` when the key is there at
  /// all, and `stddev` empty-valued (nullopt) when it is written null (the covariance unavailable).
  bool stddev_written = false;
  std::optional<std::map<std::string, double>> stddev;
  std::optional<CorrelationSection> correlation;
  std::vector<Warning> warnings;                ///< warnings_from_json (identify_json.hpp)
  std::optional<MeasurementModel> measurement;  ///< "measurement" (measurement_to_json)
  std::optional<SamplingSummary> sampling;      ///< sampling_from_json (identify_json.hpp)
  std::optional<ValidationSection> validation;
  std::optional<ModelChoice> model_choice;      ///< candidates' plants are not written: left default
  bool given_written = false;                   ///< "given" is there (ModelDocument::given holds it)
};

/// Reads the sections of a parsed model.json document (see the contract above). Throws DataError
/// "SOURCE: section.key: …".
ModelSections model_sections_from_json(const nlohmann::json& document, const std::string& source);

/// model.json's "model_choice" (--friction auto): {"candidates": [{"friction", "rmse", "samples",
/// "parameters", "bic", "prediction_rmse", "from_subset"}, …], "chosen", "criterion", "reason"}.
nlohmann::json model_choice_to_json(const ModelChoice& choice);

}  // namespace motortune::io
