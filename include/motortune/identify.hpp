// motortune — identification of the DC-motor plant (plant.hpp) from logged runs.
//
// Problem. Given experiments e = 1..E, each sampled at instants t_0 < t_1 < … < t_{N−1} with the
// recorded input u_k (held constant over [t_k, t_{k+1}), zero-order hold, real intervals
// h_k = t_{k+1} − t_k) and the measured output y_k (position θ, or velocity ω for velocity-only
// logs), find p = (K, τ, friction, offset) and the input delay d (whole samples) minimizing the
// output error
//
//     J(p, s) = ½ Σ_segments Σ_k ρ( (ŷ_k(p, s_j) − y_k)² )
//
// ŷ is the plant simulated under the recorded input u_{k−d} (u_0 before the first sample).
// ρ is the identity, or Huber's loss with a user scale.
//
// Multiple shooting. Each experiment is cut into segments of `horizon` seconds (also at gaps in the
// sampling longer than kGapFactor median intervals); segment j starts from its own free initial state
// s_j = (θ0, ω0) (velocity logs: ω0), fitted with the plant parameters. A segment's simulation is tied
// to the data over its own horizon only, so a small error in K cannot make a long integrating or
// closed-loop run drift away, whatever controller produced the input. (In closed loop the input
// depends on past measurement noise only; with white output noise the output-error estimate stays
// consistent.) The segment states are nuisance parameters that Ceres eliminates (Schur complement).
//
// Two stages. The coarse stage and the delay search fit the smooth model (smooth_advance,
// regularization 3ε, ε = 5e-4 × the log's velocity scale, the 90th percentile of |ω|; intervals where
// the velocity may reverse are integrated in 8 sub-steps so the switch of the friction is resolved,
// the count decided at the start of each fit): a smoothed cost that converges from a rough guess. The
// final fit, the covariance and the split-half check use the exact integrator (ExactIntegrator, the
// simulator's own algorithm with Jets): no model error, where the smooth model's creep at rest biased
// closed-loop logs (τ −2.4 σ over 100 seeds of a PD loop). Only the stiction model stays smooth to the
// end (Vs − Vc has no derivative in the exact model). The reported fit figures re-simulate every
// segment with KarnoppMotor from the fitted segment states. A segment that starts stuck (at rest, with
// a drive its static friction holds) has an initial velocity the output hardly shows: in the smooth
// stages a prior holds it at the data's estimate; the exact fit starts it at exactly 0 (where it stays)
// when that explains the segment at least as well.
// Initial guess, with nothing from the user: ω = K ū − τ ω' − K Vc sign ω − K·offset by linear least
// squares on differences filtered over several spans, each candidate judged by its simulated cost.
// Delay: hill climb over whole samples from the guess's best candidate, within 0..max_delay_samples
// (on a log longer than ~6,000 samples on a subset of the segments stratified by mean velocity),
// then the shortest delay whose cost is within 2 % of the lowest (in closed loop the delay trades off
// against K and τ along a nearly flat valley; a real delay gains far more per sample).
//
// Friction models (--friction):
//   none        f = 0                       parameters K, τ, offset
//   coulomb     f = Vc sign ω               K, τ, Vc, offset            (default)
//   stiction    Karnopp Vc + static Vs ≥ Vc K, τ, Vc, Vs, offset
//               (Vs through the smooth model's Stribeck bump, ωs = 10 ε: an approximation of the
//               Karnopp break-away. Vs acts only at break-away, and a log whose drive jumps past it
//               (steps, a loop's set-point changes) does not show it: the exact model is probed over
//               Vs at the fit, and where it fits as well over a range, the stddev is widened to a
//               quarter of it and a warning gives it. A simulated closed-loop PD log: Vs 0.94 for a
//               true 0.6, range 0.46 to beyond 1.48, K, τ, Vc within 1 %. A log of slow ramps from
//               rest shows the break-away: Vs 0.55, but the smooth model then puts K 4 % high.)
//   asymmetric  f = Vc+ (ω > 0), −Vc− (ω < 0)  K, τ, Vc+, Vc−
//               Direction-dependent Coulomb friction with an offset is the same model as symmetric
//               Coulomb Vc = (Vc+ + Vc−)/2 with offset (Vc+ − Vc−)/2 (both shift the drive by a
//               constant while moving and shift both break-away thresholds alike), so asymmetric
//               fits Vc+ and Vc− without a separate offset and reports the equivalent PlantModel.
//
// Uncertainty. stddev = sqrt(diag(σ² (JᵀJ)⁻¹)) marginalized over the segment states: each segment's
// rows of the column-scaled Jacobian reduced by a QR that eliminates its state, the plant's rows of
// all segments stacked, then an SVD. σ² = Σ r² / (m − n) the residual variance; correlation from the
// same matrix. Rank deficient (singular values below 1e-10 of the largest): the parameters with a
// component along the null space are not determined by the log (e.g. Coulomb and offset of a motor
// that never reverses: only their sum is) — their stddev and correlations are NaN and a warning names
// them; the others keep theirs (pseudo-inverse, exact for them). Split-half check: the first and
// second half of the segments (each with ≥ 20 % of the motion) are refitted, first by one
// Gauss–Newton step each from the same Jacobian, and where that shows a disagreement by the optimizer;
// K, τ, friction or offset that differ by > 5 combined σ and > 10 % give a warning (the model does not
// explain the whole log: an unlogged load, a changing plant), and the stddev of K and τ is widened to
// reach both halves' values. A fitted τ longer than the shooting horizon is warned about (only K/τ is
// seen).
//
// Fit figures: rmse = sqrt(mean r²), nrmse_fit_percent = 100 (1 − ‖y − ŷ‖ / ‖y − ȳ‖) with ȳ the mean of
// each experiment, over all fitted samples; ŷ from the exact model on the same shooting segments.
//
// Units: the log's own (after scaling), by default V, rad (or rad/s), s.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "motortune/plant.hpp"

namespace motortune {

enum class FrictionModel { kNone, kCoulomb, kStiction, kAsymmetric };
enum class OutputKind { kPosition, kVelocity };

/// "none" | "coulomb" | "stiction" | "asymmetric"; "position" | "velocity". Parsers return false for
/// an unknown name. (Inline: file formats use them without linking the Ceres layer.)
inline const char* to_string(FrictionModel model) {
  switch (model) {
    case FrictionModel::kNone: return "none";
    case FrictionModel::kCoulomb: return "coulomb";
    case FrictionModel::kStiction: return "stiction";
    case FrictionModel::kAsymmetric: return "asymmetric";
  }
  return "coulomb";
}
inline const char* to_string(OutputKind kind) { return kind == OutputKind::kVelocity ? "velocity" : "position"; }
inline bool parse_friction_model(const std::string& name, FrictionModel& model) {
  for (FrictionModel m : {FrictionModel::kNone, FrictionModel::kCoulomb, FrictionModel::kStiction,
                          FrictionModel::kAsymmetric}) {
    if (name == to_string(m)) {
      model = m;
      return true;
    }
  }
  return false;
}
inline bool parse_output_kind(const std::string& name, OutputKind& kind) {
  if (name == "position") kind = OutputKind::kPosition;
  else if (name == "velocity") kind = OutputKind::kVelocity;
  else return false;
  return true;
}

/// One experiment: a contiguous run with its own initial state.
struct Experiment {
  std::string source;               ///< name used in messages, e.g. "run.csv" or "run.csv [test=fast]"
  std::vector<double> time;         ///< t_k, strictly increasing [s]
  std::vector<double> input;        ///< u_k, held until t_{k+1} [in]
  std::vector<double> output;       ///< y_k: θ [out] or ω [out/s] per OutputKind
  std::vector<std::size_t> line;    ///< 1-based file line of each sample (empty: messages use the index)
  std::size_t time_column = 0;      ///< 1-based column of t in the file (0: generated / unknown)
  std::size_t input_column = 0;     ///< 1-based column of u (0: unknown)
  std::size_t output_column = 0;    ///< 1-based column of y (0: unknown)
};

struct IdentifyOptions {
  FrictionModel friction = FrictionModel::kCoulomb;  ///< friction terms to fit
  OutputKind output_kind = OutputKind::kPosition;    ///< what the output column measures
  bool fit_offset = true;            ///< fit the input offset (ignored for asymmetric friction)
  int max_delay_samples = 10;        ///< delay search range 0..max [samples]; the search is a hill climb
  int delay_samples = -1;            ///< fixed delay [samples]; −1 = search
  double horizon = 0.0;              ///< shooting segment length [s]; 0 = automatic (≈ 5 τ, 0.2..1 s)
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
  kFailed,         ///< the optimizer failed (numerical failure); parameters are the initial guess
};
inline const char* to_string(IdentifyStatus status) {
  switch (status) {
    case IdentifyStatus::kConverged: return "converged";
    case IdentifyStatus::kNoConvergence: return "no_convergence";
    case IdentifyStatus::kFailed: return "failed";
  }
  return "failed";
}

/// Fit figures of one set of experiments.
struct FitFigures {
  double rmse = 0.0;               ///< sqrt(mean (y − ŷ)²) [out]
  double nrmse_fit_percent = 0.0;  ///< 100 (1 − ‖y − ŷ‖/‖y − ȳ‖) [%]
  std::size_t samples = 0;         ///< samples compared
  std::size_t segments = 0;        ///< shooting segments
  double horizon = 0.0;            ///< shooting segment length [s]
};

/// Measured and simulated output of one experiment (for --fit-data).
struct FitTrace {
  std::string source;
  std::vector<double> time;       ///< [s]
  std::vector<double> measured;   ///< y [out]
  std::vector<double> simulated;  ///< ŷ, exact model, restarted at each segment [out]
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
  int delay_samples = 0;                ///< fitted delay [samples]
  double sample_time = 0.0;             ///< median sampling interval [s]
  double epsilon = 0.0;                 ///< friction regularization used [out/s]
  /// Fitted parameters in order, names as in model.json: "K", "tau", "coulomb", "static", "offset",
  /// or "coulomb_positive", "coulomb_negative".
  std::vector<std::string> names;
  std::vector<double> values;                    ///< parameter values, same order
  std::vector<double> stddev;                    ///< standard deviations (NaN: not available)
  std::vector<std::vector<double>> correlation;  ///< correlation matrix (NaN when unavailable)
  double residual_stddev = 0.0;         ///< σ of the smooth-model residuals [out]
  FitFigures fit;                       ///< exact-model figures on the fitted data
  std::vector<std::string> warnings;    ///< advice for the user (identifiability, bounds, excitation)
  std::vector<FitTrace> traces;         ///< per experiment
};

/// Checks one experiment and throws DataError "SOURCE:LINE:COLUMN: …" naming the first problem: sizes,
/// non-finite values, time not strictly increasing, too few samples, an output that never moves.
void check_experiment(const Experiment& experiment, OutputKind kind);

/// Fits the plant to all experiments jointly, with no initial guess from the caller.
/// Throws DataError for unusable data (check_experiment, and an input that never changes under a
/// model with friction or offset), InvalidArgument for options out of their domain. Non-convergence
/// is a status.
IdentifyResult identify(const std::vector<Experiment>& experiments, const IdentifyOptions& options);

/// Fit figures of a given model on (held-out) experiments: only the segment initial states are fitted
/// (same horizon and output kind as `options`); delay in whole samples of the log's median interval.
FitFigures evaluate_fit(const PlantModel& plant, const std::vector<Experiment>& experiments,
                        const IdentifyOptions& options, std::vector<FitTrace>* traces = nullptr);

/// Cramér–Rao bound of the fitted parameters at a known `plant`: sqrt(diag(σ² (JᵀJ)⁻¹)), J the
/// Jacobian of the multiple-shooting residuals (of the model the final fit uses: exact, or smooth for
/// options.friction = stiction) at the plant and the segment states
/// that fit the data best for it, marginalized over those states; σ = `noise_stddev` [out].
/// Same order as IdentifyResult::names for options.friction. For Monte-Carlo checks of the estimator.
std::vector<double> cramer_rao_stddev(const PlantModel& plant, const std::vector<Experiment>& experiments,
                                      const IdentifyOptions& options, double noise_stddev);

}  // namespace motortune
