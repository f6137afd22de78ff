// motortune I/O — gains.json's sections beyond the controller, typed (what the report reads), symmetric
// to tune_json.hpp's writers (tune_result_to_json, tune_metrics_to_json, margins_to_json,
// tradeoff_to_json, add_structure_json). The spec itself is read by parse_tune_spec_json.
//
// Contract of gains_sections_from_json(document, source), as model_sections.hpp's: an absent (or null)
// section is an absent field (a `design` output, a file from before the section); a present one must
// have its writer's shape, and a missing identifying key (a requirement's "name", "limit", "achieved",
// "met"; a baseline's "name", "kp", "ki", "kd"; a tracking curve) or a key of the wrong type is a
// DataError naming the file and the key ("gains.json: requirements[2].achieved: missing",
// "gains.json: metrics.overshoot: must be a number"). Figures (metrics, margins, …) are optional but
// type-checked: absent or null read as NaN, as the page shows a figure that does not exist.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "motortune/tune_spec.hpp"

namespace motortune::io {

/// metrics.standstill (tune_metrics_to_json with the noise figures).
struct StandstillFigures {
  double input_noise_predicted = 0.0;  ///< predicted σ of u, linear sampled loop [in]
  double input_stddev = 0.0;           ///< simulated σ of u over the hold [in]
  double input_total_variation = 0.0;  ///< Σ|Δu| per second over the hold [in/s]
  double rail_fraction = 0.0;          ///< fraction of hold samples at ±u_max [-]
};

/// A "metrics" object: the step figures of one controller on one plant (NaN: absent or null).
struct StepFigures {
  double overshoot = 0.0;           ///< [%]
  double rise_time = 0.0;           ///< [s]
  double settling_time = 0.0;       ///< [s]
  double steady_state_error = 0.0;  ///< [out]
  double iae = 0.0;                 ///< [out·s]
  double max_abs_input = 0.0;       ///< [in]
  bool hunting = false;             ///< friction hunting in the hold (absent: false)
  std::optional<StandstillFigures> standstill;
  bool disturbance_run = false;     ///< "disturbance" present (not null)
  double disturbance_peak = 0.0;    ///< disturbance.peak [out]
  double disturbance_recovery_time = 0.0;  ///< disturbance.recovery_time [s]
};

/// "margins" (margins_to_json); NaN for null (a margin that does not exist).
struct MarginsSection {
  double gain_margin = 0.0, phase_margin = 0.0, crossover = 0.0, phase_crossover = 0.0, ms = 0.0;
};

/// One of "requirements".
struct RequirementEntry {
  std::string name;
  std::string unit;       ///< "out", "in", "s", "%", "-", … (absent: "")
  double limit = 0.0;     ///< NaN: none
  double achieved = 0.0;
  double miss = 0.0;      ///< NaN when absent or null
  bool met = false;
};

/// One of "baselines".
struct BaselineEntry {
  std::string name;
  double kp = 0.0, ki = 0.0, kd = 0.0;  ///< NaN: not applicable (null)
  std::optional<StepFigures> metrics;   ///< null when the baseline does not apply
  bool satisfied = false;
};

/// One of "uncertainty_set".
struct SetMemberEntry {
  std::string name;
  double K = 0.0, tau = 0.0, delay = 0.0, actuator_lag = 0.0;
  std::optional<StepFigures> metrics;
  bool satisfied = false;
  std::vector<std::string> missed;
};

/// One of "tradeoff" (tradeoff_to_json).
struct TradeoffEntry {
  double max_input_noise = 0.0, input_noise = 0.0, settling_time = 0.0, overshoot = 0.0;
  double kp = 0.0, ki = 0.0, kd = 0.0, Tf = 0.0, ms = 0.0;
  bool has_hold_input_stddev = false;
  double hold_input_stddev = 0.0;
  bool satisfied = false, chosen = false;
};

/// "reference" (a profile move) and "tracking" (add_structure_json).
struct ReferenceSection {
  std::string kind;  ///< absent: ""
  double distance = 0.0, velocity = 0.0, acceleration = 0.0, duration = 0.0, max_tracking_error = 0.0;
};
struct TrackingSection {
  bool feedforward = true;  ///< the gains were tuned with the feedforward (absent: true)
  std::string convention;
  double kS = 0.0, kV = 0.0, kA = 0.0, kG = 0.0;
  double max_error_feedforward = 0.0, max_error_feedback_only = 0.0;  ///< [out]
  std::vector<double> time, error_feedforward, error_feedback_only;   ///< [s], [out], [out]
};

/// What the report reads of "spec" beyond the TuneSpec itself: whether a key is written at all.
struct SpecExtras {
  bool max_input_noise_written = false;  ///< the key is there (null: no limit)
  double max_input_noise = 0.0;          ///< NaN: null or absent [in]
  double max_rail_fraction = 0.0;        ///< NaN: absent [-]
  double noise_stddev = 0.0;             ///< NaN: absent [out]
  bool noise_realizations_written = false;
  double noise_realizations = 0.0;
  bool uncertainty_written = false;      ///< "uncertainty" {"K", "tau", "delay", "lag"}
  double uncertainty_K = 0.0, uncertainty_tau = 0.0, uncertainty_delay = 0.0, uncertainty_lag = 0.0;
};

struct GainsSections {
  std::optional<bool> satisfied;
  std::vector<std::string> notes;
  std::optional<StepFigures> metrics;
  std::optional<MarginsSection> margins;
  std::vector<RequirementEntry> requirements;
  std::vector<BaselineEntry> baselines;
  std::vector<SetMemberEntry> uncertainty_set;
  std::vector<TradeoffEntry> tradeoff;
  std::optional<SpecExtras> spec;  ///< "spec" present (an object)
  /// "spec" as parse_tune_spec_json reads it (errors name "SOURCE (spec)"), unresolved.
  std::optional<TuneSpec> tune_spec;
  std::optional<ReferenceSection> reference;
  std::optional<TrackingSection> tracking;
  bool robust = false;                 ///< "robust" present
  int robust_plants = 0;               ///< robust.plants
  double robust_fraction_satisfied = 0.0;
  bool search = false;                 ///< "search" present
  std::string search_algorithm = "?", search_local_algorithm = "?";
  double search_seed = 0.0;            ///< NaN when absent
  std::vector<double> history;         ///< cost per evaluation (NaN: null)
  double evaluations = 0.0, cost = 0.0;  ///< NaN when absent
};

/// Reads the sections of a parsed gains.json document (see the contract above).
GainsSections gains_sections_from_json(const nlohmann::json& document, const std::string& source);

}  // namespace motortune::io
