// Benchmark of identify(): a 25,000-sample closed-loop log (the lab plant with Coulomb friction and
// an offset under the lab report's PD, 1 kHz, noise and encoder quantization), default options
// (delay search included), and the same with --friction auto. Issue 3 target: ≤ 100 ms on one core.
#include <benchmark/benchmark.h>

#include "motortune/identify.hpp"
#include "motortune/simulation.hpp"

namespace {

motortune::Experiment closed_loop_log() {
  using namespace motortune;
  PlantModel truth;
  truth.K = 4.9;
  truth.tau = 0.085;
  truth.coulomb = truth.static_friction = 0.4;
  truth.offset = 0.1;
  PidGains pd;  // lab report PD, ζ 0.8, ωn 10
  pd.kp = 1.735;
  pd.kd = 0.0735;
  pd.Tf = 0.005;
  pd.Ts = 0.001;
  std::vector<double> levels;
  for (int i = 0; i < 25; ++i) levels.push_back((i % 2 ? -1.0 : 1.0) * (0.5 + 0.25 * (i % 7)));
  SimulationOptions options;
  options.duration = 24.999;  // 25,000 samples
  options.measurement.noise_stddev = 1e-3;
  options.measurement.counts_per_unit = 8192.0 / (2.0 * 3.14159265358979323846);
  options.measurement.seed = 7;
  const Trajectory tr = simulate_closed_loop(truth, pd, make_staircase(levels, 1.0), options);
  Experiment e;
  e.source = "bench";
  e.time = tr.time;
  e.input = tr.input;
  e.output = tr.output;
  return e;
}

void BM_IdentifyClosedLoop25k(benchmark::State& state) {
  const std::vector<motortune::Experiment> experiments = {closed_loop_log()};
  const motortune::IdentifyResult check = motortune::identify(experiments, {});
  for (auto _ : state) {
    motortune::IdentifyResult r = motortune::identify(experiments, {});
    benchmark::DoNotOptimize(r.plant.K);
  }
  state.counters["samples"] = static_cast<double>(experiments.front().time.size());
  state.counters["K_error_percent"] = 100.0 * (check.plant.K / 4.9 - 1.0);
  state.counters["solver_iterations"] = check.iterations;
}
BENCHMARK(BM_IdentifyClosedLoop25k)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The CLI's default, --friction auto: none, Coulomb and stiction fitted and compared (model_choice.hpp).
void BM_IdentifyClosedLoop25kAutoFriction(benchmark::State& state) {
  const std::vector<motortune::Experiment> experiments = {closed_loop_log()};
  motortune::IdentifyOptions options;
  options.friction = motortune::FrictionModel::kAuto;
  const motortune::IdentifyResult check = motortune::identify(experiments, options);
  for (auto _ : state) {
    motortune::IdentifyResult r = motortune::identify(experiments, options);
    benchmark::DoNotOptimize(r.plant.K);
  }
  state.counters["K_error_percent"] = 100.0 * (check.plant.K / 4.9 - 1.0);
  state.counters["chosen_coulomb"] = check.friction == motortune::FrictionModel::kCoulomb ? 1.0 : 0.0;
}
BENCHMARK(BM_IdentifyClosedLoop25kAutoFriction)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
