// hardware_check — an independent simulator of hardware-like DC motors (standard library only).
//
// It deliberately includes nothing of motortune: it judges motortune's gains from the outside, so the
// motor, the sensor and the controller are written here again from their documented equations.
//
// Motor (angle θ [rad], speed ω [rad/s], motor-terminal voltage v_m [V]):
//     θ' = ω
//     τ ω' + ω = K (v_m − offset − f)
//     v_m' = (u_a − v_m) / T_lag          (T_lag = 0: v_m = u_a, no actuator lag)
//     u_a  = clamp(u(t − delay), ±u_max)  (the plant's own supply limit)
// Karnopp friction: sliding f = Vc·sign ω; at rest the shaft sticks (ω ≡ 0) while the net drive
// |v_m − offset| ≤ Vs (Vs ≥ Vc), and breaks away, in the direction of the drive, once it exceeds Vs.
// Integration: u_a is constant between controller samples, so within a substep of fixed length h
// (≈ 10 µs) the sliding motion is the exact solution of the linear system (two exponentials); the
// instants where ω returns to zero (bisection on the closed form) and where a sticking shaft's drive
// reaches ±Vs (closed form of the lag) are located inside the substep, and the stick test is applied
// there. A stuck shaft has ω = 0 exactly and θ constant: no numerical chatter.
//
// Sensor: y_k = quantize(θ(t_k) + n_k), n_k ~ N(0, σ²) (std::mt19937_64 + Box–Muller written here),
// quantize(x) = q·round(x/q), q = 2π/N (N counts per revolution; 0 = no quantization).
//
// Controller: the parallel discrete PID documented in include/motortune/pid.hpp, reimplemented:
//     e_k = r_k − y_k,  P_k = kp (b r_k − y_k)
//     I_k = I_{k−1} + ki Ts e_k                       (+ anti-windup)
//     D_k = Tf/(Tf+Ts) D_{k−1} + kd/(Tf+Ts) (s_k − s_{k−1}),  s = −y (measurement) or e; s_{−1} := s_0
//     v_k = P_k + I_k + D_k,  u_k = clamp(v_k, ±u_max)
//   clamping: I_k = I_{k−1} when v_k is saturated and ki·e_k drives it further (then u_k is recomputed
//   with the held integrator); back-calculation: I_k += (Ts/Tt)(u_k − v_k), Tt default √(kd/ki), or
//   kp/ki when kd = 0; none: no protection. The output computed at t_k is applied from t_{k+delay}.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace hwcheck {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------------
// Motor

struct MotorParams {
  double K = 4.9;                 ///< gain [rad/(V·s)]
  double tau = 0.085;             ///< mechanical time constant [s]
  double coulomb = 0.0;           ///< Vc, sliding friction [V]
  double static_friction = 0.0;   ///< Vs, break-away [V]; values below Vc are raised to Vc
  double offset = 0.0;            ///< constant offset [V]
  double lag = 0.0;               ///< actuator (electrical) time constant T_lag [s]; 0 = none
  double u_max = kInf;            ///< supply limit of the plant [V]
  double substep = 1e-5;          ///< integration substep (upper bound) [s]
};

/// Exact-per-substep integrator of the motor above.
class Motor {
 public:
  explicit Motor(const MotorParams& p);

  /// Holds the (unclamped) command u for dt seconds (the motor clamps it to ±u_max itself).
  void advance(double u, double dt);

  double angle() const { return theta_; }
  double speed() const { return omega_; }
  double terminal_voltage() const { return v_; }
  bool stuck() const { return stuck_; }
  /// Number of stick and break-away events so far (a measure of stick–slip activity).
  std::uint64_t stick_events() const { return stick_events_; }
  std::uint64_t breakaway_events() const { return breakaway_events_; }
  const MotorParams& params() const { return p_; }

 private:
  struct Coefficients {  // the closed form over an interval of length t
    double ea, eb;       // e^{−t/T_lag}, e^{−t/τ}
    double Ea, Eb;       // (1 − e^{−a t})/a, (1 − e^{−b t})/b
    double G, H;         // (e^{−at} − e^{−bt})/(b − a) and its integral
    double t;
  };
  Coefficients coefficients(double t) const;
  // State after t of sliding with friction direction dir (f = Vc·dir) under command u.
  void slide(const Coefficients& c, double u, int dir, double& theta, double& omega, double& v) const;
  void substep(double u, double h, const Coefficients& ch);

  MotorParams p_;
  double a_ = 0.0, b_ = 0.0;  // 1/T_lag (0 when no lag), 1/τ
  double theta_ = 0.0, omega_ = 0.0, v_ = 0.0;
  bool stuck_ = true;
  int dir_ = 0;  // sliding direction (friction sign) when not stuck
  std::uint64_t stick_events_ = 0, breakaway_events_ = 0;
  double cached_h_ = -1.0;
  Coefficients cached_{};
};

// ---------------------------------------------------------------------------------------------------
// Sensor

/// Gaussian samples from std::mt19937_64 by the Box–Muller transform (both values of a pair used).
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : engine_(seed) {}
  double operator()();

 private:
  double uniform_open();  // in (0, 1)
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

struct SensorParams {
  double noise = 0.0;            ///< σ of the additive Gaussian noise [rad]
  int counts_per_rev = 0;        ///< N; quantum 2π/N [rad]; 0 = no quantization
  std::uint64_t seed = 1;
};

class Sensor {
 public:
  explicit Sensor(const SensorParams& p) : p_(p), gauss_(p.seed) {}
  double measure(double theta);
  double quantum() const { return p_.counts_per_rev > 0 ? 2.0 * kPi / p_.counts_per_rev : 0.0; }

 private:
  SensorParams p_;
  Gaussian gauss_;
};

// ---------------------------------------------------------------------------------------------------
// Controller

enum class AntiWindup { kNone, kClamping, kBackCalculation };
enum class DerivativeOn { kMeasurement, kError };

struct Gains {
  double kp = 0.0, ki = 0.0, kd = 0.0;
  double Tf = 0.0;
  double Ts = 0.001;
  double u_max = kInf;
  AntiWindup anti_windup = AntiWindup::kClamping;
  double setpoint_weight = 1.0;
  DerivativeOn derivative_on = DerivativeOn::kMeasurement;
  double tracking_time = 0.0;  ///< 0 = default √(kd/ki) (kp/ki when kd = 0)
};

const char* to_string(AntiWindup a);
const char* to_string(DerivativeOn d);

class Pid {
 public:
  explicit Pid(const Gains& g);
  double update(double r, double y);
  double integral() const { return i_; }

 private:
  double clamp(double v) const;
  Gains g_;
  double tt_ = 0.0;
  double i_ = 0.0, d_ = 0.0, s_prev_ = 0.0;
  bool first_ = true;
};

// ---------------------------------------------------------------------------------------------------
// Experiments

struct Trace {
  std::vector<double> t;       ///< sample instants t_k [s]
  std::vector<double> r;       ///< reference r_k
  std::vector<double> y;       ///< measurement y_k (noisy, quantized)
  std::vector<double> theta;   ///< true shaft angle θ(t_k)
  std::vector<double> u;       ///< controller output u_k computed at t_k (or the open-loop command)
  std::uint64_t stick_events = 0, breakaway_events = 0;
};

struct LoopSetup {
  MotorParams motor;
  SensorParams sensor;
  int delay_samples = 0;  ///< u_k applied from t_{k+delay}; before that the motor gets 0 V
};

/// Closed loop: samples k = 0..n−1 at t_k = k·Ts, n = round(duration/Ts) + 1.
Trace run_closed_loop(const LoopSetup& setup, const Gains& gains,
                      const std::function<double(double)>& reference, double duration);

/// Open loop: the command `voltage(t_k)` is held over [t_k, t_{k+1}); y_k measured at t_k.
Trace run_open_loop(const LoopSetup& setup, double Ts, const std::function<double(double)>& voltage,
                    double duration);

// ---------------------------------------------------------------------------------------------------
// Figures

/// stepinfo-style figures of a step from y_init = y[0] at t[0] towards the final reference.
struct StepFigures {
  double y_final = 0.0;            ///< mean of the last 5 % of the samples
  double overshoot_percent = 0.0;  ///< 100·max(0, (peak − y_final)·sign Δ)/|Δ|
  double settling_time = kInf;     ///< first time after which |y − y_final| ≤ band·|Δ| for good
  double steady_state_error = 0.0; ///< r_final − y_final
  double peak = 0.0;
};
StepFigures step_figures(const std::vector<double>& t, const std::vector<double>& y, double r_final,
                         std::size_t begin, std::size_t end, double band = 0.02);

struct StandstillFigures {
  double u_mean = 0.0, u_std = 0.0;
  double total_variation_rate = 0.0;  ///< Σ|u_k − u_{k−1}| / duration [V/s]
  double rail_fraction = 0.0;         ///< fraction of samples with |u| ≥ rails
  int reversals = 0;                  ///< direction changes of θ with swings ≥ threshold
  double theta_span = 0.0;            ///< max θ − min θ over the window
};
StandstillFigures standstill_figures(const Trace& tr, std::size_t begin, std::size_t end, double rails,
                                     double reversal_threshold);

/// Reversals of x with legs ≥ threshold (zigzag with hysteresis: a turning point counts once the
/// signal has retraced `threshold` from it; the first leg sets the direction and is not counted).
int count_reversals(const std::vector<double>& x, std::size_t begin, std::size_t end, double threshold);

/// Standard deviation of u over [begin, end) about its mean and about its least-squares line in t.
void std_about_mean_and_trend(const std::vector<double>& t, const std::vector<double>& u, std::size_t begin,
                              std::size_t end, double& about_mean, double& about_trend);

}  // namespace hwcheck
