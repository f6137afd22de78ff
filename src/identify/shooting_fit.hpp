// The multiple-shooting fit (the only identification code that talks to Ceres; this header does not
// include it). A ShootingProblem names everything one Levenberg–Marquardt fit needs besides its
// starting point: the series and the segments fitted, the model, the input delay, the integrator, the
// bounds and the state prior. solve() fits parameters and segment states, fit_states() the states
// for fixed parameters, evaluate_jacobian() linearizes the residuals (covariance.hpp).
//
// Residuals of one segment: ŷ_k − y_k, ŷ simulated (smooth model, or the exact integrator when
// `exact`) from the segment's own initial state. The state block is ω0 alone: θ enters the model
// additively (θ_k = θ0 + θ̃_k, nothing feeds back from θ), so the optimal θ0 = mean(y − θ̃) is
// eliminated in closed form (variable projection) — exact, and one Jet dimension less per sample.
#pragma once

#include <string>
#include <vector>

#include "fit_data.hpp"
#include "parameters.hpp"

namespace motortune::identification {

constexpr double kCoarseTolerance = 1e-6;  // relative cost change ending the coarse stage
constexpr double kFineTolerance = 1e-8;    // … and the final stage
// Ceres' default first trust region. A fit that starts where another ended starts with that one's
// final region instead: from the default, the warm final fit of a 25,000-sample closed-loop log
// rejected 6 steps (each a full residual evaluation and inner iterations) before its first success.
constexpr double kColdRadius = 1e4;
constexpr int kCrossingSubsteps = 8;       // sub-steps per interval where the velocity may reverse

/// One fit's problem (the starting point is solve's argument).
struct ShootingProblem {
  const FitData* data = nullptr;
  std::vector<Segment> segments;        ///< the segments fitted (all, the coarse subset, a half)
  FrictionModel friction = FrictionModel::kCoulomb;
  OutputKind kind = OutputKind::kPosition;
  bool fit_offset = true;               ///< false: the offset is held at its starting value
  double huber = 0.0;                   ///< Huber scale [out]; 0 = least squares
  int max_iterations = 100;             ///< fit_states' iteration limit
  double delay = 0.0;                   ///< input delay [s]: the plant is driven by u(t − delay)
  bool exact = false;                   ///< the exact integrator (not the smooth model)
  Regularization reg;                   ///< the smooth model's ε and ωs
  double substep = 0.0;                 ///< the smooth model's longest sub-step [s]
  double tau_lower = 0.0;               ///< τ ≥ this [s]
  double gain_lower = 0.0;              ///< K ≥ this > 0 [out/(in·s)] (the plant's sign convention)
  double state_prior = 0.0;             ///< weight of the stuck segment states' prior [s] (0: none)
  double rest_velocity = 0.0;           ///< |ω̂| below which a segment starts at rest [out/s]
  double hold_offset = 0.0;             ///< offset and static friction of the initial guess: at rest
  double hold_friction = 0.0;           ///< … the motor sticks while |u − offset| ≤ this [in]
  std::size_t residuals() const {
    std::size_t n = 0;
    for (const Segment& s : segments) n += s.size();
    return n;
  }
};

/// The segment initial velocities of the data's estimate (Series::omega at each segment start).
std::vector<double> initial_omega(const ShootingProblem& problem);

/// ωs of the smooth model: only the stiction model has Vs above Vc (see docs/identify.md).
double stribeck_velocity(FrictionModel friction, double epsilon);

/// Whether the final fit (and the covariance) uses the exact integrator: all models but stiction,
/// whose static excess Vs − Vc has no derivative in the exact model.
bool exact_fit(FrictionModel friction);

enum class FitTermination { kConvergence, kNoConvergence, kFailure };

struct Fit {
  PlantParameters p;
  std::vector<double> omega0;  ///< segment initial velocities [out/s]
  double cost = 0.0;           ///< ½ Σ r² (Huber-weighted; with the state prior)
  int iterations = 0;
  FitTermination termination = FitTermination::kFailure;
  std::string message;
  double radius = kColdRadius;  ///< Levenberg–Marquardt trust region at the end, to warm-start the next fit
};

/// Fits the parameters and segment states from (p0, omega0).
Fit solve(const ShootingProblem& problem, const PlantParameters& p0, const std::vector<double>& omega0,
          int max_iterations, double function_tolerance = kFineTolerance, double initial_radius = kColdRadius);

/// Segment initial velocities that fit the data best for fixed parameters p.
std::vector<double> fit_states(const ShootingProblem& problem, const PlantParameters& p);

/// The residuals' Jacobian at (p, ω0) in compressed rows: columns first the parameter block's tangent
/// (the held offset drops out), then one per segment state; rows per segment, in order.
struct SparseJacobian {
  int num_rows = 0, num_cols = 0;
  std::vector<int> rows, cols;
  std::vector<double> values;
  std::vector<double> residuals;
  double cost = 0.0;
};
/// False when the evaluation fails or the cost is not finite.
bool evaluate_jacobian(const ShootingProblem& problem, const PlantParameters& p, const std::vector<double>& omega0,
                       SparseJacobian& out);

/// While alive, glog's process-global threshold is raised to FATAL (Ceres reports some solver failures
/// through glog; the library never prints); the caller's value is restored afterwards.
class QuietSolverLog {
 public:
  QuietSolverLog();
  ~QuietSolverLog();
  QuietSolverLog(const QuietSolverLog&) = delete;
  QuietSolverLog& operator=(const QuietSolverLog&) = delete;

 private:
  int saved_;
};

}  // namespace motortune::identification
