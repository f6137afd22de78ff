// motortune — the DC-motor plant: a first-order velocity lag behind an integrator, with friction,
// offset, input delay and saturation.
//
// Model (in the log's own units: input V, A or N·m for a voltage, current or torque drive; rad; s):
//
//     θ' = ω
//     τ ω' + ω = K · (u_a(t) + d(t) − offset − f(ω))
//     u_a(t) = clamp(u(t − delay), −u_max, +u_max)
//
// so that, without friction and offset, P(s) = Θ(s)/U(s) = K e^{−s·delay} / (s (τ s + 1)).
// K is [out/(in·s)]: rad/(V·s), rad/(A·s) or rad/(N·m·s); d is a load disturbance in input units.
// Signs: positive input drives positive velocity (K > 0, which the friction terms rely on; a motor
// wired backwards is this plant with the input or output negated); friction opposes motion.
//
// Friction, Karnopp model (Coulomb + static):
//   * sliding (ω ≠ 0):            f = Vc · sign(ω)
//   * at rest (ω = 0), with net drive v = u_a + d − offset:
//       |v| ≤ Vs  → the motor stays at rest (sticks; ω' = 0)
//       |v| >  Vs → it breaks away in the direction of v and slides (f = Vc · sign(v)).
//   with 0 ≤ Vc ≤ Vs. Vs = Vc gives pure Coulomb friction; Vc = Vs = 0 the linear plant.
//
// KarnoppMotor integrates this model exactly. Between velocity zero crossings and with v held constant
// (zero-order hold) the model is linear with constant forcing, so with w = K (v − Vc s), s = sign(ω):
//     ω(t) = w + (ω0 − w) e^{−t/τ}
//     θ(t) = θ0 + w t + τ (ω0 − w)(1 − e^{−t/τ})
// When ω0 and w have opposite signs the velocity reaches zero at t* = τ ln((w − ω0)/w); the motor is
// stopped there exactly, the stick test above decides whether it stays at rest for the remainder of
// the hold interval or breaks away (possibly reversing). After a breakaway w has the sign of the
// motion, so one hold interval contains at most one crossing: the integration is exact to rounding,
// with no step-size parameter. The exponentials of the regular hold length are precomputed (Hold).
// Its general case, detail::karnopp_interval, is templated on the scalar: identification runs the
// same algorithm with automatic derivatives (its smooth and exact integrators are private to
// src/identify, see docs/identify.md).
#pragma once

#include <cassert>
#include <cmath>
#include <initializer_list>
#include <limits>

namespace motortune {

/// Identified (or assumed) parameters of the motor, in the log's own units.
struct PlantModel {
  double K = 4.9;                ///< velocity gain > 0 [out/(in·s)], e.g. rad/(V·s), rad/(A·s), rad/(N·m·s)
  double tau = 0.085;            ///< mechanical time constant [s]
  double coulomb = 0.0;          ///< Coulomb (sliding) friction Vc ≥ 0 [in]
  double static_friction = 0.0;  ///< static (break-away) friction Vs ≥ Vc [in]; JSON key "static"
  double offset = 0.0;           ///< constant input offset subtracted from the drive [in]
  double delay = 0.0;            ///< input (transport) delay ≥ 0 [s]
  double u_max = std::numeric_limits<double>::infinity();  ///< input saturation |u_a| ≤ u_max [in]; ∞ = none
  double counts_per_unit = 0.0;  ///< measurement quantization [counts/out]; 0 = none (continuous sensor)
};

/// State of the motor.
struct MotorState {
  double position = 0.0;  ///< θ [out]
  double velocity = 0.0;  ///< ω [out/s]
};

/// Returns an empty string when `model` is physically valid, otherwise a message naming the first
/// offending parameter (used by readers and the CLI to reject bad models before simulating). Besides
/// signs and finiteness, magnitudes must stay where the arithmetic means something: K, tau and a
/// finite u_max in [1e-15, 1e15], friction, |offset| and counts_per_unit at most 1e15, delay at most
/// 1e9 s.
const char* plant_model_problem(const PlantModel& model);

/// Saturates an input to ±u_max (u_max > 0; NaN passes through).
inline double saturate(double u, double u_max) {
  // One compare and a branch, not minsd/maxsd: in a closed loop u is on the critical path, and a
  // predicted branch adds no latency to it where min/max would add theirs.
  if (std::fabs(u) > u_max) return std::copysign(u_max, u);
  return u;
}

/// Exact integrator of the Karnopp-friction motor over zero-order-hold intervals (see header).
class KarnoppMotor {
 public:
  explicit KarnoppMotor(const PlantModel& model)
      : K_(model.K), tau_(model.tau), coulomb_(model.coulomb),
        static_(model.static_friction < model.coulomb ? model.coulomb : model.static_friction) {
    assert(model.tau > 0.0);
  }

  /// Constants of a hold interval of length h, computed once per distinct length so that the
  /// regular interval costs no exp() and no division. With them a hold without a crossing is
  ///     ω(h) = e^{−h/τ} ω0 + K(1 − e^{−h/τ}) · n,    θ(h) = θ0 + τ(1 − e^{−h/τ}) ω0 + K(h − τ(1 − e^{−h/τ})) · n
  /// (n = v − Vc·s the net drive): a few multiply-adds, and the drive reaches θ through one product.
  struct Hold {
    double length = 0.0;          ///< h [s]
    double decay = 1.0;           ///< e^{−h/τ} [-]
    double lag = 0.0;             ///< τ (1 − e^{−h/τ}) [s]
    double drive_velocity = 0.0;  ///< K (1 − e^{−h/τ}) [out/(in·s)]
    double drive_position = 0.0;  ///< K (h − τ (1 − e^{−h/τ})) [out/in]
  };
  Hold hold(double h) const {
    const double decay = std::exp(-h / tau_);
    const double lag = tau_ * (1.0 - decay);
    return {h, decay, lag, K_ * (1.0 - decay), K_ * (h - lag)};
  }

  /// Advances `x` over the hold interval `h` with the net drive v = u_a + d − offset held constant.
  /// Allocation-free, no exceptions. The two regular cases are inline and branch-light: sliding with
  /// no velocity zero within the interval (the end velocity keeps its sign), and stuck with |v| ≤ Vs;
  /// everything else (a stop, a breakaway, a reversal) goes through the general integrator.
  MotorState advance(MotorState x, double v, const Hold& h) const { return advance(x, v, 0.0, h); }

  /// The same with v = drive + bias, where drive changes every interval and bias (load − offset)
  /// rarely: the drive then reaches θ and ω through one multiply-add each (the closed loop's
  /// critical path runs through it).
  MotorState advance(MotorState x, double drive, double bias, const Hold& h) const {
    if (x.velocity != 0.0) {
      const double direction = x.velocity > 0.0 ? 1.0 : -1.0;
      const double net_bias = bias - coulomb_ * direction;  // n = drive + net_bias
      const double velocity =
          (h.decay * x.velocity + h.drive_velocity * net_bias) + h.drive_velocity * drive;
      if (velocity * direction > 0.0) [[likely]] {
        x.position = (x.position + h.lag * x.velocity + h.drive_position * net_bias) +
                     h.drive_position * drive;
        x.velocity = velocity;
        return x;
      }
    } else if (std::fabs(drive + bias) <= static_) {
      return x;  // stuck for the whole interval
    }
    return advance_with_events(x, drive + bias, h);
  }

  /// A hold interval with a constant bias, and the drive-independent terms of the regular case for
  /// each sliding direction (index 0: ω > 0, 1: ω < 0), for loops where only the drive changes.
  struct BiasedHold {
    Hold hold;
    double bias = 0.0;                      ///< load − offset [in]
    double velocity_offset[2] = {0.0, 0.0};  ///< K(1 − e^{−h/τ})·(bias ∓ Vc) [out/s]
    double position_offset[2] = {0.0, 0.0};  ///< K(h − τ(1 − e^{−h/τ}))·(bias ∓ Vc) [out]
  };
  BiasedHold biased(const Hold& h, double bias) const {
    const double net_forward = bias - coulomb_ * 1.0, net_backward = bias - coulomb_ * -1.0;
    return {h, bias, {h.drive_velocity * net_forward, h.drive_velocity * net_backward},
            {h.drive_position * net_forward, h.drive_position * net_backward}};
  }
  /// advance(x, drive, b.bias, b.hold) with the offsets taken from `b`: the same result.
  MotorState advance(MotorState x, double drive, const BiasedHold& b) const {
    const Hold& h = b.hold;
    if (x.velocity != 0.0) {
      const bool forward = x.velocity > 0.0;
      const int side = forward ? 0 : 1;
      const double velocity = (h.decay * x.velocity + b.velocity_offset[side]) + h.drive_velocity * drive;
      if (forward ? velocity > 0.0 : velocity < 0.0) [[likely]] {
        x.position = (x.position + h.lag * x.velocity + b.position_offset[side]) + h.drive_position * drive;
        x.velocity = velocity;
        return x;
      }
    } else if (std::fabs(drive + b.bias) <= static_) {
      return x;
    }
    return advance_with_events(x, drive + b.bias, h);
  }

  /// Convenience overload for a one-off interval length (computes the exponential itself).
  MotorState advance(MotorState x, double v, double h) const { return advance(x, v, hold(h)); }

 private:
  // The general case: locates the velocity zero (at most one per interval, see header), applies the
  // stick test there and integrates the rest. At most 3 passes of the loop.
  MotorState advance_with_events(MotorState x, double v, const Hold& h) const;

  double K_, tau_, coulomb_, static_;
};

namespace detail {
// The exact Karnopp integration of one hold interval with net drive v (offset subtracted) held
// constant, the general case with events, templated on the scalar: KarnoppMotor's (double) and
// ExactIntegrator's (ceres::Jet). `decay` = e^{−remaining/τ}, `lag` = τ(1 − decay) on entry. Locates
// the velocity zero (at most one per interval, see header), applies the stick test there and
// integrates the rest; at most 3 passes. Every decision (sliding direction, crossing, stick) is taken
// on values, so with Jets the derivatives are those of the branch taken: the stop time
// t* = −τ ln(w/(w − ω0)) carries them, and a motor at rest has ω = 0 with no derivative (it stays
// at rest under small parameter changes).
template <typename T>
void karnopp_interval(T& position, T& velocity, const T& v, const T& K, const T& tau, const T& coulomb,
                      const T& static_friction, T remaining, T decay, T lag) {
  using std::abs;
  using std::log;
  for (int pass = 0; pass < 3; ++pass) {
    double direction;
    if (velocity == 0.0) {
      if (abs(v) <= static_friction) {  // stuck for the rest of the interval
        velocity = T(0.0);
        return;
      }
      direction = v > 0.0 ? 1.0 : -1.0;
    } else {
      direction = velocity > 0.0 ? 1.0 : -1.0;
    }
    const T w = K * (v - coulomb * direction);  // velocity the motion relaxes towards
    if (w * direction < 0.0) {
      // Decelerating towards a reversal: does ω reach zero within the interval?
      const T crossing_decay = w / (w - velocity);  // e^{−t*/τ} ∈ (0, 1)
      if (crossing_decay > decay) {
        const T t_cross = -tau * log(crossing_decay);
        position += w * t_cross + tau * (velocity - w) * (T(1.0) - crossing_decay);
        velocity = T(0.0);
        remaining -= t_cross;
        decay /= crossing_decay;  // e^{−(remaining − t*)/τ} without another exp()
        lag = tau * (T(1.0) - decay);
        continue;  // stick test at the crossing instant
      }
    }
    position += w * remaining + (velocity - w) * lag;
    velocity = w + (velocity - w) * decay;
    // Rounding may leave a velocity of the wrong sign after a grazing approach; never cross silently.
    if (velocity * direction < 0.0) velocity = T(0.0);
    return;
  }
}
}  // namespace detail

}  // namespace motortune
