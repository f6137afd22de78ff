// motortune I/O — the identification result as a model.json document and as fit-data CSV.
//
// model.json (motortune.model/1, read back by read_model_file, which ignores the extra keys):
//   "plant", "units"      as model_to_json (json_files.hpp);
//   "stddev"              {"K": σ, "tau": σ, …} per fitted parameter (Ceres covariance scaled by the
//                         residual variance); null when the covariance is unavailable; per
//                         parameter the larger of the two below;
//   "stddev_source"       {"K": "empirical" | "linearized", …}: which one "stddev" is (a widening by
//                         the split halves counts as empirical);
//   "stddev_linearized"   {"K": σ, …} sqrt(diag σ²(JᵀJ)⁻¹), white residuals and the right model assumed;
//   "stddev_empirical"    {"K": σ, …} the sandwich over time blocks (null: too few segments);
//   "correlation"         {"names": [...], "matrix": [[...]]}, of the covariance "stddev" comes from
//                         (the smallest bounding both; tune --robust draws from it and "stddev");
//   "fit"                 {"rmse", "nrmse_fit_percent", "samples", "segments", "horizon", "iterations",
//                         "termination", "status", "residual_stddev"};
//   "identification"      {"friction", "output_kind", "delay_samples", "sample_time", "epsilon",
//                         "stddev_groups" (the sandwich's time blocks, 0 = none),
//                         "sources": [...], optional "coulomb_positive"/"coulomb_negative"};
//   "sampling"            {"rows", "fitted_samples", "median_interval", "min_interval", "max_interval",
//                         "histogram": {"edges": [s…], "counts": […]}, "gap_threshold", "gaps",
//                         "refresh_period" (null: fresh)} (identify_types.hpp SamplingSummary);
//   "fit_window"          {"start", "end"} [s] as --window gave them (a side null: open), null when the
//                         whole log was fitted;
//   "given"               ["u_max", "delay", "offset"]: the plant keys the options fixed (not fitted);
//   "validation"          optional, a held-out log (identify.hpp validate_model): {"prediction_rmse",
//                         "prediction_nrmse_percent", "prediction_samples", "prediction_segments",
//                         "horizon", "state_window" (the open-loop prediction, nothing refitted),
//                         "fit_rmse", "fit_nrmse_percent", "fit_samples", "fit_segments", "fit_horizon"
//                         (states fitted per segment), "lags", "outside_fraction", "ljung_box_q",
//                         "p_value", "white", "verdict" (whiteness of the fit residuals)};
//   "model_choice"        --friction auto only: {"candidates": [{"friction", "rmse", "samples",
//                         "parameters", "bic", "prediction_rmse" (null without --validate),
//                         "from_subset"}, …], "chosen", "criterion" ("bic" | "validation"), "reason"};
//   "warnings"            [{"kind": "halves_disagree", "subjects": ["K", "tau"],
//                           "parameters": {"K_first": 4.1, …}, "message": "…"}, …] (typed warnings,
//                         identify_types.hpp; files before the typed warnings hold plain strings, read
//                         back as kind "other").
// fit-data CSV: source index, time, measured, simulated, residual (= measured − simulated).
#pragma once

#include "motortune/measurement_model.hpp"
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "motortune/identify_types.hpp"
#include "motortune/io/json_files.hpp"

namespace motortune::io {

nlohmann::json fit_figures_to_json(const FitFigures& figures);

/// model.json's "validation" section (see the header).
nlohmann::json validation_to_json(const ValidationFigures& validation);

/// The model.json document of an identification; `validation` may be null.
nlohmann::json identify_result_to_json(const IdentifyResult& result, const Units& units,
                                       const std::vector<std::string>& sources,
                                       const ValidationFigures* validation = nullptr);

/// The per-source standard deviations of a model.json document, by parameter name (NaN: null).
struct StddevSets {
  std::map<std::string, StddevSource> source;
  std::map<std::string, double> linearized;
  std::map<std::string, double> empirical;
};

/// Reads "stddev_source", "stddev_linearized", "stddev_empirical"; false when the document has none of
/// them (a file from before the empirical σ: its "stddev" is the linearized one). Throws DataError
/// "SOURCE: stddev_source.K: …" for a malformed entry.
bool stddev_sets_from_json(const nlohmann::json& document, const std::string& source, StddevSets& sets);

/// One warning as {"kind", "subjects", "parameters", "message"}.
nlohmann::json warning_to_json(const Warning& warning);

/// The "warnings" array of a model.json document, typed; a plain string (older files) is kind "other"
/// with that message. Throws DataError "SOURCE: warnings[i]: …" for an entry of neither form, an unknown
/// kind or a parameter that is not a number. A document without "warnings" has none.
std::vector<Warning> warnings_from_json(const nlohmann::json& document, const std::string& source);

/// CSV with header experiment,time,measured,simulated,residual (experiment: 1-based index).
std::string fit_traces_to_csv(const std::vector<FitTrace>& traces);

/// model.json's "sampling" section read back (what identify_result_to_json writes from
/// IdentifyResult::sampling): false when the document has no such section (or it is null); a DataError
/// "SOURCE: sampling.KEY: …" for a key of the wrong type or a negative interval, or a histogram whose
/// edges are not counts + 1 non-decreasing numbers (a uniform log's one bin may have equal edges).
bool sampling_from_json(const nlohmann::json& document, const std::string& source, SamplingSummary& sampling);

/// model.json's "measurement" section: counts_per_unit, quantum, quantum_method, noise_stddev,
/// noise_method, refresh_period, velocity_lag (NaN → null).
nlohmann::json measurement_to_json(const MeasurementModel& measurement);

}  // namespace motortune::io
