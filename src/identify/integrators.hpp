// motortune — the integrators identification differentiates through (private to src/identify).
//
// Two integrators of the plant of plant.hpp, templated on the scalar (double or ceres::Jet) so that
// automatic derivatives flow through them; the simulator's own exact integrator (KarnoppMotor) stays in
// the public plant.hpp.
//
// 1. SmoothIntegrator (smooth_advance) — the smooth model. Friction is regularized:
//        f_ε(ω) = (Vc + (Vs − Vc) e^{−(ω/ωs)²}) · tanh(ω/ε)
//    (ε: regularization velocity, ωs: Stribeck velocity), and the ODE is integrated with the
//    exponential Rosenbrock–Euler method (friction linearized at the start of each sub-step, the
//    resulting linear ODE solved exactly). It is second order and stable for any ε and step, which
//    matters because tanh(ω/ε) makes the ODE stiff for small ε. As ε → 0 (and ωs → 0) with Vs = Vc it
//    converges to the exact Coulomb solution; with Vs > Vc it reproduces break-away only approximately.
//    Its creep at rest (ω = ε·atanh(v/Vc) while |v| < Vc) is its model error.
//
// 2. ExactIntegrator — KarnoppMotor's event algorithm (detail::karnopp_interval, plant.hpp)
//    templated on the scalar: no ε, no sub-steps. Every decision (direction, crossing, stick) is taken
//    on values, so with ceres::Jet the derivatives are those of the branch taken; the stop instant t*
//    carries them, and a motor at rest has ω = 0 with no derivative. With Vs = Vc the trajectory is
//    continuous and piecewise smooth in the parameters: identification fits it directly (no model
//    error). Vs − Vc acts only through the stick test and has no derivative, so a stiction fit uses the
//    smooth model.
//
// Both are allocation-free and Jet-safe (unqualified math after `using std::…`, constants as T(c)).
#pragma once

#include <cmath>

#include "motortune/plant.hpp"

namespace motortune {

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
/// The values of the last kSlots distinct keys, found by exact comparison (so a hit returns exactly
/// what make(key) would). A log's intervals take a few distinct values — a uniform grid
/// t_k = t_0 + k·h rounds its differences: 14 values on a 25,000-sample log at 1 ms, changing at 65 %
/// of the intervals — so a cache of the last length alone missed most of the time.
template <typename V, int kSlots = 8>
class RecentCache {
 public:
  /// The value of `key`, computed as make(key) on a miss (the oldest entry is replaced).
  template <typename Make>
  const V& get(double key, Make&& make) {
    for (int i = 0; i < used_; ++i)
      if (keys_[i] == key) return values_[i];
    const int slot = next_;
    next_ = (next_ + 1) % kSlots;
    if (used_ < kSlots) ++used_;
    keys_[slot] = key;
    values_[slot] = make(key);
    return values_[slot];
  }

 private:
  double keys_[kSlots] = {};
  V values_[kSlots] = {};
  int used_ = 0, next_ = 0;
};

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
        const Phi& sliding = sliding_.get(dt, [&](double length) {
          Phi out;
          detail::phi12(-inverse_tau_ * length, out.phi1, out.phi2);
          return out;
        });
        phi1 = sliding.phi1;
        phi2 = sliding.phi2;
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
  struct Phi {
    T phi1 = T(0.0), phi2 = T(0.0);
  };
  detail::RecentCache<Phi> sliding_;  // φ1, φ2 of the sliding step per step length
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
/// is computed once per distinct interval length (of the last few).
template <typename T>
class ExactIntegrator {
 public:
  explicit ExactIntegrator(const SmoothPlant<T>& plant) : plant_(plant) {}

  /// Advances (θ, ω) over h with u_a + d held constant (`drive`, offset not yet subtracted).
  template <typename Drive>
  void advance(T& theta, T& omega, const Drive& drive, double h) {
    using std::exp;
    const Decay& d = decays_.get(h, [&](double length) {
      Decay out;
      out.decay = exp(-T(length) / plant_.tau);
      out.lag = plant_.tau * (T(1.0) - out.decay);
      return out;
    });
    const T v = T(drive) - plant_.offset;
    detail::karnopp_interval(theta, omega, v, plant_.K, plant_.tau, plant_.coulomb, plant_.static_friction,
                             T(h), d.decay, d.lag);
  }

 private:
  struct Decay {
    T decay = T(1.0), lag = T(0.0);
  };
  const SmoothPlant<T>& plant_;
  detail::RecentCache<Decay> decays_;  // e^{−h/τ} and τ(1 − e^{−h/τ}) per interval length
};

}  // namespace motortune
