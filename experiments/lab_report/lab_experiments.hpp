// lab_report experiments — the lab report's experiments re-run in simulation on the lab's plant with
// friction (datasets/lab_plant.model.json), callable from the report program and from its test.
//
// Conventions shared by every experiment:
//   * controller: the discrete PID of pid.hpp, Ts = 1 ms, output limit = the plant's u_max (12 V),
//     derivative on measurement (no kick), Tf = 0, clamping anti-windup — the firmware of the lab;
//   * reference: a step of `step` rad at t = 0, so the step instant is t_0 and y_init = y_0;
//   * figures: step_metrics (metrics.hpp, MATLAB stepinfo): 10→90 % rise time, 2 % settling,
//     overshoot relative to the final value, steady-state error r − y_final (y_final = mean of the
//     last 5 % of the record);
//   * "linear" runs use the same K, τ, Ts and controller with friction, saturation and quantization
//     removed — the plant the lab's theory assumes.
// Second-order theory (ζ < 1, ωd = ωn√(1−ζ²)), as in the lab report:
//   overshoot     100·exp(−πζ/√(1−ζ²)) %
//   rise 0→100 %  (π − arccos ζ)/ωd         (the textbook rise time)
//   rise 10→90 %  first crossings of 0.1 and 0.9 by y(t) = 1 − e^{−ζωn t}(cos ωd t + ζ/√(1−ζ²) sin ωd t)
// Dead band of proportional control with Coulomb/static friction Vs: the motor stops (and stays) once
// |kp·e| ≤ Vs, so the steady-state error of kp alone lies in [0, Vs/kp] (plus one encoder count,
// because the controller sees the quantized angle).
// Integral wind-up against static friction: stuck at error e (kd term 0, e constant), the command
// grows as u(t) = kp·e + ki·e·t and the motor breaks free when it exceeds Vs:
//   t_break = (Vs − kp·e)/(ki·e).
#pragma once

#include <string>
#include <vector>

#include "motortune/design.hpp"
#include "motortune/metrics.hpp"
#include "motortune/pid.hpp"
#include "motortune/plant.hpp"
#include "motortune/simulation.hpp"
#include "motortune/tune.hpp"

namespace lab {

using motortune::PidGains;
using motortune::PlantModel;
using motortune::StepMetrics;
using motortune::Trajectory;

inline constexpr double kSampleTime = 0.001;  ///< controller sample time of the lab [s]

/// The lab plant with friction, saturation and quantization removed (what the linear theory assumes).
PlantModel linear_plant(const PlantModel& plant);

/// The lab's controller: parallel gains, Ts = 1 ms, |u| ≤ plant.u_max, derivative on measurement.
PidGains lab_controller(const PlantModel& plant, double kp, double ki, double kd);

/// One closed-loop step run and its stepinfo figures.
struct StepRun {
  std::string label;
  PidGains gains;
  Trajectory trajectory;
  StepMetrics metrics;
};

/// Step of `step` rad at `step_time` for `duration` seconds (optional load step). A step after the first
/// sample (step_time ≥ Ts) lets a derivative on the error see the reference change (the kick).
StepRun run_step(const PlantModel& plant, const PidGains& gains, const std::string& label,
                 double step = 1.0, double duration = 3.0,
                 const motortune::LoadStep& disturbance = {}, double step_time = 0.0);

/// Second-order theory of the lab report.
struct SecondOrderTheory {
  double overshoot_percent = 0.0;  ///< 100·exp(−πζ/√(1−ζ²)) [%]
  double rise_time_0_100 = 0.0;    ///< (π − arccos ζ)/ωd [s]
  double rise_time_10_90 = 0.0;    ///< 10→90 % of the exact step response [s]
};
SecondOrderTheory second_order_theory(double zeta, double wn);

// 1. kp alone -----------------------------------------------------------------------------------
struct KpAloneRow {
  double kp = 0.0;                   ///< [V/rad]
  double steady_state_error = 0.0;   ///< simulated r − y_final [rad]
  double dead_band = 0.0;            ///< prediction Vs/kp [rad]
  StepRun run;
};
std::vector<KpAloneRow> kp_alone(const PlantModel& plant, const std::vector<double>& kps,
                                 double step = 1.0, double duration = 3.0);

// 2. effect of kd at fixed kp -------------------------------------------------------------------
std::vector<StepRun> kd_sweep(const PlantModel& plant, double kp, const std::vector<double>& kds,
                              double step = 1.0, double duration = 3.0);

// 3. PD pole placement: theory vs linear simulation vs nonlinear simulation -------------------
struct PoleDesignRow {
  double zeta = 0.0, wn = 0.0;     ///< design [-], [rad/s]
  SecondOrderTheory theory;
  StepRun linear;                  ///< same gains on linear_plant
  StepRun nonlinear;               ///< on the plant with friction, 12 V and the encoder
};
PoleDesignRow pd_design(const PlantModel& plant, double zeta, double wn, double step = 1.0,
                        double duration = 3.0);

// 4. load disturbance: PD keeps an error, PID removes it -----------------------------------------
struct DisturbanceResult {
  double time = 3.0;            ///< load-step instant [s]
  double amplitude = -1.5;      ///< load step [V]
  StepRun pd, pid;
  double pd_error = 0.0;        ///< mean r − y over the last `window` seconds [rad]
  double pid_error = 0.0;       ///< [rad]
  double pd_error_before = 0.0; ///< mean r − y over the `window` before the load step [rad]
  double pid_error_before = 0.0;
  double window = 0.5;          ///< averaging window [s]
};
DisturbanceResult disturbance(const PlantModel& plant, const PidGains& pd, const PidGains& pid,
                              double time = 3.0, double amplitude = -1.5, double duration = 6.0);
/// Mean of r − y over samples with t in [t0, t1).
double mean_error(const Trajectory& trajectory, double t0, double t1);

// 5. PID third pole p0 ----------------------------------------------------------------------------
struct P0Row {
  double p0 = 0.0;               ///< [rad/s]
  PidGains gains;
  StepRun nonlinear;             ///< with friction and the 12 V limit
  StepMetrics linear;            ///< same gains, linear plant (no limit)
};
std::vector<P0Row> p0_sweep(const PlantModel& plant, double zeta, double wn,
                            const std::vector<double>& p0s, double step = 1.0, double duration = 3.0);

// 7. integral wind-up against static friction -----------------------------------------------------
struct WindupResult {
  PlantModel plant;
  PidGains gains;
  double step = 0.0;                  ///< [rad]
  std::vector<double> time, angle, input, integral, proportional;  ///< [s], [rad], [V], [V], [V]
  double predicted_breakaway = 0.0;   ///< (Vs − kp·e)/(ki·e) [s]
  double measured_breakaway = 0.0;    ///< first sample instant at which the motor moves [s]; NaN = never
  std::vector<double> breakaways;     ///< every instant a motor at rest starts moving (stick–slip) [s]
  double command_at_breakaway = 0.0;  ///< u at the last sample before motion [V]
  bool moved_before_integral = false; ///< the proportional drive alone exceeded Vs (no wind-up)
};
WindupResult windup(const PlantModel& plant, const PidGains& gains, double step, double duration);

// Auto-tuned controller -------------------------------------------------------------------------
/// The spec of the report: step `step`, overshoot ≤ 5 %, 2 % settling ≤ 0.3 s, |e_ss| ≤ 0.01 rad.
motortune::TuneSpec report_spec(double step = 1.0);

}  // namespace lab
