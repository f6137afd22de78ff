// Ground truth for the tuner: the same cost on a dense log-grid over the tuner's bounds, then a
// multi-start Nelder–Mead polish (written here, independent of NLopt) from the best grid points.
// Prints the tuner's cost, the ground truth and their relative gap for each problem.
//
//   tune_optimality [grid points per axis = 40] [starts = 12] [algorithm = the tuner's default]
//                   [seeds = 1]   (the tuner is run with seeds 1..seeds; the worst gap is reported)
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "motortune/tune.hpp"

namespace {

using namespace motortune;
using Point = std::array<double, 3>;  // log10 kp, ki, kd

struct Problem {
  const char* name;
  PlantModel plant;
  TuneSpec spec;
};

struct Cost {
  CandidateEvaluator evaluator;
  TuneSpec spec;
  PlantModel plant;
  const double* lower;
  const double* upper;
  long evaluations = 0;
  double operator()(const Point& x) {
    Point y;
    for (int i = 0; i < 3; ++i) y[static_cast<std::size_t>(i)] = std::clamp(x[static_cast<std::size_t>(i)], lower[i], upper[i]);
    ++evaluations;
    const PidGains g = make_controller(spec, plant, std::pow(10.0, y[0]), std::pow(10.0, y[1]), std::pow(10.0, y[2]), spec.Tf);
    return score(spec, evaluator.evaluate(g), nullptr).cost;
  }
};

// Nelder–Mead with restarts inside the box (coordinates clamped by the cost).
std::pair<Point, double> nelder_mead(Cost& f, Point x0, double step, int max_evaluations) {
  std::array<Point, 4> s;
  std::array<double, 4> v;
  s[0] = x0;
  for (int i = 0; i < 3; ++i) {
    s[static_cast<std::size_t>(i + 1)] = x0;
    s[static_cast<std::size_t>(i + 1)][static_cast<std::size_t>(i)] += step;
  }
  for (std::size_t i = 0; i < 4; ++i) v[i] = f(s[i]);
  const long start = f.evaluations;
  while (f.evaluations - start < max_evaluations) {
    std::array<std::size_t, 4> order = {0, 1, 2, 3};
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
    const std::size_t best = order[0], worst = order[3], second = order[2];
    double size = 0.0;
    for (std::size_t i = 0; i < 4; ++i)
      for (std::size_t d = 0; d < 3; ++d) size = std::max(size, std::fabs(s[i][d] - s[best][d]));
    if (size < 1e-7) break;
    Point centroid{0, 0, 0};
    for (std::size_t i = 0; i < 4; ++i)
      if (i != worst)
        for (std::size_t d = 0; d < 3; ++d) centroid[d] += s[i][d] / 3.0;
    auto along = [&](double t) {
      Point p;
      for (std::size_t d = 0; d < 3; ++d) p[d] = centroid[d] + t * (s[worst][d] - centroid[d]);
      return p;
    };
    const Point reflected = along(-1.0);
    const double fr = f(reflected);
    if (fr < v[best]) {
      const Point expanded = along(-2.0);
      const double fe = f(expanded);
      if (fe < fr) { s[worst] = expanded; v[worst] = fe; } else { s[worst] = reflected; v[worst] = fr; }
    } else if (fr < v[second]) {
      s[worst] = reflected;
      v[worst] = fr;
    } else {
      const Point contracted = along(fr < v[worst] ? -0.5 : 0.5);
      const double fc = f(contracted);
      if (fc < std::min(fr, v[worst])) {
        s[worst] = contracted;
        v[worst] = fc;
      } else {
        for (std::size_t i = 0; i < 4; ++i) {
          if (i == best) continue;
          for (std::size_t d = 0; d < 3; ++d) s[i][d] = s[best][d] + 0.5 * (s[i][d] - s[best][d]);
          v[i] = f(s[i]);
        }
      }
    }
  }
  const std::size_t best = static_cast<std::size_t>(std::min_element(v.begin(), v.end()) - v.begin());
  return {s[best], v[best]};
}

PlantModel lab_plant() {
  PlantModel p;  // lab report K, τ; 12 V supply; 0.3 V Coulomb friction
  p.K = 4.9;
  p.tau = 0.085;
  p.coulomb = 0.3;
  p.static_friction = 0.3;
  p.u_max = 12.0;
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  const int grid = argc > 1 ? std::atoi(argv[1]) : 40;
  const int starts = argc > 2 ? std::atoi(argv[2]) : 12;
  TuneOptions options;
  if (argc > 3) options.algorithm = argv[3];
  const int seeds = argc > 4 ? std::atoi(argv[4]) : 1;
  std::vector<Problem> problems;
  {
    TuneSpec s;  // the lab spec
    s.max_overshoot = 3.0;
    s.max_settling_time = 0.2;
    s.max_steady_state_error = 0.01;
    problems.push_back({"lab spec (os 3 %, ts 0.2 s, sse 0.01 rad)", lab_plant(), s});
  }
  problems.push_back({"defaults (os 5 %, ts 5 tau, sse 1 %)", lab_plant(), TuneSpec{}});
  {
    PlantModel p = lab_plant();
    p.static_friction = 0.5;  // stick–slip possible
    p.delay = 0.003;
    TuneSpec s;
    s.max_overshoot = 2.0;
    s.max_settling_time = 0.3;
    s.weight_itae = 1.0;
    s.weight_effort = 0.01;
    problems.push_back({"static 0.5 V, 3 ms delay, IAE+ITAE+effort", p, s});
  }
  std::printf("grid %d^3, %d polish starts; tuner: %s + %s, %d evaluations, seeds 1..%d\n", grid, starts,
              options.algorithm.c_str(), options.local_algorithm.c_str(), options.max_evaluations, seeds);
  bool all_within = true;
  for (const Problem& pr : problems) {
    // The tuner over several seeds; the worst run is the one compared.
    TuneResult tuned;
    double tune_ms = 0.0;
    for (int seed = 1; seed <= seeds; ++seed) {
      options.seed = static_cast<std::uint64_t>(seed);
      const auto t0 = std::chrono::steady_clock::now();
      TuneResult run = tune(pr.plant, pr.spec, options);
      const auto t1 = std::chrono::steady_clock::now();
      tune_ms = std::max(tune_ms, std::chrono::duration<double, std::milli>(t1 - t0).count());
      if (seed == 1 || run.cost > tuned.cost) tuned = run;
    }
    Cost f{CandidateEvaluator(pr.plant, tuned.spec), tuned.spec, pr.plant, tuned.lower, tuned.upper};
    std::vector<std::pair<double, Point>> samples;
    samples.reserve(static_cast<std::size_t>(grid) * grid * grid);
    for (int i = 0; i < grid; ++i)
      for (int j = 0; j < grid; ++j)
        for (int k = 0; k < grid; ++k) {
          const Point x = {tuned.lower[0] + (tuned.upper[0] - tuned.lower[0]) * i / (grid - 1),
                           tuned.lower[1] + (tuned.upper[1] - tuned.lower[1]) * j / (grid - 1),
                           tuned.lower[2] + (tuned.upper[2] - tuned.lower[2]) * k / (grid - 1)};
          samples.push_back({f(x), x});
        }
    std::sort(samples.begin(), samples.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    const double grid_best = samples.front().first;
    const double cell = (tuned.upper[0] - tuned.lower[0]) / (grid - 1);
    double truth = grid_best;
    Point truth_x = samples.front().second;
    for (int s = 0; s < starts && s < static_cast<int>(samples.size()); ++s) {
      for (double step : {cell, 0.1 * cell}) {
        const auto [x, v] = nelder_mead(f, samples[static_cast<std::size_t>(s)].second, step, 3000);
        if (v < truth) {
          truth = v;
          truth_x = x;
        }
      }
    }
    // Polish the tuner's own answer too: the truth is the best found by any route.
    {
      const Point xt = {std::log10(tuned.gains.kp), std::log10(tuned.gains.ki), std::log10(tuned.gains.kd)};
      const auto [x, v] = nelder_mead(f, xt, 0.1 * cell, 3000);
      if (v < truth) {
        truth = v;
        truth_x = x;
      }
    }
    const double gap = (tuned.cost - truth) / truth;
    all_within = all_within && gap <= 0.01;
    std::printf("\n%s\n", pr.name);
    std::printf("  tuner:  worst of %d seeds: cost %.6f  kp %.5g ki %.5g kd %.5g  %s  %d evaluations, slowest %.1f ms\n", seeds, tuned.cost,
                tuned.gains.kp, tuned.gains.ki, tuned.gains.kd, tuned.satisfied ? "satisfied" : "NOT satisfied",
                tuned.evaluations, tune_ms);
    std::printf("  grid:   cost %.6f (best of %zu)\n", grid_best, samples.size());
    std::printf("  truth:  cost %.6f  kp %.5g ki %.5g kd %.5g  (%ld evaluations in all)\n", truth,
                std::pow(10.0, std::clamp(truth_x[0], tuned.lower[0], tuned.upper[0])), std::pow(10.0, std::clamp(truth_x[1], tuned.lower[1], tuned.upper[1])), std::pow(10.0, std::clamp(truth_x[2], tuned.lower[2], tuned.upper[2])), f.evaluations);
    std::printf("  gap:    %+.3f %%  %s\n", 100.0 * gap, gap <= 0.01 ? "(within 1 %)" : "(OUTSIDE 1 %)");
  }
  return all_within ? 0 : 1;
}
