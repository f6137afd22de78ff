#include "report_analysis.hpp"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "motortune/identify.hpp"
#include "motortune/io/tune_json.hpp"
#include "motortune/tune.hpp"

namespace motortune::cli {
namespace {

using nlohmann::json;

}  // namespace

std::vector<FitTrace> report_fit_traces(const std::vector<Experiment>& experiments, const PlantModel& plant,
                                        const json& md) {
  IdentifyOptions options;
  const json& id = md.contains("identification") ? md["identification"] : json::object();
  if (id.contains("output_kind") && id["output_kind"].is_string())
    parse_output_kind(id["output_kind"].get<std::string>(), options.output_kind);
  if (id.contains("friction") && id["friction"].is_string())
    parse_friction_model(id["friction"].get<std::string>(), options.friction);
  const json& fit = md.contains("fit") ? md["fit"] : json();
  const double horizon = fit.is_object() && fit.contains("horizon") && fit["horizon"].is_number()
                             ? fit["horizon"].get<double>()
                             : std::nan("");
  if (std::isfinite(horizon) && horizon > 0) options.horizon = horizon;
  std::vector<FitTrace> traces;
  evaluate_fit(plant, experiments, options, &traces);
  return traces;
}

void add_report_analysis(report::ReportInputs& in) {
  const json& md = in.model.document;
  in.fit_traces = report_fit_traces(in.experiments, in.model.plant, md);
  in.validation_traces = in.validation.empty() ? std::vector<FitTrace>{} : report_fit_traces(in.validation, in.model.plant, md);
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
