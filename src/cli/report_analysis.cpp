#include "report_analysis.hpp"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "motortune/identify.hpp"
#include "motortune/io/model_sections.hpp"
#include "motortune/io/tune_json.hpp"
#include "motortune/tune.hpp"

namespace motortune::cli {
using nlohmann::json;

std::vector<FitTrace> report_fit_traces(const std::vector<Experiment>& experiments, const PlantModel& plant,
                                        const json& md, const std::string& source) {
  const io::ModelSections sections = io::model_sections_from_json(md, source);
  IdentifyOptions options;
  if (sections.identification) {
    options.output_kind = sections.identification->output_kind;
    options.friction = sections.identification->friction;
  }
  if (sections.fit && std::isfinite(sections.fit->figures.horizon) && sections.fit->figures.horizon > 0)
    options.horizon = sections.fit->figures.horizon;
  std::vector<FitTrace> traces;
  evaluate_fit(plant, experiments, options, &traces);
  return traces;
}

void add_report_analysis(report::ReportInputs& in) {
  const json& md = in.model.document;
  in.fit_traces = report_fit_traces(in.experiments, in.model.plant, md, in.model_source);
  in.validation_traces = in.validation.empty() ? std::vector<FitTrace>{} : report_fit_traces(in.validation, in.model.plant, md, in.model_source);
  in.robust_plants.clear();
  const json& gd = in.gains.document;
  if (!gd.contains("robust") || !gd["robust"].is_object()) return;
  const int count = gd["robust"].value("plants", 0);
  PlantUncertainty uncertainty;
  bool correlated = false;
  if (count > 0 && io::read_plant_uncertainty(md, in.model_source, uncertainty, correlated)) {
    const std::uint64_t seed = gd.contains("search") ? gd["search"].value("seed", std::uint64_t{1}) : 1;
    in.robust_plants = sample_plants(in.model.plant, uncertainty, count, seed);
  }
}

}  // namespace motortune::cli
