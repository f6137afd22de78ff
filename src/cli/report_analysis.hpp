// motortune CLI — what the report shows but does not compute (report.hpp ReportInputs: it links neither
// the identification nor the tuner): the fit traces and the robust tuning's sampled plants, computed
// here from the documents and the logs, for `report` and `autotune` alike.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "motortune/report/report.hpp"

namespace motortune::cli {

/// The model of `model_document` on `experiments`: identify.hpp evaluate_fit with the document's
/// identification.friction, identification.output_kind and fit.horizon (the report's fit plots).
/// Throws DataError "SOURCE: key: …" for a malformed section (io/model_sections.hpp).
std::vector<FitTrace> report_fit_traces(const std::vector<Experiment>& experiments, const PlantModel& plant,
                                        const nlohmann::json& model_document, const std::string& source);

/// Fills in.fit_traces and in.validation_traces (identify.hpp evaluate_fit on in.experiments and
/// in.validation with model.json's identification.friction, identification.output_kind and fit.horizon)
/// and, with gains.json "robust" {"plants": N > 0} and model.json "stddev", in.robust_plants (tune.hpp
/// sample_plants with gains.json search.seed, 1 when absent): the plants the robust tuning drew.
/// Throws DataError for a malformed stddev/correlation (io::read_plant_uncertainty).
void add_report_analysis(report::ReportInputs& in);

}  // namespace motortune::cli
