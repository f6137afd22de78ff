// motortune — the vocabulary of identification: what goes in (experiments, from experiment.hpp, and
// options) and what comes out (the fitted model, its uncertainty, fit figures, typed warnings). Plain
// value types with no algorithm behind them, so that file formats and the report can use them without
// the Ceres layer (the algorithms: identify.hpp; the method: docs/identify.md).
//
// Units: the log's own after scaling — input [in] (default V), output [out] (default rad, or rad/s
// for velocity logs), time [s].
#pragma once

#include <cstddef>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "motortune/experiment.hpp"
#include "motortune/plant.hpp"

namespace motortune {

/// kAuto (identify only): none, Coulomb and stiction are fitted, each from the simpler one's solution,
/// and the one the log supports is reported (IdentifyResult::model_choice); never a result's friction.
enum class FrictionModel { kNone, kCoulomb, kStiction, kAsymmetric, kAuto };

/// "none" | "coulomb" | "stiction" | "asymmetric" | "auto". The parser returns false for an unknown name.
inline const char* to_string(FrictionModel model) {
  switch (model) {
    case FrictionModel::kNone: return "none";
    case FrictionModel::kCoulomb: return "coulomb";
    case FrictionModel::kStiction: return "stiction";
    case FrictionModel::kAsymmetric: return "asymmetric";
    case FrictionModel::kAuto: return "auto";
  }
  return "coulomb";
}
inline bool parse_friction_model(const std::string& name, FrictionModel& model) {
  for (FrictionModel m : {FrictionModel::kNone, FrictionModel::kCoulomb, FrictionModel::kStiction,
                          FrictionModel::kAsymmetric, FrictionModel::kAuto}) {
    if (name == to_string(m)) {
      model = m;
      return true;
    }
  }
  return false;
}

struct IdentifyOptions {
  FrictionModel friction = FrictionModel::kCoulomb;  ///< friction terms to fit (kAuto: chosen; the CLI's default)
  OutputKind output_kind = OutputKind::kPosition;    ///< what the output column measures
  bool fit_offset = true;            ///< fit the input offset (ignored for asymmetric friction)
  int max_delay_samples = 10;        ///< delay search range 0..max [median row intervals]; the search is a hill climb
  int delay_samples = -1;            ///< fixed delay [median row intervals]; −1 = search
  double horizon = 0.0;              ///< shooting segment length [s]; 0 = automatic (≈ 5 τ in 0.2..1 s, the fitted τ's: docs/identify.md)
  double huber_scale = 0.0;          ///< Huber loss scale [out]; 0 = plain least squares
  double window_start = -std::numeric_limits<double>::infinity();  ///< fit only t ≥ this [s]
  double window_end = std::numeric_limits<double>::infinity();     ///< fit only t ≤ this [s]
  int max_iterations = 100;          ///< Levenberg–Marquardt iterations per fit
  double epsilon = 0.0;              ///< friction regularization velocity [out/s]; 0 = automatic
  double u_max = std::numeric_limits<double>::infinity();  ///< copied into the result's plant [in]
};

enum class IdentifyStatus {
  kConverged,      ///< the optimizer met a convergence tolerance
  kNoConvergence,  ///< iteration limit reached; the result is the best point found
  kFailed,         ///< the final fit failed (numerical failure); parameters are the coarse fit's (a warning says so)
};
inline const char* to_string(IdentifyStatus status) {
  switch (status) {
    case IdentifyStatus::kConverged: return "converged";
    case IdentifyStatus::kNoConvergence: return "no_convergence";
    case IdentifyStatus::kFailed: return "failed";
  }
  return "failed";
}

/// Where a reported standard deviation comes from (model.json "stddev_source"): the linearized
/// (Gauss–Newton) covariance σ²(JᵀJ)⁻¹, which assumes white residuals and the right model, or the
/// empirical (cluster-robust sandwich over time blocks of the log), which sees coloured residuals and
/// model mismatch. The reported σ is the larger of the two (docs/identify.md, "Covariance").
enum class StddevSource { kLinearized, kEmpirical };
/// "linearized" | "empirical"; the parser returns false for an unknown name.
inline const char* to_string(StddevSource source) {
  return source == StddevSource::kEmpirical ? "empirical" : "linearized";
}
inline bool parse_stddev_source(const std::string& name, StddevSource& source) {
  if (name == "linearized") source = StddevSource::kLinearized;
  else if (name == "empirical") source = StddevSource::kEmpirical;
  else return false;
  return true;
}

/// What a warning is about. Programs (tests, the report) decide on the kind, people read the message.
enum class WarningKind {
  kOther,                  ///< none of the below (also: a plain-string warning read from an old file)
  kCovarianceUnavailable,  ///< no covariance at all (the Jacobian shows no parameter)
  kUnresolvedParameters,   ///< `subjects` cannot be told apart (rank-deficient Jacobian); their σ null
  kHalvesDisagree,         ///< the split-half refits differ (`subjects`; parameters "<name>_first/_second")
  kTauBeyondHorizon,       ///< τ longer than the shooting horizon (parameters "tau", "horizon")
  kHighCorrelation,        ///< |correlation| of the two `subjects` above the limit ("correlation", "limit")
  kParameterAtBound,       ///< the subject sits at its bound ("value", "bound")
  kNoReversal,             ///< the motor never reverses: Coulomb friction and offset act alike
  kNoConvergence,          ///< the optimizer did not converge (status no_convergence or failed)
  kStaticUndetermined,     ///< static friction fits as well over a range ("from", "to"; σ widened)
  kFinalFitFailed,         ///< the exact final fit failed: the values are the coarse smooth fit's
  kDelayAtBound,           ///< the fitted delay sits at the search bound ("delay_samples", "bound")
  kStaticAboveDrive,       ///< static friction above the largest drive the motor moved under ("static", "drive")
  kSubsetFitsBetter,       ///< stiction fitted worse than Coulomb: the Coulomb fit is reported ("rmse_…")
  kHeldSamples,            ///< the output repeats stale values: fitted on the fresh samples ("refresh_period", …)
  kImplausibleUnits,       ///< a fitted constant is absurd in the stated units ("value"; a scale to try)
};

/// "other" | "covariance_unavailable" | "unresolved_parameters" | "halves_disagree" |
/// "tau_beyond_horizon" | "high_correlation" | "parameter_at_bound" | "no_reversal" | "no_convergence"
/// | "static_undetermined" | "final_fit_failed" | "delay_at_bound" | "static_above_drive" |
/// "subset_fits_better" | "held_samples" | "implausible_units" (model.json's spelling); the parser
/// returns false for an unknown name.
inline const char* to_string(WarningKind kind) {
  switch (kind) {
    case WarningKind::kOther: return "other";
    case WarningKind::kCovarianceUnavailable: return "covariance_unavailable";
    case WarningKind::kUnresolvedParameters: return "unresolved_parameters";
    case WarningKind::kHalvesDisagree: return "halves_disagree";
    case WarningKind::kTauBeyondHorizon: return "tau_beyond_horizon";
    case WarningKind::kHighCorrelation: return "high_correlation";
    case WarningKind::kParameterAtBound: return "parameter_at_bound";
    case WarningKind::kNoReversal: return "no_reversal";
    case WarningKind::kNoConvergence: return "no_convergence";
    case WarningKind::kStaticUndetermined: return "static_undetermined";
    case WarningKind::kFinalFitFailed: return "final_fit_failed";
    case WarningKind::kDelayAtBound: return "delay_at_bound";
    case WarningKind::kStaticAboveDrive: return "static_above_drive";
    case WarningKind::kSubsetFitsBetter: return "subset_fits_better";
    case WarningKind::kHeldSamples: return "held_samples";
    case WarningKind::kImplausibleUnits: return "implausible_units";
  }
  return "other";
}
inline bool parse_warning_kind(const std::string& name, WarningKind& kind) {
  for (int i = 0; i <= static_cast<int>(WarningKind::kImplausibleUnits); ++i) {
    if (name == to_string(static_cast<WarningKind>(i))) {
      kind = static_cast<WarningKind>(i);
      return true;
    }
  }
  return false;
}

/// Advice about a result: its kind, the fitted parameters it concerns (model.json names: "K", "tau",
/// "coulomb", …), the figures behind it (named per kind, in the parameters' units) and a sentence.
struct Warning {
  WarningKind kind = WarningKind::kOther;
  std::vector<std::string> subjects;          ///< parameters concerned (may be empty)
  std::map<std::string, double> parameters;   ///< figures behind the warning, by name
  std::string message;                        ///< for people: what it means and what to do
  bool concerns(const std::string& name) const {
    for (const std::string& s : subjects)
      if (s == name) return true;
    return false;
  }
};

/// Fit figures of one set of experiments.
struct FitFigures {
  double rmse = 0.0;               ///< sqrt(mean (y − ŷ)²) [out]
  double nrmse_fit_percent = 0.0;  ///< 100 (1 − ‖y − ŷ‖/‖y − ȳ‖) [%]
  std::size_t samples = 0;         ///< samples compared
  std::size_t segments = 0;        ///< shooting segments
  double horizon = 0.0;            ///< shooting segment length [s]
};

/// How a model is validated on a held-out log (identify.hpp validate_model).
struct ValidationOptions {
  double horizon = 1.0;  ///< open-loop prediction horizon after the state window [s]; 0 = each stretch to its end
  int lags = 20;         ///< autocorrelation lags of the whiteness test [samples]
};

/// A model on a held-out log with nothing refitted but the initial state of each segment, from its
/// leading window only (validate_model), beside the fit figures with the states fitted per segment.
struct ValidationFigures {
  double prediction_rmse = 0.0;             ///< sqrt(mean (y − ŷ)²) over the predicted samples [out]
  double prediction_nrmse_percent = 0.0;    ///< 100 (1 − ‖y − ŷ‖/‖y − ȳ‖) over them [%]
  std::size_t prediction_samples = 0;       ///< samples predicted (after the state windows)
  std::size_t prediction_segments = 0;      ///< segments predicted
  double horizon = 0.0;                     ///< prediction horizon [s] (0: each stretch to its end)
  double state_window = 0.0;                ///< leading window each segment's state is estimated on [s]
  FitFigures fit;                           ///< states fitted per shooting segment (the fit's horizon)
  // Whiteness of the fit residuals (whiteness.hpp), pairs within a segment only.
  int lags = 0;                             ///< L
  double outside_fraction = 0.0;            ///< fraction of r_1 … r_L outside ±1.96/√N [-]
  double ljung_box_q = 0.0;                 ///< Ljung–Box Q
  double p_value = 1.0;                     ///< P(χ²_L > Q)
  bool white = true;                        ///< p ≥ 0.05
  /// "residuals white" | "residuals coloured: the model misses dynamics"
  std::string verdict;
};

/// How the log was sampled, as the fit saw it (model.json "sampling"): the row intervals of all
/// experiments inside the fit window.
struct SamplingSummary {
  std::size_t rows = 0;             ///< rows inside the fit window
  std::size_t fitted_samples = 0;   ///< samples fitted (fewer than rows when the output is held)
  double median_interval = 0.0;     ///< median row interval [s]
  double min_interval = 0.0;        ///< shortest row interval [s]
  double max_interval = 0.0;        ///< longest row interval [s]
  /// Histogram of the row intervals: bin i holds intervals in [edges[i], edges[i+1]) (the last bin
  /// includes its upper edge); edges [s], log-spaced from min to max (one bin when uniform).
  std::vector<double> histogram_edges;
  std::vector<std::size_t> histogram_counts;
  double gap_threshold = 0.0;       ///< an interval longer than this split a segment [s]
  std::size_t gaps = 0;             ///< intervals that did
  double refresh_period = std::numeric_limits<double>::quiet_NaN();  ///< held output [s]; NaN = fresh
};

/// Measured and simulated output of one experiment (for --fit-data).
struct FitTrace {
  std::string source;
  std::vector<double> time;       ///< [s]
  std::vector<double> measured;   ///< y [out]
  std::vector<double> simulated;  ///< ŷ, exact model, restarted at each segment [out]
};

/// One friction model fitted by --friction auto (identify.hpp).
struct ModelCandidate {
  FrictionModel friction = FrictionModel::kNone;
  double rmse = 0.0;               ///< exact-model RMSE on the fitted data [out]
  std::size_t samples = 0;         ///< residuals n
  int parameters = 0;              ///< fitted plant parameters k (the delay and the segment states, common to all, not counted)
  double bic = 0.0;                ///< n ln(SSE/n) + k ln n
  double prediction_rmse = std::numeric_limits<double>::quiet_NaN();  ///< on the --validate log [out]; NaN without
  bool from_subset = false;        ///< fitted worse than the simpler model: that model's fit stands in for it
  PlantModel plant;                ///< its fitted plant
};

/// How --friction auto chose (model.json "model_choice"); empty candidates for an explicit model.
struct ModelChoice {
  std::vector<ModelCandidate> candidates;  ///< none, coulomb, stiction
  FrictionModel chosen = FrictionModel::kCoulomb;
  std::string criterion;                   ///< "bic" | "validation"
  std::string reason;                      ///< for people: why this one
};

struct IdentifyResult {
  IdentifyStatus status = IdentifyStatus::kFailed;
  std::string termination;              ///< optimizer's message (Ceres termination)
  int iterations = 0;                   ///< optimizer iterations, all delay candidates together
  PlantModel plant;                     ///< the fitted model (counts_per_unit 0, u_max from options)
  FrictionModel friction = FrictionModel::kCoulomb;
  OutputKind output_kind = OutputKind::kPosition;
  double coulomb_positive = 0.0;        ///< asymmetric only: Vc+ [in]
  double coulomb_negative = 0.0;        ///< asymmetric only: Vc− [in]
  int delay_samples = 0;                ///< fitted delay in steps of delay_step (plant.delay [s] is the delay)
  double delay_step = 0.0;              ///< the delay search's step: the median row interval [s]
  double sample_time = 0.0;             ///< median sampling interval [s]
  SamplingSummary sampling;             ///< the intervals as logged
  double window_start = -std::numeric_limits<double>::infinity();  ///< the fit window as given [s] (IdentifyOptions)
  double window_end = std::numeric_limits<double>::infinity();     ///< the fit window as given [s] (IdentifyOptions)
  /// Plant parameters the options fixed instead of fitting, model.json names: "u_max" (a finite u_max),
  /// "delay" (delay_samples ≥ 0), "offset" (fit_offset false and a friction model with an offset).
  std::vector<std::string> given;
  double epsilon = 0.0;                 ///< friction regularization used [out/s]
  /// Fitted parameters in order, names as in model.json: "K", "tau", "coulomb", "static", "offset",
  /// or "coulomb_positive", "coulomb_negative".
  std::vector<std::string> names;
  std::vector<double> values;                    ///< parameter values, same order
  /// Standard deviations (NaN: not available): per parameter the larger of stddev_linearized and
  /// stddev_empirical (stddev_source says which), widened where the split halves disagree (K, τ:
  /// source empirical) or the static friction is undetermined.
  std::vector<double> stddev;
  std::vector<StddevSource> stddev_source;       ///< per parameter, same order
  std::vector<double> stddev_linearized;         ///< sqrt(diag σ²(JᵀJ)⁻¹) (NaN: not available)
  std::vector<double> stddev_empirical;          ///< the block sandwich's (NaN: too few segments, unresolved)
  std::size_t stddev_groups = 0;                 ///< time blocks of the sandwich (0: none)
  /// Correlation matrix (NaN when unavailable) of the smallest covariance bounding the linearized and
  /// the empirical one (the linearized one's when there is no empirical one).
  std::vector<std::vector<double>> correlation;
  std::vector<std::vector<double>> correlation_linearized;  ///< of σ²(JᵀJ)⁻¹ (the correlation warning's)
  double residual_stddev = 0.0;         ///< σ of the final fit's residuals [out]
  FitFigures fit;                       ///< exact-model figures on the fitted data
  std::vector<Warning> warnings;        ///< advice for the user (identifiability, bounds, excitation)
  std::vector<FitTrace> traces;         ///< per experiment
  ModelChoice model_choice;             ///< --friction auto: the candidates and why `friction` won

  /// Whether a warning of this kind (about `subject`, when given) was raised.
  bool has_warning(WarningKind kind, const std::string& subject = "") const {
    for (const Warning& w : warnings)
      if (w.kind == kind && (subject.empty() || w.concerns(subject))) return true;
    return false;
  }
};

}  // namespace motortune
