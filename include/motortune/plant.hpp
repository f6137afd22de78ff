// motortune — the DC-motor plant: a first-order velocity lag behind an integrator, with friction,
// offset, input delay and saturation.
//
// Model (all quantities in the log's own units; by default input "V", output "rad", time "s"):
//
//     θ' = ω
//     τ ω' + ω = K · (u_a(t) + d(t) − offset − f(ω))
//     u_a(t) = clamp(u(t − delay), −u_max, +u_max)
//
// so that, without friction and offset, P(s) = Θ(s)/U(s) = K e^{−s·delay} / (s (τ s + 1)).
// d is a load disturbance expressed in input-equivalent units (a torque divided by the torque constant).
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
// Three integrators of this model:
//
// 1. KarnoppMotor — exact, double precision. Between velocity zero crossings and with v held constant
//    (zero-order hold) the model is linear with constant forcing, so with w = K (v − Vc s), s = sign(ω):
//        ω(t) = w + (ω0 − w) e^{−t/τ}
//        θ(t) = θ0 + w t + τ (ω0 − w)(1 − e^{−t/τ})
//    When ω0 and w have opposite signs the velocity reaches zero at t* = τ ln((w − ω0)/w); the motor is
//    stopped there exactly, the stick test above decides whether it stays at rest for the remainder of
//    the hold interval or breaks away (possibly reversing). After a breakaway w has the sign of the
//    motion, so one hold interval contains at most one crossing: the integration is exact to rounding,
//    with no step-size parameter. The exponentials of the regular hold length are precomputed (Hold).
//
// 2. smooth_advance — templated on the scalar (double or ceres::Jet) for derivative-based fitting.
//    Friction is regularized:
//        f_ε(ω) = (Vc + (Vs − Vc) e^{−(ω/ωs)²}) · tanh(ω/ε)
//    (ε: regularization velocity, ωs: Stribeck velocity), and the ODE is integrated with the
//    exponential Rosenbrock–Euler method (friction linearized at the start of each sub-step, the
//    resulting linear ODE solved exactly). It is second order and stable for any ε and step, which
//    matters because tanh(ω/ε) makes the ODE stiff for small ε. As ε → 0 (and ωs → 0) with Vs = Vc it
//    converges to the exact Coulomb solution; with Vs > Vc it reproduces break-away only approximately.
//    Its creep at rest (ω = ε·atanh(v/Vc) while |v| < Vc) is its model error.
//
// 3. ExactIntegrator — KarnoppMotor's event algorithm (detail::karnopp_interval, which KarnoppMotor
//    itself runs for stops, breakaways and reversals) templated on the scalar: no ε, no sub-steps.
//    Every decision (direction, crossing, stick) is taken on values, so with ceres::Jet the derivatives
//    are those of the branch taken; the stop instant t* carries them, and a motor at rest has ω = 0 with
//    no derivative. With Vs = Vc the trajectory is continuous and piecewise smooth in the parameters:
//    identification fits it directly (no model error). Vs − Vc acts only through the stick test and has
//    no derivative, so a stiction fit uses the smooth model.
#pragma once

#include <cassert>
#include <cmath>
#include <initializer_list>
#include <limits>

namespace motortune {

/// Identified (or assumed) parameters of the motor, in the log's own units.
struct PlantModel {
  double K = 4.9;                ///< velocity gain > 0 [out/(in·s)], e.g. rad/(V·s)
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

/// Plant parameters for the smooth (regularized) model, templated so ceres::Jet can flow through.
template <typename T>
struct SmoothPlant {
  T K;                ///< velocity gain [out/(in·s)]
  T tau;              ///< time constant [s]
  T coulomb;          ///< Coulomb friction [in]
  T static_friction;  ///< static friction [in] (≥ coulomb)
  T offset;           ///< input offset [in]
};

/// Regularization of the smooth friction model.
struct Regularization {
  double epsilon = 1e-2;           ///< tanh velocity scale ε [out/s]
  /// ωs of the static-friction bump [out/s]; 0 = no bump, the limit ωs → 0: f_ε = Vc tanh(ω/ε) and
  /// Vs is ignored (for a model with Vs = Vc it saves an exponential per step).
  double stribeck_velocity = 0.1;
};

/// Regularized friction f_ε(ω) [in] (see header). Jet-safe.
template <typename T>
T smooth_friction(const T& omega, const T& coulomb, const T& static_friction,
                  const Regularization& reg) {
  using std::exp;
  using std::tanh;
  if (!(reg.stribeck_velocity > 0.0)) return coulomb * tanh(omega / T(reg.epsilon));
  const T ratio = omega / T(reg.stribeck_velocity);
  return (coulomb + (static_friction - coulomb) * exp(-ratio * ratio)) * tanh(omega / T(reg.epsilon));
}

namespace detail {
// φ1(z) = (e^z − 1)/z and φ2(z) = (e^z − 1 − z)/z². Near z = 0 (|z| < 0.1) the Taylor series of φ2
// to z⁸ (truncation below 1e-16 relative) and φ1 = 1 + z φ2: no cancellation and no exponential.
template <typename T>
void phi12(const T& z, T& phi1, T& phi2) {
  using std::exp;
  if (z < T(0.1) && z > T(-0.1)) {
    phi2 = T(1.0 / 3628800.0);  // 1/10!
    for (const double c : {1.0 / 362880.0, 1.0 / 40320.0, 1.0 / 5040.0, 1.0 / 720.0, 1.0 / 120.0,
                           1.0 / 24.0, 1.0 / 6.0, 0.5})
      phi2 = phi2 * z + T(c);
    phi1 = T(1.0) + z * phi2;
  } else {
    const T inverse = T(1.0) / z;
    phi1 = (exp(z) - T(1.0)) * inverse;
    phi2 = (phi1 - T(1.0)) * inverse;
  }
}
}  // namespace detail

/// The smooth model's integrator over a run of hold intervals with the same plant: each interval in
/// `substeps` exponential Rosenbrock–Euler steps with u_a + d held constant (`drive`, offset not yet
/// subtracted). Jet-safe, allocation-free.
///
/// Where the motor slides (|ω| ≥ 20 ε, and |ω| ≥ 27 ωs with the bump), tanh(ω/ε) is ±1 and the bump
/// 0 in double precision, with zero derivatives: the friction is constant, the step exact, and its
/// φ1, φ2 depend only on the step length and τ. They are computed once per step length and reused,
/// so a sliding step costs a few multiply-adds — the same numbers as the general step, not an
/// approximation of it.
template <typename T>
class SmoothIntegrator {
 public:
  SmoothIntegrator(const SmoothPlant<T>& plant, const Regularization& reg)
      : plant_(plant), inverse_tau_(T(1.0) / plant.tau),
        excess_(plant.static_friction - plant.coulomb), inverse_epsilon_(1.0 / reg.epsilon),
        bump_(reg.stribeck_velocity > 0.0),
        inverse_stribeck_(bump_ ? 1.0 / reg.stribeck_velocity : 0.0) {}

  /// Advances (θ, ω) over h in `substeps` steps.
  template <typename Drive>
  void advance(T& theta, T& omega, const Drive& drive, double h, int substeps) {
    using std::exp;
    using std::tanh;
    const T v = T(drive) - plant_.offset;
    const double dt = h / substeps;
    for (int i = 0; i < substeps; ++i) {
      const T x = omega * inverse_epsilon_;
      const T ratio = bump_ ? omega * inverse_stribeck_ : T(0.0);
      T g;  // ω'
      T phi1, phi2;
      if ((x > T(kSaturated) || x < T(-kSaturated)) && (!bump_ || ratio * ratio > T(kUnderflow))) {
        const T f = x > T(0.0) ? plant_.coulomb : -plant_.coulomb;
        g = (plant_.K * (v - f) - omega) * inverse_tau_;
        if (dt != sliding_dt_) {
          detail::phi12(-inverse_tau_ * dt, sliding_phi1_, sliding_phi2_);
          sliding_dt_ = dt;
        }
        phi1 = sliding_phi1_;
        phi2 = sliding_phi2_;
      } else {
        // f and df/dω at the current velocity.
        const T th = tanh(x);
        T level = plant_.coulomb;
        T df_bump(0.0);
        if (bump_) {
          const T bump = exp(-ratio * ratio);
          level = level + excess_ * bump;
          df_bump = excess_ * bump * (T(-2.0 * inverse_stribeck_) * ratio) * th;
        }
        const T f = level * th;
        const T df = level * (T(1.0) - th * th) * inverse_epsilon_ + df_bump;
        g = (plant_.K * (v - f) - omega) * inverse_tau_;    // ω'
        const T J = -(T(1.0) + plant_.K * df) * inverse_tau_;  // ∂ω'/∂ω
        detail::phi12(J * dt, phi1, phi2);
      }
      theta = theta + omega * dt + g * (dt * dt) * phi2;
      omega = omega + g * dt * phi1;
    }
  }

 private:
  static constexpr double kSaturated = 20.0;   // tanh(x) rounds to ±1 for |x| ≥ 19.1
  static constexpr double kUnderflow = 746.0;  // exp(−x) is 0 for x > 745.2
  const SmoothPlant<T>& plant_;
  T inverse_tau_, excess_;
  double inverse_epsilon_;
  bool bump_;
  double inverse_stribeck_;
  double sliding_dt_ = -1.0;  // step length of the cached φ1, φ2 (none yet)
  T sliding_phi1_ = T(0.0), sliding_phi2_ = T(0.0);
};

/// Advances (θ, ω) of the smooth model over h with input u_a + d held constant (`drive`, offset not
/// yet subtracted), in `substeps` exponential Rosenbrock–Euler steps. Jet-safe, allocation-free.
/// (One interval; for a run of intervals SmoothIntegrator reuses its constants.)
template <typename T, typename Drive>
void smooth_advance(const SmoothPlant<T>& p, T& theta, T& omega, const Drive& drive, double h,
                    int substeps, const Regularization& reg) {
  SmoothIntegrator<T>(p, reg).advance(theta, omega, drive, h, substeps);
}

/// The exact Karnopp integrator (KarnoppMotor's algorithm) on the smooth model's parameter struct,
/// templated so ceres::Jet flows through: no regularization and no sub-steps, the velocity zero
/// located in closed form. Its derivatives are those of the branch each decision took (see
/// detail::karnopp_interval): for Coulomb friction (Vs = Vc) the trajectory is continuous in the
/// parameters and piecewise smooth; the static excess Vs − Vc only enters through stick decisions
/// and has no derivative here (fit it with the smooth model). Jet-safe, allocation-free; e^{−h/τ}
/// is computed once per distinct interval length.
template <typename T>
class ExactIntegrator {
 public:
  explicit ExactIntegrator(const SmoothPlant<T>& plant) : plant_(plant) {}

  /// Advances (θ, ω) over h with u_a + d held constant (`drive`, offset not yet subtracted).
  template <typename Drive>
  void advance(T& theta, T& omega, const Drive& drive, double h) {
    using std::exp;
    if (h != length_) {
      decay_ = exp(-T(h) / plant_.tau);
      lag_ = plant_.tau * (T(1.0) - decay_);
      length_ = h;
    }
    const T v = T(drive) - plant_.offset;
    detail::karnopp_interval(theta, omega, v, plant_.K, plant_.tau, plant_.coulomb, plant_.static_friction,
                             T(h), decay_, lag_);
  }

 private:
  const SmoothPlant<T>& plant_;
  double length_ = -1.0;  // interval length of the cached decay, lag (none yet)
  T decay_ = T(1.0), lag_ = T(0.0);
};

}  // namespace motortune
