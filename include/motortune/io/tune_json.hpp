// motortune I/O — tuning files: spec.json in, gains.json with the tuning report out, and exports.
//
//   spec.json   {"format": "motortune.spec/1" (optional), and any of the TuneSpec fields under the
//                names of the command-line flags, '-' or '_' alike: the rows of the field table
//                (tune_fields.hpp: "step", "max_overshoot" [%], …, "velocity_limit", "output_ramp",
//                "max_tracking_error", "penalty_weight", "noise_realizations", …, each with its unit,
//                domain and what null means), and the structured keys "tf" [s] or "auto" (tuned),
//                "anti_windup" ("none" | "clamping" | "back-calculation"), "disturbance": [T, A] or
//                {"time", "amplitude"} or null, "uncertainty" {"K", "tau", "delay" [s], "lag" [s]} or
//                "K=20%,tau=20%,delay=1,lag=0.001" (delay in samples) or null}
//               Unknown keys, wrong types and out-of-domain values are DataErrors naming the file, the
//               key and the domain ("spec.json: max_overshoot: must be >= 0 (null = none)").
//   gains.json  gains_to_json(controller) plus "satisfied", "status", "cost", "objective",
//               "evaluations", "history", "metrics", "margins" {"gain_margin", "gain_margin_db",
//               "phase_margin", "crossover", "phase_crossover", "ms"}, "requirements"
//               [{"name", "unit", "limit", "achieved", "miss", "met"}], "baselines" [{"name", "kp",
//               "ki", "kd", "metrics", "satisfied", "cost", "note"}], "spec", "search" and, when
//               robust, "robust" {"plants", "fraction_satisfied", "correlated"}.
//               Non-finite numbers (a figure that does not exist, an infinite margin) are null.
//   model.json  uncertainty written by identify: "stddev": {"K": σ, …} (null = unavailable) and
//               "correlation": {"names": [...], "matrix": [[...]]}.
// The exports of the tuned controller (C header, ros2_control YAML, vendor targets) are in gain_export.hpp.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "motortune/design.hpp"
#include "motortune/tune_spec.hpp"

namespace motortune {
// The tuner's result types (tune.hpp), by reference only: this header, and the report that reads the
// spec through it, need not include the tuner.
struct PlantUncertainty;
struct TuneMetrics;
struct TuneOptions;
struct TuneResult;
struct TradeoffPoint;
}  // namespace motortune

namespace motortune::io {

inline constexpr const char* kSpecFormat = "motortune.spec/1";

/// Parses spec.json on top of `base` (so defaults, file and command-line flags layer in that order).
/// Throws DataError "SOURCE: key: …" for unknown keys, wrong types and values outside a key's own
/// domain; limits that depend on each other (horizon vs sample time) are checked by validate_spec
/// when the spec is used. (The I/O layer uses only the types of tune.hpp, none of its code.)
TuneSpec parse_tune_spec_json(std::string_view text, const std::string& source, const TuneSpec& base = {});
TuneSpec read_tune_spec_file(const std::string& path, const TuneSpec& base = {});

/// Reads "stddev" (and "correlation" if present) of a model document. Returns false when the document
/// has no "stddev". Parameters whose σ is null are left out; correlated is set to whether a
/// correlation matrix was found. Throws DataError "SOURCE: stddev.K: …" for malformed entries.
bool read_plant_uncertainty(const nlohmann::json& document, const std::string& source,
                            PlantUncertainty& uncertainty, bool& correlated);

nlohmann::json tune_metrics_to_json(const TuneMetrics& metrics);
nlohmann::json margins_to_json(const LoopMargins& margins);
/// The spec as written to gains.json (the field table's rows with json, then the structured keys); pass
/// the resolved spec (TuneResult::spec) so automatic fields appear with their values. NaN and ∞ are
/// null, which reads back as the row's null_means: an automatic (NaN) limit whose null means "none"
/// reads back as +∞, so only a resolved spec round-trips exactly.
nlohmann::json spec_to_json(const TuneSpec& spec);

/// gains.json's "tradeoff": one object per point {max_input_noise, satisfied, kp, ki, kd, Tf,
/// settling_time, overshoot, input_noise (predicted σ of u at standstill), hold_input_stddev, ms, chosen}.
nlohmann::json tradeoff_to_json(const std::vector<TradeoffPoint>& front);

/// The unmodelled-dynamics set from text: "none", or comma-separated K=20%,tau=20%,delay=1,lag=0.001
/// (K and tau as a fraction or a percentage, delay in controller samples of spec.sample_time as it is
/// at the call, lag in seconds); names not given keep their value. Throws InvalidArgument naming the item.
void apply_uncertainty_spec(const std::string& text, TuneSpec& spec);
/// How the search ended, from the stop reason of its last stage (TuneResult::optimizer_message lists
/// the stages' NLopt results in order): "converged" (ftol/xtol reached, success), "budget" (the
/// evaluation budget ran out, or the last stage was skipped for lack of it) or "other" (a failure,
/// roundoff, …). Written to gains.json as "search": {"termination", "converged"}.
std::string search_termination(const TuneResult& result);

/// A cascade as gains.json writes it: {"position_p", "velocity_p", "velocity_i", "velocity_d",
/// "output_ramp", "velocity_filter_tf", "velocity_limit", "output_limit" (null = none), "Ts", "integral"}.
nlohmann::json cascade_to_json(const CascadeGains& cascade);
/// gains.json's "structure" ("pid" | "cascade"), "loop" ("position" | "velocity"), "cascade" (structure
/// cascade or loop velocity: the controller as it runs), and with a reference profile "reference"
/// {kind, distance, velocity, acceleration[, jerk], duration, max_tracking_error} and "tracking"
/// {feedforward, convention, kS, kV, kA, kG, max_error_feedforward, max_error_feedback_only, time[],
/// error_feedforward[], error_feedback_only[]} (the tuned controller on the nominal model, noise-free).
void add_structure_json(const TuneResult& result, const TuneSpec& spec, nlohmann::json& doc);

/// The whole gains.json document of a tuning run.
nlohmann::json tune_result_to_json(const TuneResult& result, const TuneSpec& spec, const TuneOptions& options,
                                   bool correlated = false);

}  // namespace motortune::io
