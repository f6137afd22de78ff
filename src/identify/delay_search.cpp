// Identification stages "problem" and "delay search with the coarse fit" (delay_search.hpp).
#include "delay_search.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace motortune::identification {
namespace {

constexpr double kEpsilonFraction = 5e-4;    // ε = this × velocity scale (Monte Carlo: bias < 0.2σ)
constexpr double kSubstepFraction = 0.1;     // integrator sub-step ≤ this × τ̂
constexpr double kGainFloor = 1e-6;          // K ≥ this × the initial guess's K (> 0, see plant.hpp)
constexpr double kRestFraction = 0.05;       // |ω̂| below this × velocity scale: at rest
constexpr double kStatePriorFraction = 0.01; // σ of the rest-start state prior, × velocity scale
constexpr std::size_t kCoarseSamples = 6000; // the coarse stage and delay search fit about this many
constexpr double kCoarseEpsilon = 3.0;       // ε multiplier of the coarse (delay-search) stage
constexpr int kProbeIterations = 3;          // warm iterations that judge a delay candidate
// A shorter delay is preferred while its cost is at most this fraction above the lowest: on the bundled
// closed-loop logs spurious delays gained 0.08–2 % (quantized residuals, far from white), a real one
// gains far more per sample on any log that resolves it.
constexpr double kDelayPreference = 0.02;
constexpr int kFractionLevels = 3;           // the fractional delay to 1/2^this of a step

}  // namespace

double fit_horizon(const IdentifyOptions& options, double tau, double Ts) {
  return options.horizon > 0.0 ? options.horizon : std::clamp(5.0 * tau, std::max(0.2, 20.0 * Ts), 1.0);
}

ShootingProblem shooting_problem(const FitData& data, const IdentifyOptions& options, const InitialGuess& guess) {
  const double Ts = data.sample_time;
  const double velocity_scale = guess.derivatives.velocity_scale;
  ShootingProblem problem;
  problem.data = &data;
  problem.segments = data.segments;
  problem.friction = options.friction;
  problem.kind = options.output_kind;
  problem.fit_offset = options.fit_offset;
  problem.huber = options.huber_scale;
  problem.max_iterations = options.max_iterations;
  problem.delay = guess.delay;
  problem.reg.epsilon = options.epsilon > 0.0 ? options.epsilon : kEpsilonFraction * velocity_scale;
  problem.reg.stribeck_velocity = stribeck_velocity(options.friction, problem.reg.epsilon);
  problem.substep = std::max(kSubstepFraction * guess.p.tau, 0.25 * Ts);  // (a floor against a wild guess)
  problem.tau_lower = 0.05 * Ts;
  problem.gain_lower = kGainFloor * guess.p.K;
  if (options.output_kind == OutputKind::kPosition) {
    // The prior on the states of segments that start stuck (see StatePrior), scaled by the noise
    // σ̂ of the initial guess's simulated cost (an overestimate, the guess's model error counts as
    // noise: that only stiffens a prior that is meant to hold). (Velocity logs observe ω0 directly.)
    const double noise = std::sqrt(guess.cost / static_cast<double>(std::max<std::size_t>(1, data.samples())));
    problem.rest_velocity = kRestFraction * velocity_scale;
    problem.state_prior = noise / (kStatePriorFraction * velocity_scale);
    const SmoothPlant<double> held = smooth_plant(guess.p, options.friction);
    problem.hold_offset = held.offset;
    problem.hold_friction = std::max(held.coulomb, held.static_friction);
  }
  return problem;
}

std::vector<std::size_t> coarse_subset(const FitData& data, const std::vector<Segment>& segments) {
  std::size_t samples = 0;
  for (const Segment& seg : segments) samples += seg.size();
  const std::size_t stride = std::max<std::size_t>(1, (samples + kCoarseSamples / 2) / kCoarseSamples);
  std::vector<std::pair<double, std::size_t>> order;
  for (std::size_t j = 0; j < segments.size(); ++j) {
    const Segment& seg = segments[j];
    const std::vector<double>& w = data.series[seg.series].omega;
    const double mean = std::accumulate(w.begin() + static_cast<std::ptrdiff_t>(seg.begin),
                                        w.begin() + static_cast<std::ptrdiff_t>(seg.end), 0.0) /
                        static_cast<double>(seg.size());
    order.push_back({mean, j});
  }
  std::sort(order.begin(), order.end());
  // (Never empty: a log of few long segments, e.g. one of 15,001 samples at --horizon 11, once gave
  // none — and Ceres aborted on a parameter block without residuals.)
  std::vector<std::size_t> subset;
  for (std::size_t i = std::min(stride / 2, order.size() - 1); i < order.size(); i += stride)
    subset.push_back(order[i].second);
  std::sort(subset.begin(), subset.end());
  return subset;
}

namespace {

// A probe of `delay` from the current best: a few warm iterations, then a full fit when `follow` says
// the probe is worth converging.
template <typename Follow>
Fit probe(ShootingProblem& coarse, int index, double step, const Fit& from, int max_iterations, int& iterations,
          Follow follow) {
  coarse.delay = index * step;
  Fit candidate = solve(coarse, from.p, from.omega0, kProbeIterations, kCoarseTolerance, from.radius);
  iterations += candidate.iterations;
  if (candidate.termination == FitTermination::kNoConvergence && follow(candidate)) {
    Fit more = solve(coarse, candidate.p, candidate.omega0, max_iterations, kCoarseTolerance, candidate.radius);
    iterations += more.iterations;
    candidate = std::move(more);
  }
  return candidate;
}

}  // namespace

CoarseFit search_delay(const ShootingProblem& problem, const InitialGuess& guess, const DelayRange& delays,
                       int max_iterations) {
  CoarseFit out;
  out.subset = coarse_subset(*problem.data, problem.segments);
  ShootingProblem coarse = problem;
  coarse.segments.clear();
  for (std::size_t j : out.subset) coarse.segments.push_back(problem.segments[j]);
  coarse.reg.epsilon = kCoarseEpsilon * problem.reg.epsilon;
  coarse.reg.stribeck_velocity = stribeck_velocity(problem.friction, coarse.reg.epsilon);
  const double step = delay_step(*problem.data);
  coarse.delay = guess.delay;
  Fit best = solve(coarse, guess.p, initial_omega(coarse), max_iterations, kCoarseTolerance);
  int best_delay = guess.delay_index;
  int iterations = best.iterations;
  // Hill climb, up and then down from the guess's delay, while the cost falls.
  for (int direction : {+1, -1}) {
    for (int d = best_delay + direction; d >= delays.min && d <= delays.max; d += direction) {
      // (Judged on the probe; a probe that lowers the cost but has not converged is then converged.)
      Fit candidate = probe(coarse, d, step, best, max_iterations, iterations, [](const Fit&) { return false; });
      if (candidate.termination == FitTermination::kFailure || !(candidate.cost < best.cost)) break;
      if (candidate.termination == FitTermination::kNoConvergence) {
        Fit more = solve(coarse, candidate.p, candidate.omega0, max_iterations, kCoarseTolerance, candidate.radius);
        iterations += more.iterations;
        candidate = std::move(more);
      }
      best = std::move(candidate);
      best_delay = d;
    }
  }
  // Occam: a longer delay must earn its place. In closed loop the delay trades off against K and τ
  // along a nearly flat valley (the bundled PD log: cost 0.08 % lower at 9 samples than at the true 0,
  // with K 15 % low), and the climb can start anywhere in it; take the shortest delay whose converged
  // cost is within kDelayPreference of the lowest found.
  const double lowest = best.cost;
  auto within_reach = [&](const Fit& f) { return f.cost <= lowest * (1.0 + kDelayPreference); };
  bool shorter = false;
  for (int d = best_delay - 1; d >= delays.min; --d) {
    // A few warm iterations usually suffice to show the cost is within reach; only otherwise
    // converge before rejecting.
    Fit candidate = probe(coarse, d, step, best, max_iterations, iterations,
                           [&](const Fit& f) { return !within_reach(f); });
    if (candidate.termination == FitTermination::kFailure || !within_reach(candidate)) break;
    best = std::move(candidate);
    best_delay = d;
    shorter = true;
  }
  if (shorter) {  // (an accepted probe ran a few iterations only)
    coarse.delay = best_delay * step;
    Fit more = solve(coarse, best.p, best.omega0, max_iterations, kCoarseTolerance, best.radius);
    iterations += more.iterations;
    if (more.termination != FitTermination::kFailure) best = std::move(more);
  }
  // Fractional: halve the step around the whole-step delay (kFractionLevels times, down to 1/8 of a
  // step), moving while a probe lowers the cost by more than kDelayPreference — a log that resolves a
  // fraction of a row interval (a held sensor's refresh lag, a non-uniform log's delay) gains far
  // more; on a uniform log with a whole-sample delay nothing moves.
  double delay = best_delay * step;
  if (delays.max > delays.min) {
    for (int level = 1; level <= kFractionLevels; ++level) {
      const double delta = step / static_cast<double>(1 << level);
      for (double d : {delay - delta, delay + delta}) {
        if (d < delays.min * step || d > delays.max * step) continue;
        coarse.delay = d;
        Fit candidate = solve(coarse, best.p, best.omega0, max_iterations, kCoarseTolerance, best.radius);
        iterations += candidate.iterations;
        if (candidate.termination == FitTermination::kFailure ||
            !(candidate.cost < best.cost * (1.0 - kDelayPreference)))
          continue;
        best = std::move(candidate);
        delay = d;
        break;
      }
    }
  }
  out.fit = std::move(best);
  out.delay_index = best_delay;
  out.delay = delay;
  out.iterations = iterations;
  return out;
}

}  // namespace motortune::identification
