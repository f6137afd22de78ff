// motortune — PID tuning against a step-response specification on the nonlinear plant.
//
// A candidate controller is judged by simulating it, never by a linear model:
//   * the identified plant (friction with sticking, offset, delay, saturation, quantization — plant.hpp)
//     driven by the exact discrete controller (pid.hpp) through SampledPlant (simulation.hpp);
//   * reference r(t) = step for t ≥ 0, samples t_k = k·Ts for k = 0 … n−1, n = ⌊horizon/Ts⌋ + 1
//     (the same sample grid as simulate_closed_loop with duration = horizon), so the step instant is
//     t_s = t_0 = 0 and y_init = y_0;
//   * the horizon is a long hold after the step: by default 10 × max_settling_time, so a stick–slip
//     limit cycle (friction hunting under integral action) shows up in its second half.
// The step figures follow metrics.hpp (MATLAB stepinfo), computed online while simulating:
//   y_final = mean of the last max(1, ⌊0.05·n⌋) samples, Δ = y_final − y_init;
//   rise time    t(90 %) − t(10 %), first crossings, linearly interpolated between samples;
//   settling     last exit from |y − y_final| ≤ band·|Δ|, interpolated on the band edge;
//   overshoot    100·max(0, (peak − y_final)·sign Δ)/|Δ|;   steady-state error  r − y_final;
//   IAE, ITAE    trapezoidal ∫|e| dt and ∫t|e| dt, e = r − y;   effort  Σ u_k² Ts (u held per sample).
// Crossing and band-exit instants need y_final, which is known only at the end: the step run keeps
// y_k in a buffer preallocated at construction (so an evaluation does not allocate) and reads IAE,
// ITAE, the peak, the crossings, the last band exit and the hunting count off it afterwards; only the
// figures of u (effort, max |u|, saturation) are accumulated while simulating.
//
// Hunting: in the second half of the horizon, every reversal of the direction of motion of y whose
// swing since the previous reversal is at least hunting_threshold is counted; two or more is hunting.
// A stable loop has long stopped there (decaying oscillations are far below the threshold), a
// stick–slip cycle keeps breaking away.
//
// Cost (minimized):
//   objective = w_iae·IAE/|step| + w_itae·ITAE/|step| + w_effort·effort/u_ref²    [s or s²]
//               (+ w_iae·IAE/|step| of the disturbance run after T, when a disturbance is given)
//               u_ref = the spec's u_max, 1 when the spec does not set one;
//   cost      = objective + penalty_weight · Σ_i v_i,   v_i = max(0, achieved_i − limit_i)/scale_i,
//   an exact (L1) penalty: for a large enough weight the minimum of the cost is the constrained
//   minimum. scale_i = the limit itself (or a floor for a zero limit), so v_i is the relative miss.
//   A figure that does not exist (never rises, never settles) is scored as if reached at the horizon;
//   a diverging or non-finite run costs kUnstableCost. Nothing throws inside an evaluation.
//
// Search (src/tune, the only code that uses NLopt): bounded log10-gains (kp, ki, kd[, Tf]); the
// baselines are evaluated first (clamped into the bounds), then a global stage (MLSL with Sobol
// starts by default), then a local polish (Sbplx) from the best few candidates that lie apart, from
// the best one with the integral switched off, and a final small-simplex restart. The best candidate
// that meets every requirement is returned, otherwise the lowest-cost compromise (satisfied = false).
// All randomness comes from nlopt_srand(seed): the same seed gives the same gains.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "motortune/design.hpp"
#include "motortune/pid.hpp"
#include "motortune/plant.hpp"

namespace motortune {

inline constexpr double kUnstableCost = 1e6;  ///< cost of a diverging / non-finite run [-]

/// What the tuned loop must achieve, and how candidates are compared. Units follow the model's log
/// ("out" = output unit, "in" = input unit). A limit of +∞ means "no requirement".
struct TuneSpec {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  // Step requirements.
  double step = 1.0;                     ///< reference step amplitude (≠ 0) [out]
  double max_overshoot = 5.0;            ///< overshoot limit [% of Δ]
  double max_rise_time = kInf;           ///< 10→90 % rise-time limit [s]
  double max_settling_time = kNaN;       ///< 2 % settling-time limit [s]; NaN = 5·τ + 10·delay of the
                                         ///< plant (the lab plant: 0.425 s), so a bare model tunes
  double max_steady_state_error = kNaN;  ///< |r − y_final| limit [out]; NaN = 1 % of |step|
  double settling_band = 0.02;           ///< settling band, fraction of |Δ| [-]
  double horizon = 0.0;                  ///< simulated time of the step run [s]; 0 = 10 × max_settling_time
                                         ///< (2 s when the settling time is unlimited)
  // Controller.
  double sample_time = 0.001;            ///< controller sample time Ts [s]
  double u_max = kNaN;                   ///< controller output limit [in]; NaN = the model's u_max
  double Tf = 0.0;                       ///< derivative filter time constant when fixed [s]
  bool tune_filter = false;              ///< search Tf with the gains (Tf ∈ [Ts, 2τ]) instead of fixing it
  AntiWindup anti_windup = AntiWindup::kClamping;  ///< integrator protection
  // Load disturbance (input-equivalent step at disturbance_time, in a second run).
  double disturbance_time = kInf;        ///< instant of the load step [s]; ∞ = no disturbance run
  double disturbance_amplitude = 0.0;    ///< size of the load step [in]
  double max_disturbance_peak = kInf;    ///< limit on max |r − y| after the load step [out]
  double max_recovery_time = kInf;       ///< limit on the time from the load step until |r − y| stays
                                         ///< within settling_band·|step| [s]
  // Robustness of the linearized loop (delay + the hold's Ts/2), design.hpp loop_margins.
  double min_phase_margin = 0.0;         ///< phase-margin floor [deg]; 0 = none
  double max_sensitivity = kInf;         ///< peak-sensitivity limit Ms [-]; ∞ = none
  // Friction hunting.
  double hunting_threshold = 0.0;        ///< smallest swing counted as a reversal [out]; 0 = 1e-3·|step|
  // Objective.
  double weight_iae = 1.0;               ///< weight of IAE/|step| [1/s]
  double weight_itae = 0.0;              ///< weight of ITAE/|step| [1/s²]
  double weight_effort = 0.0;            ///< weight of Σu²Ts/u_ref² [1/s]
  double penalty_weight = 10.0;          ///< cost per unit relative miss of a requirement [-]
};

/// The spec with every automatic field replaced by its value for `plant` (settling time, steady-state
/// error, horizon, hunting threshold, u_max). Idempotent. tune(), CandidateEvaluator and
/// score_baselines resolve internally; score() and check_requirements() expect a resolved spec.
TuneSpec resolve_spec(const TuneSpec& spec, const PlantModel& plant);

/// Single automatic fields (resolve_spec uses these).
double effective_horizon(const TuneSpec& spec);                 ///< [s]; 2 s if the settling time is unlimited/auto
double effective_steady_state_error(const TuneSpec& spec);      ///< [out]
double effective_hunting_threshold(const TuneSpec& spec);       ///< [out]
double effective_u_max(const TuneSpec& spec, const PlantModel& plant);  ///< [in]

/// Throws InvalidArgument naming the first offending field (e.g. "max_overshoot must be >= 0").
void validate_spec(const TuneSpec& spec);

/// Every figure the spec can constrain, achieved by one controller on one plant.
struct TuneMetrics {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  bool unstable = false;                 ///< the run diverged or went non-finite (figures invalid)
  double rise_time = kNaN;               ///< [s]
  double settling_time = kNaN;           ///< [s]; NaN = never settles within the horizon
  double overshoot_percent = kNaN;       ///< [% of Δ]
  double peak = kNaN;                    ///< extreme output in the step direction [out]
  double peak_time = kNaN;               ///< [s]
  double final_value = kNaN;             ///< y_final [out]
  double steady_state_error = kNaN;      ///< r − y_final [out]
  double iae = kNaN;                     ///< ∫|e| dt of the step run [out·s]
  double itae = kNaN;                    ///< ∫t|e| dt of the step run [out·s²]
  double effort = kNaN;                  ///< Σ u_k² Ts of the step run [in²·s]
  double max_abs_input = kNaN;           ///< max |u| [in]
  double saturated_fraction = kNaN;      ///< fraction of samples with |u| ≥ u_max [-]
  int hold_reversals = 0;                ///< counted reversals in the second half of the horizon [-]
  double hold_swing = 0.0;               ///< largest counted swing there [out]
  bool hunting = false;                  ///< hold_reversals ≥ 2
  bool disturbance_run = false;          ///< the disturbance figures below were computed
  double disturbance_peak = kNaN;        ///< max |r − y| after the load step [out]
  double recovery_time = kNaN;           ///< from the load step until back in the band for good [s]
  double disturbance_iae = kNaN;         ///< ∫|e| dt after the load step [out·s]
};

/// Simulates candidates on one plant for one spec. Construction validates and preallocates;
/// evaluate() is allocation-free apart from SampledPlant's small delay line, and never throws.
class CandidateEvaluator {
 public:
  /// Throws InvalidArgument for an invalid plant or spec.
  CandidateEvaluator(const PlantModel& plant, const TuneSpec& spec);

  /// Figures of `gains` (u_max taken from `gains`). Invalid gains, or gains.Ts ≠ spec.sample_time
  /// (the sample grid is fixed at construction), yield unstable = true.
  TuneMetrics evaluate(const PidGains& gains);

  const PlantModel& plant() const { return plant_; }
  const TuneSpec& spec() const { return spec_; }
  std::size_t samples() const { return samples_; }  ///< samples per step run

 private:
  bool run_step(const PidGains& gains, TuneMetrics& m);
  bool run_disturbance(const PidGains& gains, TuneMetrics& m);

  PlantModel plant_;
  TuneSpec spec_;
  std::size_t samples_ = 0;
  std::size_t disturbance_samples_ = 0;
  std::vector<double> output_;     // y_k of the step run (preallocated; the figures are read off it)
  std::vector<double> time_;       // t_k = k·Ts of the step run [s]
  std::vector<double> half_step_;  // 0.5·(t_k − t_{k−1}), 0 at k = 0: the trapezoid weights [s]
};

/// The controller a candidate stands for: the spec's Ts, output limit, anti-windup and Tf.
PidGains make_controller(const TuneSpec& spec, const PlantModel& plant, double kp, double ki, double kd,
                         double Tf);

/// One requirement and how the controller did against it.
struct Requirement {
  std::string name;      ///< e.g. "overshoot", "settling_time", "no_hunting", "phase_margin"
  std::string unit;      ///< unit of limit and achieved
  double limit = 0.0;    ///< the spec's limit (a floor for phase_margin) [unit]
  double achieved = 0.0; ///< the controller's figure [unit]; NaN = figure does not exist
  double miss = 0.0;     ///< how far beyond the limit, ≥ 0 [unit]; 0 = met
  bool met = true;
};

/// Objective and penalty of a candidate. margins may be null when no robustness limit is set.
struct Score {
  double objective = 0.0;  ///< weighted IAE/ITAE/effort [see TuneSpec]
  double penalty = 0.0;    ///< Σ relative misses [-]
  double cost = 0.0;       ///< objective + penalty_weight·penalty
  bool satisfied = false;  ///< every requirement met
};
Score score(const TuneSpec& spec, const TuneMetrics& metrics, const LoopMargins* margins);

/// The requirements the spec sets (unlimited ones are omitted), with achieved values and misses.
std::vector<Requirement> check_requirements(const TuneSpec& spec, const TuneMetrics& metrics,
                                            const LoopMargins& margins);

/// True when the spec constrains the linear margins (phase margin or Ms).
bool needs_margins(const TuneSpec& spec);
/// Margins of the linearized sampled loop: loop_margins with the extra hold delay Ts/2.
LoopMargins sampled_margins(const PlantModel& plant, const PidGains& gains);

/// A reference design scored like a candidate.
struct Baseline {
  std::string name;                     ///< e.g. "lab PD zeta 0.8 wn 10"
  PidGains gains;
  TuneMetrics metrics;
  LoopMargins margins;
  Score score;
  std::vector<Requirement> requirements;
  std::string note;                     ///< why the design does not apply (then gains are zero)
  bool applicable = true;
};

/// The lab report's designs (PD ζ 0.8/ωn 10, PD 0.6/15, PID p0 = 1 and 2 at ζ 0.6/ωn 15, derived with
/// the plant's K and τ; root locus kp 2.9, Ti 0.31, Td 0.08 as given) and SIMC for the integrating
/// plant K e^{−θs}/(s(τs+1)): series PID Kc = 1/(K(τc+θ)), τI = 4(τc+θ), τD = τ with θ = delay + Ts/2
/// and τc = max(θ, τ), converted to parallel (kp = Kc(1 + τD/τI), ki = Kc/τI, kd = Kc·τD).
std::vector<Baseline> score_baselines(const PlantModel& plant, const TuneSpec& spec);

/// Uncertainty of an identified model: standard deviations and their correlation.
struct PlantUncertainty {
  std::vector<std::string> names;   ///< parameter names: "K", "tau", "coulomb", "static", "offset", "delay"
  std::vector<double> stddev;       ///< σ of each [its unit]
  std::vector<double> correlation;  ///< row-major names.size()² correlation matrix; empty = independent
};

/// N plants drawn from N(nominal, D·C·D) (D = diag σ, C the correlation), seeded (NormalNoise), and
/// projected onto the physical domain (τ ≥ 5 % of nominal, Coulomb ≥ 0, static ≥ Coulomb, delay ≥ 0,
/// K keeps its sign). As identify fits it, the σ of "static" is that of the excess Vs − Vc. Names that
/// are not plant fields (e.g. "coulomb_positive") are marginalized out (their rows and columns
/// dropped). Throws InvalidArgument for sizes that disagree, a negative or non-finite σ, or a
/// correlation matrix that is not positive semi-definite.
std::vector<PlantModel> sample_plants(const PlantModel& nominal, const PlantUncertainty& uncertainty,
                                      int count, std::uint64_t seed);

/// Search bounds of one gain; 0 = automatic (see TuneOptions).
struct GainRange {
  double min = 0.0;  ///< lower bound (> 0) [gain unit]
  double max = 0.0;  ///< upper bound [gain unit]
};

struct TuneOptions {
  /// Global stage: "mlsl-lds" (G_MLSL_LDS: Sobol starts, each polished by the local algorithm),
  /// "direct-l" (GN_DIRECT_L), "direct" (GN_DIRECT), "crs2" (GN_CRS2_LM), "isres" (GN_ISRES), or
  /// "none". MLSL is the default: on the cost's narrow friction-stop minima it came within 0.4 % of a
  /// dense-grid ground truth where DIRECT-L stayed 1.6 % above (experiments/tune_optimality).
  std::string algorithm = "mlsl-lds";
  /// Local polish: "sbplx" (LN_SBPLX), "neldermead" (LN_NELDERMEAD), "bobyqa" (LN_BOBYQA), or "none".
  std::string local_algorithm = "sbplx";
  int max_evaluations = 1500;      ///< budget of cost evaluations, both stages together [-]
  double global_fraction = 0.6;    ///< share of the budget for the global stage [-]
  std::uint64_t seed = 1;          ///< nlopt_srand seed: the same seed gives the same gains
  /// Automatic bounds come from a reference frequency ω0 = 5/max_settling_time (or 1/τ when the
  /// settling time is unlimited): kp0 = τω0²/|K|, kd0 = (2·0.8·ω0τ)/|K|, ki0 = kp0·ω0/4; the bounds
  /// are kp ∈ [kp0/30, 30·kp0], ki ∈ [ki0/10⁴, 30·ki0], kd ∈ [kd0/30, 30·kd0].
  GainRange kp, ki, kd;
  /// Extra plants for robust tuning: the cost is the worst over the nominal plant and these.
  std::vector<PlantModel> robust_plants;
  bool baselines = true;           ///< score the baselines (and seed the polish with them)
  /// Optional progress report, called every `progress_every` evaluations with the evaluations so far
  /// and the best cost (a plain function pointer: the caller's state travels in progress_user). It
  /// must not throw; the library itself never prints.
  void (*progress)(void* user, int evaluations, double best_cost) = nullptr;
  void* progress_user = nullptr;
  int progress_every = 100;        ///< [evaluations]
};

enum class TuneStatus {
  kSatisfied,   ///< a controller meeting every requirement was found
  kInfeasible,  ///< no candidate met the spec; the result is the best compromise
};
inline const char* to_string(TuneStatus status) {
  return status == TuneStatus::kSatisfied ? "satisfied" : "infeasible";
}

struct TuneResult {
  TuneStatus status = TuneStatus::kInfeasible;
  TuneSpec spec;                          ///< the resolved spec the result was judged against
  bool satisfied = false;                 ///< every requirement met on the nominal plant (and, robust:
                                          ///< on every sampled plant)
  PidGains gains;                         ///< the tuned controller
  double cost = 0.0;                      ///< its cost (worst case when robust)
  Score nominal_score;                    ///< its score on the nominal plant
  int evaluations = 0;                    ///< cost evaluations performed
  std::vector<double> history;            ///< cost of every evaluation, in order
  TuneMetrics metrics;                    ///< figures on the nominal plant
  LoopMargins margins;                    ///< sampled-loop margins on the nominal plant
  std::vector<Requirement> requirements;  ///< spec vs achieved on the nominal plant
  std::vector<Baseline> baselines;        ///< reference designs, scored the same way
  std::string optimizer_message;          ///< NLopt's stop reasons of both stages
  double lower[4] = {0, 0, 0, 0};         ///< search bounds used (kp, ki, kd, Tf)
  double upper[4] = {0, 0, 0, 0};
  int robust_plants = 0;                  ///< sampled plants besides the nominal one
  double robust_fraction = 1.0;           ///< fraction of sampled plants meeting the spec [-]
};

/// Tunes kp, ki, kd (and Tf when spec.tune_filter) on `plant`. Throws InvalidArgument for an invalid
/// plant, spec or options (unknown algorithm, budget < 10, bounds min > max); infeasibility is a status.
TuneResult tune(const PlantModel& plant, const TuneSpec& spec, const TuneOptions& options = {});

}  // namespace motortune
