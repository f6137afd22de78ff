// The multiple-shooting fit with Ceres (shooting_fit.hpp).
#include "shooting_fit.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <memory>

#include <ceres/ceres.h>
#include <glog/logging.h>

#include "segment_cost.hpp"

namespace motortune::identification {
namespace {

constexpr double kStribeckFactor = 10.0;  // ωs = this × ε
constexpr int kStallIterations = 10;      // a fit whose cost changed by less than
constexpr double kStallTolerance = 1e-6;  // … this (relative) over that many iterations converged
// A cost change below this × σ² (σ² ≈ 2 cost/m) ends a fit: were the remaining gain that small, no
// parameter would be more than sqrt(2 × this) ≈ 0.05 of its σ from the optimum.
constexpr double kCostResolution = 1e-3;

// Sub-steps of the interval of length h that starts at velocity ω under input u (double: decided
// on values, never differentiated). Where the velocity may reach zero within the interval (|ω| below
// what the largest acceleration covers in h), the friction switches: it is resolved with
// crossing_substeps finer steps, or the crossing lags by a step and biases τ and the friction.
int interval_substeps(const SmoothPlant<double>& plant, double omega, double u, double h, double substep,
                      const Regularization& reg, int crossing_substeps) {
  int substeps = std::max(1, static_cast<int>(std::ceil(h / substep - 1e-9)));
  const double w = std::fabs(omega);
  const double acceleration =
      (std::fabs(plant.K) * (std::fabs(u) + std::fabs(plant.offset) + std::fabs(plant.static_friction)) + w) /
      plant.tau;
  // At rest with a drive the static friction holds (|v| ≤ Vs), the motor sticks and the smooth model
  // sits at its creep equilibrium, which one step resolves: nothing to refine. (A closed loop rests
  // mostly with |v| just below Vc, where the controller left it.)
  const bool stuck = w < 10.0 * reg.epsilon && std::fabs(u - plant.offset) < plant.static_friction;
  if (w < acceleration * h && !stuck) substeps *= crossing_substeps;
  return substeps;
}

// The sub-step plan: each interval's count (interval_substeps) decided on the smooth model's
// trajectory at (p, ω0) at the start of a fit and then held while the optimizer iterates, so that the
// cost is a smooth function of the parameters (decided at every evaluation, the count switched with
// them and the cost jumped at each switch). Each fit starts from the previous one's result, so the
// final plan is decided next to the optimum.
SubstepPlan plan_substeps(const ShootingProblem& problem, const PlantParameters& p, const std::vector<double>& omega0) {
  SubstepPlan plan;
  for (const Series& s : problem.data->series) plan.emplace_back(s.t.size(), 1);
  if (problem.exact) return plan;  // (the exact integrator takes no sub-steps)
  const SmoothPlant<double> plant = smooth_plant(p, problem.friction);
  for (std::size_t j = 0; j < problem.segments.size(); ++j) {
    const Segment& seg = problem.segments[j];
    const Series& s = problem.data->series[seg.series];
    double theta = 0.0, omega = omega0[j];
    SmoothIntegrator<double> integrator(plant, problem.reg);
    std::vector<int>& counts = plan[seg.series];
    DelayedInput input(s, problem.delay, s.t[seg.begin]);
    for (std::size_t k = seg.begin; k + 1 < seg.end; ++k) {
      const double interval = s.t[k + 1] - s.t[k];
      const int count = interval_substeps(plant, omega, input.current(), interval, problem.substep, problem.reg,
                                          kCrossingSubsteps);
      counts[k] = count;
      input.over(s.t[k], s.t[k + 1], [&](double u, double h) {  // (as SegmentResidual shares them)
        const int share = h == interval ? count : std::max(1, static_cast<int>(std::ceil(count * h / interval - 1e-9)));
        integrator.advance(theta, omega, u, h, share);
      });
    }
  }
  return plan;
}

// Adds the residual blocks and the bounds; `block` (5 doubles, the layout's first used), omega0 and
// `plan` must outlive the Ceres problem.
void build(ceres::Problem& ceres_problem, const ShootingProblem& problem, const SubstepPlan& plan, double* block,
           std::vector<double>& omega0, bool parameters_constant) {
  switch (problem.friction) {
    case FrictionModel::kNone: add_segment_costs<FrictionModel::kNone>(ceres_problem, problem, plan, block, omega0); break;
    case FrictionModel::kCoulomb: add_segment_costs<FrictionModel::kCoulomb>(ceres_problem, problem, plan, block, omega0); break;
    case FrictionModel::kStiction: add_segment_costs<FrictionModel::kStiction>(ceres_problem, problem, plan, block, omega0); break;
    case FrictionModel::kAsymmetric: add_segment_costs<FrictionModel::kAsymmetric>(ceres_problem, problem, plan, block, omega0); break;
    case FrictionModel::kAuto: assert(false && "friction auto resolved before the fit"); break;
  }
  if (parameters_constant) {
    ceres_problem.SetParameterBlockConstant(block);
    return;
  }
  const ParameterLayout layout = layout_of(problem.friction);
  ceres_problem.SetParameterLowerBound(block, 0, problem.gain_lower);
  ceres_problem.SetParameterLowerBound(block, 1, problem.tau_lower);
  for (int i = 0; i < layout.size; ++i) {
    const Slot slot = layout.slots[static_cast<std::size_t>(i)];
    if (is_friction(slot)) ceres_problem.SetParameterLowerBound(block, i, 0.0);
    if (slot == Slot::kOffset && !problem.fit_offset)
      ceres_problem.SetManifold(block, new ceres::SubsetManifold(layout.size, {i}));
  }
}

ceres::Solver::Options solver_options(const ShootingProblem& problem, double* block, std::vector<double>& omega0) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_SCHUR;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (double& w : omega0) ordering->AddElementToGroup(&w, 0);  // eliminated first
  ordering->AddElementToGroup(block, 1);
  o.linear_solver_ordering = ordering;
  o.max_num_iterations = problem.max_iterations;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  // Relative cost change 1e-8 moves the parameters by ~1e-4·sqrt(N) of their σ: far below noise.
  o.function_tolerance = 1e-8;
  o.gradient_tolerance = 1e-12;
  o.parameter_tolerance = 1e-8;
  // No projected line search at the bounds: Ceres runs one on every step of a bounded problem, and
  // with the default cubic interpolation it evaluated the Jacobian at each trial point (three
  // Jacobians per iteration). The bounds still hold: every step is projected onto them.
  o.max_num_line_search_step_size_iterations = 0;
  return o;
}

FitTermination termination_of(ceres::TerminationType type) {
  switch (type) {
    case ceres::CONVERGENCE: return FitTermination::kConvergence;
    case ceres::NO_CONVERGENCE: return FitTermination::kNoConvergence;
    default: return FitTermination::kFailure;
  }
}

}  // namespace

std::vector<double> initial_omega(const ShootingProblem& problem) {
  std::vector<double> omega0;
  for (const Segment& seg : problem.segments) omega0.push_back(problem.data->series[seg.series].omega[seg.begin]);
  return omega0;
}

double stribeck_velocity(FrictionModel friction, double epsilon) {
  return friction == FrictionModel::kStiction ? kStribeckFactor * epsilon : 0.0;
}

bool exact_fit(FrictionModel friction) { return friction != FrictionModel::kStiction; }

Fit solve(const ShootingProblem& problem, const PlantParameters& p0, const std::vector<double>& omega0,
          int max_iterations, double function_tolerance, double initial_radius) {
  Fit fit;
  fit.p = p0;
  fit.omega0 = omega0;
  // Ceres CHECKs (aborts) on a parameter block no residual uses: no segments is a failed fit instead.
  if (problem.segments.empty()) {
    fit.message = "no shooting segments to fit";
    return fit;
  }
  const ParameterLayout layout = layout_of(problem.friction);
  double block[5];
  to_block(fit.p, layout, block);
  const SubstepPlan plan = plan_substeps(problem, fit.p, fit.omega0);
  ceres::Problem ceres_problem;
  build(ceres_problem, problem, plan, block, fit.omega0, false);
  ceres::Solver::Options o = solver_options(problem, block, fit.omega0);
  // Inner iterations: after each step every segment state is refitted on its own (they are
  // independent given the plant), the nonlinear part of a variable projection. Jointly, the damping
  // is common to all states, and a few whose effect is nonlinear (a stop or a reversal right after
  // the segment start) held back the step of all: 16 iterations of the final fit and 10 rejected
  // steps on a 25,000-sample closed-loop log, 3 with inner iterations, at the same optimum.
  o.use_inner_iterations = true;
  auto inner = std::make_shared<ceres::ParameterBlockOrdering>();
  for (double& w : fit.omega0) inner->AddElementToGroup(&w, 0);
  o.inner_iteration_ordering = inner;
  o.max_num_iterations = max_iterations;
  o.initial_trust_region_radius = initial_radius;
  const std::size_t rows = problem.residuals();
  o.function_tolerance =
      std::max(function_tolerance, 2.0 * kCostResolution / static_cast<double>(std::max<std::size_t>(1, rows)));
  ceres::Solver::Summary summary;
  ceres::Solve(o, &ceres_problem, &summary);
  fit.p = from_block(block, layout);
  fit.cost = summary.final_cost;
  fit.iterations = static_cast<int>(summary.num_successful_steps + summary.num_unsuccessful_steps);
  fit.termination = termination_of(summary.termination_type);
  fit.message = summary.message;
  if (!summary.iterations.empty() && summary.iterations.back().trust_region_radius > 0.0)
    fit.radius = summary.iterations.back().trust_region_radius;
  // The cost is not smooth everywhere (the sub-step count switches where the velocity may reverse),
  // so Levenberg–Marquardt can creep on at a relative change just above the tolerance for the whole
  // iteration budget (closed-loop PD round trip: 100 iterations, parameters settled to 1e-4).
  // A cost that stalled over the last kStallIterations counts as converged.
  const auto& steps = summary.iterations;
  if (fit.termination == FitTermination::kNoConvergence && steps.size() > static_cast<std::size_t>(kStallIterations)) {
    const double before = steps[steps.size() - 1 - static_cast<std::size_t>(kStallIterations)].cost;
    if (before - fit.cost <= kStallTolerance * fit.cost) {
      fit.termination = FitTermination::kConvergence;
      fit.message = "Cost stalled: relative change " + format_number((before - fit.cost) / fit.cost) +
                    " over the last " + std::to_string(kStallIterations) + " iterations (" + summary.message + ")";
    }
  }
  return fit;
}

std::vector<double> fit_states(const ShootingProblem& problem, const PlantParameters& p) {
  if (problem.segments.empty()) return {};  // (see solve)
  double block[5];
  to_block(p, layout_of(problem.friction), block);
  std::vector<double> omega0 = initial_omega(problem);
  const SubstepPlan plan = plan_substeps(problem, p, omega0);
  ceres::Problem ceres_problem;
  build(ceres_problem, problem, plan, block, omega0, true);
  ceres::Solver::Options o = solver_options(problem, block, omega0);
  ceres::Solver::Summary summary;
  ceres::Solve(o, &ceres_problem, &summary);
  return omega0;
}

bool evaluate_jacobian(const ShootingProblem& problem, const PlantParameters& p, const std::vector<double>& omega0_in,
                       SparseJacobian& out) {
  if (problem.segments.empty()) return false;  // (see solve)
  double block[5];
  to_block(p, layout_of(problem.friction), block);
  std::vector<double> omega0 = omega0_in;
  const SubstepPlan plan = plan_substeps(problem, p, omega0);
  ceres::Problem ceres_problem;
  build(ceres_problem, problem, plan, block, omega0, false);
  // From the Jacobian directly, not ceres::Covariance (it printed through SuiteSparse — "CHOLMOD
  // error" — or glog, and judged rank on the unscaled matrix).
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks.push_back(block);
  for (double& w : omega0) evaluate.parameter_blocks.push_back(&w);
  ceres::CRSMatrix jacobian;
  if (!ceres_problem.Evaluate(evaluate, &out.cost, &out.residuals, nullptr, &jacobian) || !std::isfinite(out.cost))
    return false;
  out.num_rows = jacobian.num_rows;
  out.num_cols = jacobian.num_cols;
  out.rows = std::move(jacobian.rows);
  out.cols = std::move(jacobian.cols);
  out.values = std::move(jacobian.values);
  return true;
}

QuietSolverLog::QuietSolverLog() : saved_(FLAGS_minloglevel) { FLAGS_minloglevel = std::max(saved_, 3); }
QuietSolverLog::~QuietSolverLog() { FLAGS_minloglevel = saved_; }

}  // namespace motortune::identification
