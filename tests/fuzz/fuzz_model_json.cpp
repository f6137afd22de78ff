// Fuzz target: model.json (io::parse_model_json, with its fit_window and given keys; the sampling
// section by io::sampling_from_json) and its uncertainty (io::read_plant_uncertainty,
// used by tune --robust, and the per-source σ sets, io::stddev_sets_from_json), with the plants drawn
// from it (sample_plants).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "motortune/error.hpp"
#include "motortune/io/identify_json.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/io/tune_json.hpp"
#include "motortune/plant.hpp"
#include "motortune/tune.hpp"

namespace {

constexpr int kSampledPlants = 3;  // enough to run the Cholesky factor and the draw loop

bool same_plant(const motortune::PlantModel& a, const motortune::PlantModel& b) {
  return a.K == b.K && a.tau == b.tau && a.coulomb == b.coulomb && a.static_friction == b.static_friction &&
         a.offset == b.offset && a.delay == b.delay && a.u_max == b.u_max && a.counts_per_unit == b.counts_per_unit;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(bytes), size);
  motortune::io::ModelDocument model;
  try {
    model = motortune::io::parse_model_json(text, "fuzz.model.json");
  } catch (const motortune::DataError&) {
    return 0;
  }
  FUZZ_CHECK(std::string(motortune::plant_model_problem(model.plant)).empty());

  // Written back (model_to_json, dump_json) and read again: the same plant and units.
  const std::string written = motortune::io::dump_json(motortune::io::model_to_json(model.plant, model.units));
  const motortune::io::ModelDocument again = motortune::io::parse_model_json(written, "round-trip.model.json");
  FUZZ_CHECK(same_plant(model.plant, again.plant));
  FUZZ_CHECK(model.units.input == again.units.input && model.units.output == again.units.output &&
             model.units.time == again.units.time);
  // The whole document survives a dump (later stages rewrite documents they read).
  (void)motortune::io::parse_json_text(motortune::io::dump_json(model.document), "dump.json");

  // The fit window and the given keys (issue 15) as read: an ordered window, known keys only.
  FUZZ_CHECK(!(model.fit_window_start >= model.fit_window_end));
  // The sampling section read back (the report's): absent, read, or a DataError; what is read has
  // non-negative intervals and one more histogram edge than counts (or no counts).
  try {
    motortune::SamplingSummary sampling;
    if (motortune::io::sampling_from_json(model.document, "fuzz.model.json", sampling)) {
      FUZZ_CHECK(sampling.median_interval >= 0.0 && sampling.min_interval >= 0.0 && sampling.max_interval >= 0.0);
      FUZZ_CHECK(sampling.histogram_counts.empty() || sampling.histogram_edges.size() == sampling.histogram_counts.size() + 1);
    }
  } catch (const motortune::DataError&) {
  }

  // The per-source σ (identify's stddev_source, stddev_linearized, stddev_empirical): absent, read, or a
  // DataError; what is read is a σ ≥ 0 or NaN (null).
  try {
    motortune::io::StddevSets sets;
    (void)motortune::io::stddev_sets_from_json(model.document, "fuzz.model.json", sets);
    for (const auto* m : {&sets.linearized, &sets.empirical})
      for (const auto& [name, sigma] : *m) FUZZ_CHECK(!(sigma < 0.0));
  } catch (const motortune::DataError&) {
  }

  motortune::PlantUncertainty uncertainty;
  bool correlated = false;
  try {
    if (!motortune::io::read_plant_uncertainty(model.document, "fuzz.model.json", uncertainty, correlated))
      return 0;
  } catch (const motortune::DataError&) {
    return 0;
  }
  FUZZ_CHECK(uncertainty.names.size() == uncertainty.stddev.size());
  FUZZ_CHECK(uncertainty.correlation.empty() ||
             uncertainty.correlation.size() == uncertainty.names.size() * uncertainty.names.size());
  try {
    const auto plants = motortune::sample_plants(model.plant, uncertainty, kSampledPlants, 1);
    FUZZ_CHECK(plants.size() == static_cast<std::size_t>(kSampledPlants));
    // Drawn plants are projected onto the physical domain: each is a valid model to tune on.
    for (const motortune::PlantModel& p : plants) FUZZ_CHECK(std::string(motortune::plant_model_problem(p)).empty());
  } catch (const motortune::InvalidArgument&) {
  }
  return 0;
}
