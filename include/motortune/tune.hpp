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
//
// Thread safety: tune(), diagnose_infeasible() and tradeoff_front() seed NLopt's process-global random
// generator (nlopt_srand) and rely on its sequence: do not run them concurrently with each other or
// with other NLopt users. CandidateEvaluator, score() and the spec functions share no global state
// (one evaluator per thread).
//
// Usage:
//   motortune::PlantModel plant;                          // or io::read_model_file("model.json").plant
//   plant.K = 4.9;  plant.tau = 0.085;  plant.coulomb = 0.3;  plant.u_max = 12.0;
//   motortune::TuneSpec spec;                             // 5 % overshoot, settling 5·τ + 10·delay
//   spec.max_overshoot = 5.0;  spec.max_settling_time = 0.3;  spec.sample_time = 0.001;
//   spec.noise_stddev = 1e-3;  spec.counts_per_unit = 4096 / (2 * 3.14159265358979);  // the sensor
//   const motortune::TuneResult r = motortune::tune(plant, spec);
//   if (!r.satisfied) { /* diagnose_infeasible(plant, spec, {}, r).message says what to relax */ }
//   const motortune::PidGains g = r.gains;                // kp, ki, kd, Tf, Ts, u_max: run it with
//   motortune::PidController pid(g);                      // u = pid.update(reference, measurement)
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "motortune/cascade.hpp"
#include "motortune/design.hpp"
#include "motortune/pid.hpp"
#include "motortune/plant.hpp"
#include "motortune/reference.hpp"
#include "motortune/tune_spec.hpp"

namespace motortune {

inline constexpr double kUnstableCost = 1e6;  ///< cost of a diverging / non-finite run [-]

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
  // What the actuator sees at standstill (measurement path on): the second half of the step run.
  bool noise_figures = false;            ///< the four figures below were computed
  double input_noise = kNaN;             ///< predicted σ of u at standstill, linear sampled loop:
                                         ///< √(σ² + q²/12)·‖noise → u‖₂ (q = 1/counts_per_unit) [in]
  double hold_input_stddev = kNaN;       ///< σ of u over the hold, nonlinear simulation (worst realization) [in]
  double hold_total_variation = kNaN;    ///< Σ|u_k − u_{k−1}| per second over the hold (worst) [in/s]
  double hold_rail_fraction = kNaN;      ///< fraction of hold samples with |u| ≥ u_max (worst) [-]
  bool disturbance_run = false;          ///< the disturbance figures below were computed
  double disturbance_peak = kNaN;        ///< max |r − y| after the load step [out]
  double recovery_time = kNaN;           ///< from the load step until back in the band for good [s]
  double disturbance_iae = kNaN;         ///< ∫|e| dt after the load step [out·s]
  bool tracking_run = false;             ///< tracking_error was computed and is judged on this path
  double tracking_error = kNaN;          ///< profile runs: max |r − θ| while the profile moves [out]
};

/// The signal path a candidate is simulated through, beyond the plant model itself.
///   controller u_k → actuator lag v_k = v_{k−1} + (1 − e^{−Ts/T_lag})(u_k − v_{k−1}) (the lag sampled
///   with the controller; T_lag = 0: v = u) → the plant with delay + extra_delay → θ(t_k) →
///   y_k = Q(θ + n_k), n_k ~ N(0, σ²) seeded per realization, Q the spec's (or the model's) counts.
/// Figures of the motor (overshoot, settling, hunting) are taken on the true θ(t_k); the worst
/// realization counts (IAE, ITAE and effort: their mean). The disturbance run (when the spec has one)
/// takes the path's delay but neither the lag nor the sensor: it judges the load recovery of the loop.
struct EvaluationPath {
  double extra_delay = 0.0;   ///< delay added to the plant's [s]
  double actuator_lag = 0.0;  ///< first-order lag between controller and plant [s]; 0 = none
  bool noise = true;          ///< simulate the spec's noise; false: none
  int realizations = 0;       ///< noise realizations; 0 = the spec's noise_realizations
  bool noise_figures = true;  ///< compute and judge the standstill figures (input_noise, hold_*)
  double horizon_fraction = 1.0;  ///< share of the spec's horizon simulated, (0, 1] [-]
  bool judge_tracking = true;     ///< judge the tracking error of a profile run on this path: the K/τ
                                  ///< corners do not (a move that needs the whole supply on the model
                                  ///< cannot be followed with 20 % less K or more τ, which need 25 % or
                                  ///< 20 % more voltage); they judge the settling at the end instead
};

/// The evaluation paths of tune(): [0] the model with its sensor (one noise realization); with
/// spec.unmodelled also [1] the model plus extra_delay and actuator_lag (spec.noise_realizations),
/// and [2..5] its K/τ corners (K(1 ± δK), τ(1 ± δτ), with the delay and lag and the quantization but
/// no noise and no standstill figures, 40 % of the horizon: noise is judged on [0] and [1]; nor the
/// tracking error of a profile).
/// Returns the plants; paths[i] goes with plants[i].
std::vector<PlantModel> uncertainty_set(const PlantModel& plant, const TuneSpec& spec,
                                        std::vector<EvaluationPath>& paths);

/// σ of the measurement the candidates see: √(σ² + q²/12) [out] (resolved spec).
double effective_measurement_noise(const TuneSpec& spec, const PlantModel& plant);

/// Simulates candidates on one plant for one spec. Construction validates and preallocates;
/// evaluate() is allocation-free apart from SampledPlant's small delay line, and never throws.
class CandidateEvaluator {
 public:
  /// Throws InvalidArgument for an invalid plant or spec.
  CandidateEvaluator(const PlantModel& plant, const TuneSpec& spec, const EvaluationPath& path = {});

  /// Figures of `gains` (u_max taken from `gains`). Invalid gains, or gains.Ts ≠ spec.sample_time
  /// (the sample grid is fixed at construction), yield unstable = true.
  TuneMetrics evaluate(const PidGains& gains);
  /// Figures of a cascade (spec.structure kCascade; Ts must equal spec.sample_time).
  TuneMetrics evaluate(const CascadeGains& gains);
  /// θ_k of the last step run and r_k of the reference (profile runs: the tracking error is r − θ).
  const std::vector<double>& last_output() const { return output_; }
  const std::vector<double>& reference() const { return reference_; }

  const PlantModel& plant() const { return plant_; }
  const TuneSpec& spec() const { return spec_; }
  std::size_t samples() const { return samples_; }  ///< samples per step run

 private:
  template <typename Law>
  TuneMetrics evaluate_law(const Law& law, double u_max);
  template <typename Law>
  bool run_step(const Law& law, double u_max, TuneMetrics& m, int realization);
  template <typename Law>
  bool run_disturbance(const Law& law, TuneMetrics& m);
  template <typename Law>
  double noise_gain(const Law& law);        // ‖noise → u‖₂ of the linear sampled loop [in/out]
  std::size_t refresh_samples() const;       // controller samples per sensor refresh (1: every sample)

  PlantModel plant_;
  TuneSpec spec_;
  EvaluationPath path_;
  int realizations_ = 1;
  std::size_t samples_ = 0;
  std::size_t disturbance_samples_ = 0;
  std::vector<double> noise_;      // n_k of each realization, realization-major (drawn at construction)
  std::vector<double> output_;     // θ(t_k) of the step run (preallocated; the figures are read off it)
  std::vector<double> input_;      // u_k of the step run (preallocated)
  std::vector<double> time_;       // t_k = k·Ts of the step run [s]
  std::vector<double> half_step_;  // 0.5·(t_k − t_{k−1}), 0 at k = 0: the trapezoid weights [s]
  std::vector<double> reference_;  // r_k: the step, or the profile's position [out]
  std::vector<double> reference_velocity_;  // profile velocity v_ref,k [out/s] (profile runs)
  std::vector<double> feedforward_;         // u_ff,k [in] (profile runs with feedforward)
  std::size_t move_samples_ = 0;   // samples while the profile moves (profile runs)
};

/// The cascade a candidate stands for: the spec's Ts, output limit, velocity limit, ramp and integral
/// form, velocity_d = 0.
CascadeGains make_cascade(const TuneSpec& spec, const PlantModel& plant, double position_p, double velocity_i,
                          double velocity_p, double velocity_filter_tf);
/// What a velocity-loop PID (spec.loop kVelocity) runs as: Kv = kp, Kvi = ki, Kvd = kd, Tf the
/// velocity filter, position_p 0, with the spec's ramp and integral form.
CascadeGains velocity_loop_controller(const TuneSpec& spec, const PidGains& gains);
/// The PID in position form whose linear loop has the margins of a velocity-loop PID (s·C; approximate).
PidGains velocity_loop_margin_equivalent(const PidGains& gains);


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
/// The margins the spec judges: loop_margins with Ts/2, half a held sensor's refresh period, and, with
/// spec.unmodelled, the extra delay and the actuator lag (counted as a delay) on top of the plant's
/// delay (resolved spec).
LoopMargins spec_margins(const PlantModel& plant, const PidGains& gains, const TuneSpec& spec);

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

/// Loop-shaped PIDF starting points of the search, one per crossover ωc ∈ {0.5, 1, 2, 3, 5}·ω0
/// (ω0 = 5/max_settling_time, or 1/τ): series PID kc(1 + 1/(Ti s))(1 + Td s) with Td = τ (the
/// plant's lag cancelled), Ti = 4/ωc, a derivative filter Tf = Td/10, and kc such that |L(jωc)| = 1
/// for L = C·K/(s(τs + 1)), then in parallel form kp = kc(1 + Td/Ti), ki = kc/Ti, kd = kc·Td; and
/// after each, the PD kc(1 + Td s) of the same crossover (ki = 0). Their
/// phase margin is atan 4 − atan(ωc·Tf) − ωc·θ (θ every delay of spec_margins): the seeds span the
/// trade-off between speed and noise that the search then resolves. Resolved spec.
std::vector<PidGains> loop_shaped_designs(const PlantModel& plant, const TuneSpec& spec);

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

/// Upper search bounds from the actuator and the sensor (resolved spec). With measurement noise
/// σ_e = √(σ² + q²/12) > 0 and a noise limit L, G = 2L/σ_e: the P term alone passes kp·σ_e to u at
/// standstill, so kp > G misses the limit twice over; otherwise G = u_max/(10⁻³·|step|), full output
/// for an error of 0.1 % of the step. kp ≤ G, kd ≤ G·(2τ + Ts) (the filtered derivative's gain at
/// Nyquist is kd/(Tf + Ts), Tf ≤ 2τ), ki ≤ G·ω0 (Ti ≥ 1/ω0 at the largest kp, ω0 as in TuneOptions).
struct GainUpperBounds {
  double kp = 0.0;  ///< [in/out]
  double ki = 0.0;  ///< [in/(out·s)]
  double kd = 0.0;  ///< [in·s/out]
};
GainUpperBounds gain_upper_bounds(const PlantModel& plant, const TuneSpec& spec);

/// One plant of the uncertainty set and how the tuned controller does on it.
struct SetMember {
  std::string name;                       ///< e.g. "K +, tau - + delay + lag"
  PlantModel plant;                       ///< the plant simulated (its delay includes the extra delay)
  EvaluationPath path;                    ///< lag and measurement path used
  TuneMetrics metrics;
  std::vector<Requirement> requirements;  ///< spec vs achieved on this plant
  bool satisfied = false;
};

struct TuneOptions {
  /// Global stage: "mlsl-lds" (G_MLSL_LDS: Sobol starts, each polished by the local algorithm),
  /// "direct-l" (GN_DIRECT_L), "direct" (GN_DIRECT), "crs2" (GN_CRS2_LM), "isres" (GN_ISRES), or
  /// "none". MLSL is the default: on the cost's narrow friction-stop minima it came within 0.4 % of a
  /// dense-grid ground truth where DIRECT-L stayed 1.6 % above (experiments/tune_optimality).
  std::string algorithm = "mlsl-lds";
  /// Local polish: "sbplx" (LN_SBPLX), "neldermead" (LN_NELDERMEAD), "bobyqa" (LN_BOBYQA), or "none".
  std::string local_algorithm = "sbplx";
  int max_evaluations = 800;       ///< budget of cost evaluations, both stages together [-]; with the
                                   ///< loop-shaped seeds and the early exit, 800 came within 3 % of 1500's
                                   ///< cost on the hardware-like lab log, in 60 % of the time
  double global_fraction = 0.6;    ///< share of the budget for the global stage [-]
  std::uint64_t seed = 1;          ///< nlopt_srand seed: the same seed gives the same gains
  /// Automatic lower bounds come from a reference frequency ω0 = 5/max_settling_time (or 1/τ when the
  /// settling time is unlimited): kp0 = τω0²/|K|, kd0 = (2·0.8·ω0τ)/|K|, ki0 = kp0·ω0/4; kp ≥ kp0/100,
  /// ki ≥ ki0/10⁴ (the integral switched off, in effect), kd ≥ kd0/100. The upper bounds are
  /// gain_upper_bounds (at least kp0, ki0, kd0). Tf ∈ [Ts, max(2τ, 2Ts)].
  GainRange kp, ki, kd;
  /// Extra plants for robust tuning: the cost is the worst over the nominal plant and these.
  std::vector<PlantModel> robust_plants;
  bool baselines = true;           ///< score the baselines (and seed the polish with them)
  /// Extra starting points, evaluated (clamped into the bounds) before the global stage, so the result
  /// is never worse than the best of them inside the bounds (tradeoff_front chains its points so).
  std::vector<PidGains> seeds;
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
  bool satisfied = false;                 ///< every requirement met on the nominal plant, on every plant
                                          ///< of the uncertainty set (and, robust: every sampled plant)
  PidGains gains;                         ///< the tuned controller (structure kCascade: its 2-DOF PID
                                          ///< equivalent, cascade_to_pid; loop kVelocity: the velocity PID)
  CascadeGains cascade;                   ///< structure kCascade: the tuned cascade itself; loop kVelocity:
                                          ///< the velocity PID as it runs (velocity_loop_controller)
  /// Profile runs: the tracking error r_k − θ_k of the tuned controller on the nominal model without
  /// noise, with and without its feedforward, at t_k = k·Ts (for the report's plot).
  std::vector<double> tracking_time, tracking_error_feedforward, tracking_error_feedback_only;
  double cost = 0.0;                      ///< its cost (worst case when robust)
  Score nominal_score;                    ///< its score on the nominal plant
  int evaluations = 0;                    ///< cost evaluations performed
  std::vector<double> history;            ///< cost of every evaluation, in order (the worst over the
                                          ///< plants evaluated: a candidate already above the best
                                          ///< feasible cost stops early, so there a lower bound)
  TuneMetrics metrics;                    ///< figures on the nominal plant
  LoopMargins margins;                    ///< sampled-loop margins on the nominal plant
  std::vector<Requirement> requirements;  ///< spec vs achieved on the nominal plant
  std::vector<Baseline> baselines;        ///< reference designs, scored the same way
  std::string optimizer_message;          ///< NLopt's stop reasons of both stages
  double lower[4] = {0, 0, 0, 0};         ///< search bounds used (kp, ki, kd, Tf)
  double upper[4] = {0, 0, 0, 0};
  std::vector<SetMember> uncertainty_set; ///< the unmodelled-dynamics plants besides the nominal one
  std::vector<std::string> bound_notes;   ///< gains that ended on a search bound (empty: none)
  int robust_plants = 0;                  ///< sampled plants besides the nominal one
  double robust_fraction = 1.0;           ///< fraction of sampled plants meeting the spec [-]
};

/// Tunes kp, ki, kd (and Tf when spec.tune_filter) on `plant`. Throws InvalidArgument for an invalid
/// plant, spec or options (unknown algorithm, budget < 10, bounds min > max, no finite u_max: neither
/// the plant's nor the spec's); infeasibility is a status.
/// Not thread-safe across concurrent calls: the search seeds NLopt's global generator (nlopt_srand).
TuneResult tune(const PlantModel& plant, const TuneSpec& spec, const TuneOptions& options = {});

/// Samples one tune() would simulate at most: Σ over the evaluation paths (and --robust plants) of
/// the step run × (noise realizations + ½ for the noise-gain run) plus the disturbance run, times the
/// budget. tune() refuses more than 5e9 (InvalidArgument), about 40 s of simulation.
double tune_work(const PlantModel& plant, const TuneSpec& spec, const TuneOptions& options);

/// Which requirement group makes a spec infeasible, found by re-tuning with one group relaxed at a
/// time: first the standstill noise limits, raised to min(¼·u_max, max(4× the limit, 4 % of u_max))
/// (then `needed` is the σ of u the step requirements need), then the unmodelled-dynamics set, else
/// the step requirements.
struct InfeasibilityDiagnosis {
  enum class Binding { kNone, kNoise, kUnmodelled, kStep };
  Binding binding = Binding::kNone;
  double needed_input_noise = 0.0;  ///< σ of u at standstill the relaxed design needs [in] (kNoise)
  std::string message;              ///< one sentence naming the trade-off and what to relax
};
/// For an infeasible `result` of tune(plant, spec, options): up to two re-tunes with the same budget.
/// kNone (empty message) when the result is satisfied.
InfeasibilityDiagnosis diagnose_infeasible(const PlantModel& plant, const TuneSpec& spec, const TuneOptions& options,
                                           const TuneResult& result);

/// One point of the trade-off front: the spec re-tuned with the standstill noise limit set to
/// max_input_noise and no settling or rise-time limit, so that the achieved settling time shows
/// what each noise level buys.
struct TradeoffPoint {
  double max_input_noise = 0.0;  ///< the limit of this point [in]
  TuneResult result;             ///< its tuning (gains, metrics, margins, satisfied)
  bool chosen = false;           ///< the tuned result itself (the spec's own limit)
};
/// `points` ≥ 2 limits spaced geometrically from ¼ to 4 × the spec's limit (resolved), the spec's own
/// limit replaced by `chosen` (the tune() result for `spec`), each other point tuned with half the
/// budget, seeded with `chosen` and the previous point; then, downwards, a point whose design stays
/// under 80 % of its limit is re-tuned from the noisier points' designs scaled to its limit; then each
/// point takes the best satisfied design of any point (or `chosen`) that meets its own limit, so the
/// front is monotone. Throws
/// InvalidArgument when points < 2 or the spec has no finite noise limit.
std::vector<TradeoffPoint> tradeoff_front(const PlantModel& plant, const TuneSpec& spec, const TuneOptions& options,
                                          int points, const TuneResult& chosen);

}  // namespace motortune
