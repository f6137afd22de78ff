// Fuzz target: spec.json (io::parse_tune_spec_json, tune --spec), then what tune does with it first:
// validate_spec and resolve_spec; a resolved spec written by spec_to_json reads back unchanged.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "motortune/error.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/io/tune_json.hpp"
#include "motortune/plant.hpp"
#include "motortune/tune.hpp"

namespace {

// Equal, NaN equal to NaN (automatic fields).
bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

bool same_spec(const motortune::TuneSpec& a, const motortune::TuneSpec& b) {
  return same(a.step, b.step) && same(a.max_overshoot, b.max_overshoot) && same(a.max_rise_time, b.max_rise_time) &&
         same(a.max_settling_time, b.max_settling_time) &&
         same(a.max_steady_state_error, b.max_steady_state_error) && same(a.settling_band, b.settling_band) &&
         same(a.horizon, b.horizon) && same(a.sample_time, b.sample_time) && same(a.u_max, b.u_max) &&
         same(a.Tf, b.Tf) && a.tune_filter == b.tune_filter && a.anti_windup == b.anti_windup &&
         same(a.disturbance_time, b.disturbance_time) && same(a.disturbance_amplitude, b.disturbance_amplitude) &&
         same(a.max_disturbance_peak, b.max_disturbance_peak) && same(a.max_recovery_time, b.max_recovery_time) &&
         same(a.min_phase_margin, b.min_phase_margin) && same(a.max_sensitivity, b.max_sensitivity) &&
         same(a.hunting_threshold, b.hunting_threshold) && same(a.weight_iae, b.weight_iae) &&
         same(a.weight_itae, b.weight_itae) && same(a.weight_effort, b.weight_effort) &&
         same(a.penalty_weight, b.penalty_weight);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(bytes), size);
  motortune::TuneSpec spec;
  try {
    spec = motortune::io::parse_tune_spec_json(text, "fuzz.spec.json");
    motortune::validate_spec(spec);
  } catch (const motortune::Error&) {
    return 0;  // DataError from the reader, InvalidArgument from validate_spec
  }
  const motortune::PlantModel lab_plant;  // the defaults are the lab report's plant
  motortune::TuneSpec resolved;
  try {
    resolved = motortune::resolve_spec(spec, lab_plant);
  } catch (const motortune::InvalidArgument&) {
    return 0;
  }
  const std::string written = motortune::io::dump_json(motortune::io::spec_to_json(resolved));
  const motortune::TuneSpec again = motortune::io::parse_tune_spec_json(written, "round-trip.spec.json");
  FUZZ_CHECK(same_spec(resolved, again));
  return 0;
}
