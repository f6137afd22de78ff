// motortune — the tuning vocabulary: what the tuned loop must achieve (TuneSpec) and the pure rules that
// resolve its automatic fields against a plant. No tuning algorithm here: io reads and writes the spec,
// the report re-simulates with it, and neither links the tuner (tune.hpp, NLopt). Implemented in
// src/core/tune_spec.cpp (standard library only).
#pragma once

#include <cstdint>
#include <limits>

#include "motortune/cascade.hpp"
#include "motortune/pid.hpp"
#include "motortune/plant.hpp"
#include "motortune/reference.hpp"

namespace motortune {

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
  bool tune_filter = true;               ///< search Tf with the gains (Tf ∈ [Ts, 2τ]) instead of fixing it:
                                         ///< on a real sensor an unfiltered derivative amplifies every count
  // Measurement path: what the controller's sensor adds (measurement.hpp estimates it from the log).
  double noise_stddev = 0.0;             ///< σ of the white sensor noise the candidates see [out]
  double counts_per_unit = kNaN;         ///< sensor quantization [counts/out]; NaN = the model's counts_per_unit
  int noise_realizations = 2;            ///< seeded noise realizations per candidate, the same for every
                                         ///< candidate (common random numbers: the cost stays deterministic)
  std::uint64_t noise_seed = 1;          ///< seed of the first realization (the others: +1, +2, …)
  double measurement_refresh = 0.0;      ///< a sensor that refreshes every this many seconds and holds its
                                         ///< value in between (model.json measurement.refresh_period) [s];
                                         ///< 0 = a fresh value every sample. Simulated as a sample-and-hold
                                         ///< of round(refresh/Ts) controller samples, and counted as
                                         ///< refresh/2 of delay in the margins
  double max_input_noise = kNaN;         ///< limit on σ of u at standstill [in]; NaN = 4 % of u_max, ∞ = none
  double max_rail_fraction = 0.01;       ///< limit on the fraction of hold samples with |u| ≥ u_max [-]
  // What the model lacks: the step requirements must hold on every plant of this set.
  bool unmodelled = true;                ///< judge candidates on the set below (false: the model alone)
  double gain_uncertainty = 0.2;         ///< K × (1 ± this) [-]
  double tau_uncertainty = 0.2;          ///< τ × (1 ± this) [-]
  double extra_delay = kNaN;             ///< computation / transport delay the model lacks [s]; NaN = one Ts
  double actuator_lag = kNaN;            ///< first-order actuator (electrical) lag the model lacks [s];
                                         ///< NaN = one Ts
  AntiWindup anti_windup = AntiWindup::kClamping;  ///< integrator protection
  DerivativeOn derivative_on = DerivativeOn::kMeasurement;  ///< what the D term differentiates (a target's
                                                           ///< form: presets.hpp)
  // Load disturbance (input-equivalent step at disturbance_time, in a second run).
  double disturbance_time = kInf;        ///< instant of the load step [s]; ∞ = no disturbance run
  double disturbance_amplitude = 0.0;    ///< size of the load step [in]
  double max_disturbance_peak = kInf;    ///< limit on max |r − y| after the load step [out]
  double max_recovery_time = kInf;       ///< limit on the time from the load step until |r − y| stays
                                         ///< within settling_band·|step| [s]
  // Robustness of the linearized loop, design.hpp loop_margins, with every delay the loop has: the
  // model's, the hold's Ts/2, and (unmodelled) extra_delay + actuator_lag (a lag counted as a delay
  // of its time constant: the delay's phase ωT is at least the lag's atan ωT, so this errs safe).
  // Defaults: Åström & Hägglund, Advanced PID Control (ISA 2006), §4.4 and §7: Ms 1.2–2.0 is the
  // usual range, 1.4–1.6 a robust design; a phase margin of 45°–60° is the textbook floor.
  double min_phase_margin = 45.0;        ///< phase-margin floor [deg]; 0 = none
  double max_sensitivity = 1.6;          ///< peak-sensitivity limit Ms [-]; ∞ = none
  // Friction hunting.
  double hunting_threshold = 0.0;        ///< smallest swing counted as a reversal [out]; 0 = 1e-3·|step|
  // Objective.
  double weight_iae = 1.0;               ///< weight of IAE/|step| [1/s]
  double weight_itae = 0.0;              ///< weight of ITAE/|step| [1/s²]
  double weight_effort = 0.0;            ///< weight of Σu²Ts/u_ref² [1/s]
  double penalty_weight = 10.0;          ///< cost per unit relative miss of a requirement [-]
  // Structure and loop (cascade.hpp). kCascade tunes the cascade's own parameters (position_p,
  // velocity_i, velocity_p and, with tune_filter, velocity_filter_tf; velocity_d = 0) through
  // CascadeController; its margins are those of the 2-DOF PID equivalent (cascade_to_pid, the velocity
  // filter counted as the derivative filter: approximate when Tf > 0). kVelocity tunes a velocity PI(D)
  // (CascadeController::update_velocity: kp, ki, kd act on the velocity error, Tf is the velocity
  // low-pass) against a velocity step of `step` [out/s]; the figures are taken on the motor's velocity
  // averaged over each sample, (θ_k − θ_{k−1})/Ts, and the margins on the velocity loop's PID
  // equivalent in position form (s·C: kp' = ki, kd' = kp; approximate).
  enum class Structure { kPid, kCascade };
  enum class Loop { kPosition, kVelocity };
  Structure structure = Structure::kPid; ///< controller structure
  Loop loop = Loop::kPosition;           ///< quantity under control (kVelocity: structure kPid only)
  CascadeIntegral cascade_integral = CascadeIntegral::kTustin;  ///< velocity integrator form (cascade and
                                         ///< velocity loop): SimpleFOC's Tustin or ODrive's backward Euler
  double velocity_limit = kInf;          ///< cascade velocity set-point limit [out/s]; ∞ = none
  double output_ramp = 0.0;              ///< cascade / velocity-loop output slew limit [in/s]; 0 = none
  // Profile tracking (reference.hpp): with a profile the run tracks it from t = 0 instead of a step
  // (`step` is set to its distance by resolve_spec), with the feedforward
  //   u_ff = kG + kS·sign(v_ref) + kV·v_ref + kA·a_ref   added before the output clamp
  // (WPILib SimpleMotorFeedforward; kS = Coulomb, kV = 1/K, kA = τ/K, kG = offset of the nominal model).
  // Requirements: tracking_error = max |r − θ| while the profile moves ≤ max_tracking_error; the settling
  // time counts from the move's end until |D − θ| stays within max_steady_state_error (default
  // min(1 % of |D|, max_tracking_error/2)), limit max_settling_time (default 2τ + 10·delay: the feedforward
  // has brought the motor to the end, the loop clears what is left); overshoot is past D, in % of |D|.
  MotionProfile reference;               ///< the move to track; kind kNone = a step
  bool feedforward = true;               ///< add u_ff while tracking a profile
  double max_tracking_error = kInf;      ///< limit on max |r − θ| during the move [out]; ∞ = none
  double ff_static = kNaN;               ///< kS [in]; NaN = the model's Coulomb friction
  double ff_velocity = kNaN;             ///< kV [in/(out/s)]; NaN = 1/K
  double ff_acceleration = kNaN;         ///< kA [in/(out/s²)]; NaN = τ/K
  double ff_offset = kNaN;               ///< kG [in]; NaN = the model's offset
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

/// The controller a candidate stands for: the spec's Ts, output limit, anti-windup, derivative form and Tf;
/// the derivative on the error whatever the form when the spec tracks a profile.
PidGains make_controller(const TuneSpec& spec, const PlantModel& plant, double kp, double ki, double kd,
                         double Tf);

}  // namespace motortune
