// motortune — closed- and open-loop simulation of the motor with its sampled controller.
//
// Timing (what a microcontroller loop does), with sample time Ts and t_k = k·Ts:
//   1. at t_k the sensor is read: y_k = Q(θ(t_k) + n_k), n_k ~ N(0, σ²) seeded, Q rounding to the
//      nearest count when counts_per_unit > 0;
//   2. the controller computes u_k from r_k = r(t_k) and y_k (open loop: u_k = input(t_k));
//   3. u_k is held until t_{k+1} (zero-order hold) and reaches the motor `delay` seconds later,
//      saturated to ±u_max of the plant; the load disturbance d(t) is added at its own instant.
// Delays that are not whole samples and a disturbance between samples split the hold interval, so the
// integration stays exact (KarnoppMotor). Nothing allocates after construction.
//
// Signals (references, open-loop inputs) are piecewise-constant level lists, a PRBS or a chirp,
// sampled at t_k.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <type_traits>
#include <vector>

#include "motortune/pid.hpp"
#include "motortune/plant.hpp"

namespace motortune {

/// A time signal: a reference or an open-loop input.
struct Signal {
  enum class Kind { kPiecewise, kPrbs, kChirp };
  Kind kind = Kind::kPiecewise;
  // kPiecewise: value = levels[i] for times[i] ≤ t < times[i+1]; 0 before times[0].
  std::vector<double> times;   ///< switching instants, strictly increasing [s]
  std::vector<double> levels;  ///< value from each instant on [in or out]
  // kPrbs: ±amplitude, one bit per bit_period from start_time, maximal-length LFSR of `order` bits.
  // kChirp: amplitude·sin(2π(f0·τ + (f1 − f0)·τ²/(2·sweep_time))), τ = t − start_time ∈ [0, sweep_time].
  double amplitude = 1.0;      ///< PRBS/chirp amplitude [in or out]
  double bias = 0.0;           ///< constant added to PRBS/chirp [in or out]
  double start_time = 0.0;     ///< PRBS/chirp start [s]; 0 before it
  double bit_period = 0.05;    ///< PRBS bit length [s]
  int order = 7;               ///< PRBS register length (2..20): period 2^order − 1 bits
  std::uint64_t seed = 1;      ///< PRBS initial register state (non-zero after masking)
  double f0 = 0.1;             ///< chirp start frequency [Hz]
  double f1 = 10.0;            ///< chirp end frequency [Hz]
  double sweep_time = 10.0;    ///< chirp sweep duration [s]
  std::vector<std::int8_t> bits;  ///< PRBS bit sequence (filled by make_prbs)

  /// Value at time t.
  double at(double t) const;
};

/// A step of `amplitude` at `time`.
Signal make_step(double amplitude, double time = 0.0);
/// Levels held for `hold` seconds each, the first from `start_time`. Throws InvalidArgument.
Signal make_staircase(const std::vector<double>& levels, double hold, double start_time = 0.0);
/// PRBS (maximal-length LFSR). Throws InvalidArgument for order outside 2..31 or bit_period ≤ 0.
Signal make_prbs(double amplitude, double bit_period, int order, std::uint64_t seed,
                 double start_time = 0.0, double bias = 0.0);
/// Linear chirp f0 → f1 over sweep_time. Throws InvalidArgument for non-positive frequencies or time.
Signal make_chirp(double amplitude, double f0, double f1, double sweep_time, double start_time = 0.0,
                  double bias = 0.0);

/// A load-disturbance step, in input-equivalent units.
struct LoadStep {
  double time = std::numeric_limits<double>::infinity();  ///< instant of the step [s]; ∞ = none
  double amplitude = 0.0;                                  ///< size [in]
};

/// Sensor model.
struct Measurement {
  double noise_stddev = 0.0;     ///< σ of additive white Gaussian noise [out]
  double counts_per_unit = 0.0;  ///< quantization [counts/out]; 0 = use the plant model's value
  std::uint64_t seed = 1;        ///< noise seed: the same seed gives the same noise on every platform
};

struct SimulationOptions {
  double duration = 2.0;       ///< simulated time [s]; samples t_k = k·Ts for t_k < duration (+ t = duration)
  LoadStep disturbance;        ///< optional load step
  Measurement measurement;     ///< sensor noise and quantization
  MotorState initial;          ///< initial position and velocity
};

/// Sampled result. `input` is the controller's (or profile's) output u_k as a log would record it.
struct Trajectory {
  std::vector<double> time;       ///< t_k [s]
  std::vector<double> reference;  ///< r_k [out] (open loop: 0)
  std::vector<double> input;      ///< u_k [in]
  std::vector<double> output;     ///< measured y_k [out]
  std::vector<double> velocity;   ///< true ω(t_k) [out/s]
  std::vector<double> position;   ///< true θ(t_k), before the sensor [out]
  std::size_t size() const { return time.size(); }
};

/// Gaussian noise from std::mt19937_64 (whose output the C++ standard fixes) by Box–Muller, so a seed
/// reproduces the same sequence with any standard library.
class NormalNoise {
 public:
  explicit NormalNoise(std::uint64_t seed) : engine_(seed) {}
  double next();  ///< one N(0, 1) sample
  double uniform();  ///< one U(0, 1) sample (never exactly 0)

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// The motor, its sensor and its input path, advanced one controller sample at a time.
/// Use it directly for online evaluation (tuning) without storing a trajectory. The delay line holds
/// min(delay, options.duration) of commands: a delay longer than the run is exact for the
/// options.duration it was built for (the motor never sees a command), not beyond.
class SampledPlant {
 public:
  SampledPlant(const PlantModel& model, double Ts, const SimulationOptions& options);

  /// Measurement y_k at the current sample instant (noise and quantization applied).
  double measure();
  /// Holds u_k over [t_k, t_{k+1}) (after the input delay) and advances to t_{k+1}.
  void apply(double u);
  /// The closed loop for up to n samples from the current one: y = measure(), u = controller(i, y),
  /// apply(u), i = 0 … n−1 counted from the call. A controller callable as controller(i, y, θ) is also
  /// given the true shaft angle θ(t_k) (figures of the motor, not of its sensor). The controller
  /// returns NaN to stop; that sample is not applied. Returns the number of samples applied. Same results as the three calls, but in the
  /// common case (no delay, noise or pending disturbance) the motor state stays in registers for the
  /// whole run instead of going through the object's memory every sample.
  template <typename Controller>
  std::size_t run(std::size_t n, Controller&& controller);

  double time() const { return static_cast<double>(k_) * Ts_; }  ///< t_k [s]
  std::int64_t sample_index() const { return k_; }
  const MotorState& state() const { return x_; }

  /// The sensor's rounding: to the nearest integer, ties to even (std::nearbyint in the default
  /// rounding mode), without a library call. For code that applies the sensor itself (tuning).
  static double nearest_integer(double v);

 private:
  void hold(double u_delayed, const KarnoppMotor::Hold& h);  // one sub-interval
  void hold_across_disturbance(double drive, double start, const KarnoppMotor::Hold& h);  // the rare case
  void apply_delayed(double u);  // apply() with an input delay or a pending disturbance
  template <bool kSplit, typename Controller>
  std::size_t run_locally(std::size_t i, std::size_t n, Controller& controller);  // run() with a delay
  double add_noise(double y);    // y + σ·n_k

  PlantModel model_;
  KarnoppMotor motor_;
  double Ts_;
  SimulationOptions options_;
  double counts_per_unit_;
  std::vector<double> history_;  // delay line of commanded inputs (ring buffer, sized at construction)
  std::size_t delay_samples_ = 0;  // whole samples of input delay, n
  std::size_t head_ = 0;         // slot of u_{k−n}
  double frac_ = 0.0;            // fractional part of the delay [s]
  KarnoppMotor::Hold full_, first_, second_;  // the whole interval and the two parts of a split one
  MotorState x_;
  std::int64_t k_ = 0;
  double time_within_ = 0.0;     // position inside the current sample interval [s]
  double load_minus_offset_ = 0.0;  // d − offset currently acting [in]
  bool disturbance_pending_ = false;  // the load step is still to come
  bool direct_ = false;          // no delay and no pending disturbance: u_k acts over the whole interval
  bool noisy_ = false;           // noise_stddev > 0
  std::optional<NormalNoise> noise_;  // seeded only when noisy_ (seeding mt19937_64 costs ~3k instructions)
};

// The per-sample methods are inline: they are the inner loop of tuning, called from other translation
// units, and a call per sample would move the state through memory on the loop's critical path. The
// common case (no delay, no pending disturbance, no noise) contains no call at all, so the compiler
// can keep the loop's state in registers.
inline double SampledPlant::nearest_integer(double v) {
  // Baseline x86-64 has no rounding instruction, and nearbyint() is a call. Adding and subtracting
  // 1.5·2^52 rounds to the nearest integer (ties to even) in the default rounding mode, exactly as
  // nearbyint does; |v| ≥ 2^51 is left to the library. copysign keeps nearbyint's −0 for v ∈ (−0.5, 0).
  constexpr double kShift = 6755399441055744.0;  // 1.5·2^52
  if (!(std::fabs(v) < 2251799813685248.0)) [[unlikely]] return std::nearbyint(v);  // 2^51
  return std::copysign((v + kShift) - kShift, v);
}

inline double SampledPlant::measure() {
  double y = x_.position;
  if (noisy_) [[unlikely]] y = add_noise(y);
  if (counts_per_unit_ > 0.0) y = nearest_integer(y * counts_per_unit_) / counts_per_unit_;
  return y;
}

inline void SampledPlant::hold(double u_delayed, const KarnoppMotor::Hold& h) {
  const double start = time_within_;
  time_within_ = start + h.length;
  const double drive = saturate(u_delayed, model_.u_max);
  if (disturbance_pending_) {
    hold_across_disturbance(drive, start, h);
    return;
  }
  x_ = motor_.advance(x_, drive, load_minus_offset_, h);
}

inline void SampledPlant::apply_delayed(double u) {
  // Ring buffer of n + 2 commands: head_ holds u_k, head_ − n holds u_{k−n}, head_ − n − 1 u_{k−n−1}.
  // Indices wrap by comparison: an integer division per sample would cost more than the plant.
  const std::size_t size = history_.size();
  const std::size_t n = delay_samples_;
  history_[head_] = u;
  const std::size_t current = head_ >= n ? head_ - n : head_ + size - n;
  time_within_ = 0.0;
  if (frac_ == 0.0) {
    hold(n == 0 ? u : history_[current], full_);
  } else {
    hold(history_[current == 0 ? size - 1 : current - 1], first_);
    hold(n == 0 ? u : history_[current], second_);
  }
  if (++head_ == size) head_ = 0;
  ++k_;
  // Once the load step has acted, an undelayed plant continues on the direct path.
  direct_ = n == 0 && frac_ == 0.0 && !disturbance_pending_;
}

inline void SampledPlant::apply(double u) {
  if (direct_) [[likely]] {
    x_ = motor_.advance(x_, saturate(u, model_.u_max), load_minus_offset_, full_);
    ++k_;
    return;
  }
  apply_delayed(u);
}

namespace detail {
// controller(i, y, θ) when the controller takes the true angle, controller(i, y) otherwise.
template <typename Controller>
inline double call_controller(Controller& controller, std::size_t i, double y, double position) {
  if constexpr (std::is_invocable_v<Controller&, std::size_t, double, double>)
    return controller(i, y, position);
  else
    return controller(i, y);
}
}  // namespace detail

template <typename Controller>
std::size_t SampledPlant::run(std::size_t n, Controller&& controller) {
  std::size_t i = 0;
  for (; i < n && (noisy_ || disturbance_pending_); ++i) {
    const double u = detail::call_controller(controller, i, measure(), x_.position);
    if (std::isnan(u)) return i;
    apply(u);
  }
  if (i == n) return n;
  // The input path is fixed from here on: one loop per kind, chosen once.
  if (frac_ > 0.0) return run_locally<true>(i, n, controller);
  if (delay_samples_ > 0) return run_locally<false>(i, n, controller);
  const KarnoppMotor motor = motor_;
  const KarnoppMotor::BiasedHold h = motor.biased(full_, load_minus_offset_);
  const double u_max = model_.u_max;
  const double counts_per_unit = counts_per_unit_;
  MotorState x = x_;
  const std::size_t start = i;
  for (; i < n; ++i) {
    double y = x.position;  // measure(), without noise
    if (counts_per_unit > 0.0) y = nearest_integer(y * counts_per_unit) / counts_per_unit;
    const double u = detail::call_controller(controller, i, y, x.position);
    if (std::isnan(u)) break;
    x = motor.advance(x, saturate(u, u_max), h);  // apply(), direct path
  }
  x_ = x;
  k_ += static_cast<std::int64_t>(i - start);
  return i;
}

template <bool kSplit, typename Controller>
std::size_t SampledPlant::run_locally(std::size_t i, std::size_t n, Controller& controller) {
  // apply_delayed() with the state in locals: a whole-sample delay (kSplit = false) or a fractional
  // one that splits each interval in two (kSplit).
  const KarnoppMotor motor = motor_;
  const KarnoppMotor::BiasedHold full = motor.biased(full_, load_minus_offset_);
  const KarnoppMotor::BiasedHold first = kSplit ? motor.biased(first_, load_minus_offset_) : full;
  const KarnoppMotor::BiasedHold second = kSplit ? motor.biased(second_, load_minus_offset_) : full;
  const double u_max = model_.u_max;
  const double counts_per_unit = counts_per_unit_;
  double* const history = history_.data();
  const std::size_t size = history_.size();
  const std::size_t delay = delay_samples_;
  std::size_t head = head_;
  MotorState x = x_;
  const std::size_t start = i;
  for (; i < n; ++i) {
    double y = x.position;
    if (counts_per_unit > 0.0) y = nearest_integer(y * counts_per_unit) / counts_per_unit;
    const double u = detail::call_controller(controller, i, y, x.position);
    if (std::isnan(u)) break;
    history[head] = u;
    const std::size_t current = head >= delay ? head - delay : head + size - delay;
    const double now = delay == 0 ? u : history[current];
    if constexpr (kSplit) {
      x = motor.advance(x, saturate(history[current == 0 ? size - 1 : current - 1], u_max), first);
      x = motor.advance(x, saturate(now, u_max), second);
    } else {
      x = motor.advance(x, saturate(now, u_max), full);
    }
    if (++head == size) head = 0;
  }
  x_ = x;
  head_ = head;
  k_ += static_cast<std::int64_t>(i - start);
  return i;
}

/// Closed-loop run of `gains` on `model` tracking `reference`. The sample time is gains.Ts.
/// Throws InvalidArgument for an invalid model, gains or options.
Trajectory simulate_closed_loop(const PlantModel& model, const PidGains& gains, const Signal& reference,
                                const SimulationOptions& options);

/// Open-loop run of `input` on `model`, sampled every Ts seconds.
Trajectory simulate_open_loop(const PlantModel& model, const Signal& input, double Ts,
                              const SimulationOptions& options);

}  // namespace motortune
