// Identification stage "final fit" (final_fit.hpp).
#include "final_fit.hpp"

#include <utility>
#include <vector>

#include "exact_model.hpp"

namespace motortune::identification {

FinalFit final_fit(const ShootingProblem& problem, const CoarseFit& coarse, int max_iterations) {
  FinalFit out;
  out.problem = problem;
  out.problem.delay = coarse.delay;
  out.problem.exact = exact_fit(problem.friction);
  out.iterations = coarse.iterations;
  Fit start = coarse.fit;
  if (coarse.subset.size() < problem.segments.size()) {
    std::vector<double> omega0 = initial_omega(out.problem);
    for (std::size_t i = 0; i < coarse.subset.size(); ++i) omega0[coarse.subset[i]] = coarse.fit.omega0[i];
    start.omega0 = std::move(omega0);
  }
  if (out.problem.exact) {
    // A segment that starts at rest with a drive its friction holds may start exactly at rest: in the
    // exact model ω0 = 0 then stays 0 (stuck, no derivative), where a small ω0 from the data's noisy
    // velocity estimate makes a friction-braked blip whose size goes with ω0² and that the optimizer
    // hardly moves (closed-loop PD Monte Carlo, 200 seeds: offset bias 0.26 σ). Which start it is,
    // the segment's exact-model cost decides: a motor still creeping to a stop is not at rest.
    const PlantModel held = exact_plant(start.p, problem.friction);
    std::vector<double> yhat;
    const FitData& data = *problem.data;
    for (std::size_t j = 0; j < out.problem.segments.size(); ++j) {
      const Segment& seg = out.problem.segments[j];
      const Series& s = data.series[seg.series];
      const double delay = out.problem.delay;
      if (start.omega0[j] == 0.0 ||
          !starts_held(s, seg, delay, problem.rest_velocity, held.offset, held.static_friction))
        continue;
      if (segment_sse(held, s, seg, delay, 0.0, problem.kind, yhat) <=
          segment_sse(held, s, seg, delay, start.omega0[j], problem.kind, yhat))
        start.omega0[j] = 0.0;
    }
  }
  // (From the smooth to the exact model the coarse fit's trust region says nothing: warm, a seed of
  // the closed-loop Monte Carlo stopped after 2 steps at K 0.2 % off, parameter tolerance reached.)
  Fit fine = solve(out.problem, start.p, start.omega0, max_iterations, kFineTolerance,
                   out.problem.exact ? kColdRadius : start.radius);
  out.iterations += fine.iterations;
  if (fine.termination != FitTermination::kFailure) {
    out.fit = std::move(fine);
  } else {
    out.failed = true;
    out.failure = fine.message;
    out.fit = std::move(start);
  }
  return out;
}

IdentifyStatus fit_status(const FinalFit& final) {
  if (final.failed) return IdentifyStatus::kFailed;
  switch (final.fit.termination) {
    case FitTermination::kConvergence: return IdentifyStatus::kConverged;
    case FitTermination::kNoConvergence: return IdentifyStatus::kNoConvergence;
    case FitTermination::kFailure: break;
  }
  return IdentifyStatus::kFailed;
}

}  // namespace motortune::identification
