// The Ceres cost functions of the shooting fit (private; includes Ceres). Their AutoDiffCostFunction
// instantiations, one per friction model, live in generated/segment_cost_<model>.cpp so that they
// compile in parallel (as Ceres' own generated/ directory does).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <ceres/ceres.h>

#include "exact_model.hpp"
#include "shooting_fit.hpp"

namespace motortune::identification {

inline double scalar(double x) { return x; }
template <typename T, int N>
double scalar(const ceres::Jet<T, N>& x) {
  return x.a;
}

/// The residuals of one shooting segment (shooting_fit.hpp): friction model F, block of
/// layout_of(F).size parameters; the input read at the problem's delay.
template <FrictionModel F>
struct SegmentResidual {
  static constexpr ParameterLayout kLayout = layout_of(F);
  const double* t;      // the segment's first sample
  const Series* series; // its input timeline (DelayedInput)
  double delay;         // [s]
  const double* y;
  const int* substeps;  // sub-steps of each interval (the plan, see plan_substeps)
  int n;
  OutputKind kind;
  Regularization reg;
  double huber;  // 0 = none
  bool exact;    // the exact Karnopp integrator (ExactIntegrator) instead of the smooth model

  template <typename T>
  T robust(const T& r) const {
    using std::sqrt;
    if (huber <= 0.0) return r;
    const double a = std::fabs(scalar(r));
    if (a <= huber) return r;
    // ρ(r²) = 2δ|r| − δ²; returning sign(r)·sqrt(ρ) makes ½Σ r̃² the Huber cost.
    const T magnitude = sqrt(T(2.0 * huber) * (r < T(0.0) ? -r : r) - T(huber * huber));
    return r < T(0.0) ? -magnitude : magnitude;
  }

  template <typename T>
  bool operator()(const T* state, const T* block, T* residual) const {
    const SmoothPlant<T> plant = smooth_plant(from_block(block, kLayout), F);
    const bool position = kind == OutputKind::kPosition;
    T theta(0.0);
    T omega = state[0];
    residual[0] = (position ? theta : omega) - T(y[0]);
    // The input u(t − delay), piecewise constant over each interval (one piece on a uniform log at a
    // delay of whole intervals).
    DelayedInput input(*series, delay, t[0]);
    auto simulate = [&](auto&& advance) {  // advance(k): over [t_{k−1}, t_k]
      for (int k = 1; k < n; ++k) {
        advance(k);
        residual[k] = (position ? theta : omega) - T(y[k]);
      }
    };
    if (exact) {
      ExactIntegrator<T> integrator(plant);
      simulate([&](int k) {
        input.over(t[k - 1], t[k], [&](double u, double h) { integrator.advance(theta, omega, u, h); });
      });
    } else {
      SmoothIntegrator<T> integrator(plant, reg);
      simulate([&](int k) {
        const double interval = t[k] - t[k - 1];
        const int count = substeps[k - 1];
        input.over(t[k - 1], t[k], [&](double u, double h) {
          // (A piece takes its share of the interval's sub-steps.)
          const int share = h == interval ? count : std::max(1, static_cast<int>(std::ceil(count * h / interval - 1e-9)));
          integrator.advance(theta, omega, u, h, share);
        });
      });
    }
    if (position) {
      T mean(0.0);
      for (int k = 0; k < n; ++k) mean += residual[k];
      mean /= T(static_cast<double>(n));
      for (int k = 0; k < n; ++k) residual[k] -= mean;
    }
    if (huber > 0.0)
      for (int k = 0; k < n; ++k) residual[k] = robust(residual[k]);
    return true;
  }
};

// Prior s·(ω0 − ω̂) on the initial velocity of a segment that starts stuck (at rest, |ω̂| below
// rest_velocity, with a drive the static friction holds), ω̂ the data's velocity estimate. There the
// true velocity is 0 and stays 0, and ω0 hardly shows in the output: a friction-braked blip whose
// size goes with ω0², a degenerate nuisance that fits noise and quantization steps (a closed loop
// rests most of the time, and a 25,000-sample log has dozens of such segment starts). Free, those
// states crept for tens of iterations of Levenberg–Marquardt; the prior holds them at the data
// (σ kStatePriorFraction × the velocity scale), and has no weight where the output determines ω0.
// (A motor at rest but driven beyond its friction starts to move at once: no prior there, its
// state is determined by the data.) The smooth stages only: the exact fit starts such segments at
// ω0 = 0, where they stay.
struct StatePrior {
  double estimate;  // ω̂ [out/s]
  double weight;    // s [s]
  template <typename T>
  bool operator()(const T* state, T* residual) const {
    residual[0] = T(weight) * (state[0] - T(estimate));
    return true;
  }
};

/// Sub-steps of each interval per series (plan_substeps).
using SubstepPlan = std::vector<std::vector<int>>;

/// Adds the residual blocks of every segment of `problem` (and the state priors) for model F.
template <FrictionModel F>
void add_segment_costs(ceres::Problem& ceres_problem, const ShootingProblem& problem, const SubstepPlan& plan,
                       double* block, std::vector<double>& omega0) {
  constexpr int kBlock = layout_of(F).size;
  for (std::size_t j = 0; j < problem.segments.size(); ++j) {
    const Segment& seg = problem.segments[j];
    const Series& s = problem.data->series[seg.series];
    const int n = static_cast<int>(seg.size());
    auto* f = new SegmentResidual<F>{&s.t[seg.begin], &s, problem.delay, &s.y[seg.begin],
                                     &plan[seg.series][seg.begin], n, problem.kind, problem.reg, problem.huber,
                                     problem.exact};
    ceres_problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<SegmentResidual<F>, ceres::DYNAMIC, 1, kBlock>(f, n), nullptr, &omega0[j],
        block);
    if (!problem.exact && problem.state_prior > 0.0 &&
        starts_held(s, seg, problem.delay, problem.rest_velocity, problem.hold_offset, problem.hold_friction))
      ceres_problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<StatePrior, 1, 1>(new StatePrior{s.omega[seg.begin], problem.state_prior}),
          nullptr, &omega0[j]);
  }
}

extern template void add_segment_costs<FrictionModel::kNone>(ceres::Problem&, const ShootingProblem&,
                                                              const SubstepPlan&, double*, std::vector<double>&);
extern template void add_segment_costs<FrictionModel::kCoulomb>(ceres::Problem&, const ShootingProblem&,
                                                                 const SubstepPlan&, double*, std::vector<double>&);
extern template void add_segment_costs<FrictionModel::kStiction>(ceres::Problem&, const ShootingProblem&,
                                                                  const SubstepPlan&, double*, std::vector<double>&);
extern template void add_segment_costs<FrictionModel::kAsymmetric>(ceres::Problem&, const ShootingProblem&,
                                                                    const SubstepPlan&, double*,
                                                                    std::vector<double>&);

}  // namespace motortune::identification
