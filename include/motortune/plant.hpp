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
// Signs: positive input drives positive velocity; friction opposes motion.
//
// Friction, Karnopp model (Coulomb + static):
//   * sliding (ω ≠ 0):            f = Vc · sign(ω)
//   * at rest (ω = 0), with net drive v = u_a + d − offset:
//       |v| ≤ Vs  → the motor stays at rest (sticks; ω' = 0)
//       |v| >  Vs → it breaks away in the direction of v and slides (f = Vc · sign(v)).
//   with 0 ≤ Vc ≤ Vs. Vs = Vc gives pure Coulomb friction; Vc = Vs = 0 the linear plant.
//
// Two integrators of this model:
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
#pragma once

#include <cassert>
#include <cmath>
#include <limits>

namespace motortune {

/// Identified (or assumed) parameters of the motor, in the log's own units.
struct PlantModel {
  double K = 4.9;                ///< velocity gain [out/(in·s)], e.g. rad/(V·s)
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
/// offending parameter (used by readers and the CLI to reject bad models before simulating).
const char* plant_model_problem(const PlantModel& model);

/// Saturates an input to ±u_max.
inline double saturate(double u, double u_max) {
  return u > u_max ? u_max : (u < -u_max ? -u_max : u);
}

/// Exact integrator of the Karnopp-friction motor over zero-order-hold intervals (see header).
class KarnoppMotor {
 public:
  explicit KarnoppMotor(const PlantModel& model)
      : K_(model.K), tau_(model.tau), coulomb_(model.coulomb),
        static_(model.static_friction < model.coulomb ? model.coulomb : model.static_friction) {
    assert(model.tau > 0.0);
  }

  /// Constants of a hold interval of length h, computed once per distinct length (e^{−h/τ} and
  /// τ(1 − e^{−h/τ})) so that the regular interval costs no exp().
  struct Hold {
    double length = 0.0;  ///< h [s]
    double decay = 1.0;   ///< e^{−h/τ} [-]
    double lag = 0.0;     ///< τ (1 − e^{−h/τ}) [s]
  };
  Hold hold(double h) const {
    const double decay = std::exp(-h / tau_);
    return {h, decay, tau_ * (1.0 - decay)};
  }

  /// Advances `x` over the hold interval `h` with the net drive v = u_a + d − offset held constant.
  /// Allocation-free, no exceptions; at most 3 passes of the loop.
  MotorState advance(MotorState x, double v, const Hold& h) const {
    double decay = h.decay;      // e^{−remaining/τ}
    double lag = h.lag;          // τ(1 − e^{−remaining/τ})
    double remaining = h.length;
    for (int pass = 0; pass < 3; ++pass) {
      double direction;
      if (x.velocity == 0.0) {
        if (std::fabs(v) <= static_) return x;  // stuck for the rest of the interval
        direction = v > 0.0 ? 1.0 : -1.0;
      } else {
        direction = x.velocity > 0.0 ? 1.0 : -1.0;
      }
      const double w = K_ * (v - coulomb_ * direction);  // velocity the motion relaxes towards
      if (w * direction < 0.0) {
        // Decelerating towards a reversal: does ω reach zero within the interval?
        const double crossing_decay = w / (w - x.velocity);  // e^{−t*/τ} ∈ (0, 1)
        if (crossing_decay > decay) {
          const double t_cross = -tau_ * std::log(crossing_decay);
          x.position += w * t_cross + tau_ * (x.velocity - w) * (1.0 - crossing_decay);
          x.velocity = 0.0;
          remaining -= t_cross;
          decay /= crossing_decay;  // e^{−(remaining − t*)/τ} without another exp()
          lag = tau_ * (1.0 - decay);
          continue;  // stick test at the crossing instant
        }
      }
      x.position += w * remaining + (x.velocity - w) * lag;
      x.velocity = w + (x.velocity - w) * decay;
      // Rounding may leave a velocity of the wrong sign after a grazing approach; never cross silently.
      if (x.velocity * direction < 0.0) x.velocity = 0.0;
      return x;
    }
    return x;
  }

  /// Convenience overload for a one-off interval length (computes the exponential itself).
  MotorState advance(MotorState x, double v, double h) const { return advance(x, v, hold(h)); }

 private:
  double K_, tau_, coulomb_, static_;
};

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
  double stribeck_velocity = 0.1;  ///< ωs of the static-friction bump [out/s]
};

/// Regularized friction f_ε(ω) [in] (see header). Jet-safe.
template <typename T>
T smooth_friction(const T& omega, const T& coulomb, const T& static_friction,
                  const Regularization& reg) {
  using std::exp;
  using std::tanh;
  const T ratio = omega / T(reg.stribeck_velocity);
  return (coulomb + (static_friction - coulomb) * exp(-ratio * ratio)) * tanh(omega / T(reg.epsilon));
}

namespace detail {
// φ1(z) = (e^z − 1)/z and φ2(z) = (e^z − 1 − z)/z², evaluated without cancellation near z = 0.
template <typename T>
void phi12(const T& z, T& phi1, T& phi2) {
  using std::abs;
  using std::exp;
  if (abs(z) < T(1e-4)) {
    phi1 = T(1.0) + z * (T(0.5) + z * T(1.0 / 6.0));
    phi2 = T(0.5) + z * (T(1.0 / 6.0) + z * T(1.0 / 24.0));
  } else {
    const T ez = exp(z);
    phi1 = (ez - T(1.0)) / z;
    phi2 = (ez - T(1.0) - z) / (z * z);
  }
}
}  // namespace detail

/// Advances (θ, ω) of the smooth model over h with input u_a + d held constant (`drive`, offset not
/// yet subtracted), in `substeps` exponential Rosenbrock–Euler steps. Jet-safe, allocation-free.
template <typename T, typename Drive>
void smooth_advance(const SmoothPlant<T>& p, T& theta, T& omega, const Drive& drive, double h,
                    int substeps, const Regularization& reg) {
  using std::exp;
  using std::tanh;
  const T v = T(drive) - p.offset;
  const double dt = h / substeps;
  const T eps(reg.epsilon);
  const T ws(reg.stribeck_velocity);
  for (int i = 0; i < substeps; ++i) {
    // f and df/dω at the current velocity.
    const T th = tanh(omega / eps);
    const T ratio = omega / ws;
    const T bump = exp(-ratio * ratio);
    const T level = p.coulomb + (p.static_friction - p.coulomb) * bump;
    const T f = level * th;
    const T df = level * (T(1.0) - th * th) / eps +
                 (p.static_friction - p.coulomb) * bump * (T(-2.0) * ratio / ws) * th;
    const T g = (p.K * (v - f) - omega) / p.tau;    // ω'
    const T J = -(T(1.0) + p.K * df) / p.tau;       // ∂ω'/∂ω
    T phi1, phi2;
    detail::phi12(J * T(dt), phi1, phi2);
    theta = theta + omega * T(dt) + g * T(dt * dt) * phi2;
    omega = omega + g * T(dt) * phi1;
  }
}

}  // namespace motortune
