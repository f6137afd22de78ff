// Nanoseconds per closed-loop sample: discrete PID + exact Karnopp plant with Coulomb/static
// friction, saturation and a fractional input delay — the inner loop of tuning.
#include <benchmark/benchmark.h>

#include "motortune/pid.hpp"
#include "motortune/simulation.hpp"

namespace {

using namespace motortune;

PlantModel friction_plant(double delay) {
  PlantModel m;  // the lab report's K = 4.9, τ = 0.085 with friction and a 12 V limit
  m.coulomb = 0.3;
  m.static_friction = 0.45;
  m.u_max = 12.0;
  m.delay = delay;
  return m;
}

PidGains lab_pid() {
  PidGains g;  // PID pole placement ζ 0.6, ωn 15, p0 = 2 from the lab report
  g.kp = 4.528;
  g.ki = 7.806;
  g.kd = 0.1429;
  g.Tf = 0.002;
  g.Ts = 0.001;
  g.u_max = 12.0;
  return g;
}

// The lab PID on the friction plant for state.range(0) samples; `loop(plant, controller, samples)`
// drives it, and the two drivers below differ only in how.
template <typename Loop>
void closed_loop_benchmark(benchmark::State& state, double delay, Loop loop) {
  const std::int64_t samples = state.range(0);
  SimulationOptions options;
  options.duration = static_cast<double>(samples) * 0.001;
  double checksum = 0.0;
  for (auto _ : state) {
    SampledPlant plant(friction_plant(delay), 0.001, options);
    PidController controller(lab_pid());
    loop(plant, controller, samples);
    checksum += plant.state().position;
  }
  benchmark::DoNotOptimize(checksum);
  state.SetItemsProcessed(state.iterations() * samples);
  state.counters["ns_per_sample"] = benchmark::Counter(
      static_cast<double>(state.iterations() * samples), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void run_loop(benchmark::State& state, double delay) {
  closed_loop_benchmark(state, delay, [](SampledPlant& plant, PidController& controller, std::int64_t samples) {
    // A square-wave reference keeps the motor starting, stopping and reversing.
    double r = 1.0;
    std::int64_t until_switch = 500;
    for (std::int64_t k = 0; k < samples; ++k) {
      if (--until_switch == 0) {
        r = -r;
        until_switch = 500;
      }
      plant.apply(controller.update(r, plant.measure()));
    }
  });
}

// The same loop through SampledPlant::run (what CandidateEvaluator uses): the motor state stays in
// registers instead of going through the object every sample.
void run_loop_in_run(benchmark::State& state, double delay) {
  closed_loop_benchmark(state, delay, [](SampledPlant& plant, PidController& controller, std::int64_t samples) {
    plant.run(static_cast<std::size_t>(samples), [&](std::size_t k, double y) {
      const double r = (k + 1) / 500 % 2 == 0 ? 1.0 : -1.0;  // the square wave of run_loop
      return controller.update(r, y);
    });
  });
}

void BM_ClosedLoopSampleRun(benchmark::State& state) { run_loop_in_run(state, 0.0); }
void BM_ClosedLoopSampleFractionalDelayRun(benchmark::State& state) { run_loop_in_run(state, 0.0025); }

void BM_ClosedLoopSample(benchmark::State& state) { run_loop(state, 0.0); }
void BM_ClosedLoopSampleFractionalDelay(benchmark::State& state) { run_loop(state, 0.0025); }

void BM_SimulateClosedLoopTrajectory(benchmark::State& state) {
  SimulationOptions options;
  options.duration = static_cast<double>(state.range(0)) * 0.001;
  for (auto _ : state) {
    Trajectory t = simulate_closed_loop(friction_plant(0.0), lab_pid(), make_step(1.0), options);
    benchmark::DoNotOptimize(t.output.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

}  // namespace

BENCHMARK(BM_ClosedLoopSample)->Arg(10'000);
BENCHMARK(BM_ClosedLoopSampleRun)->Arg(10'000);
BENCHMARK(BM_ClosedLoopSampleFractionalDelay)->Arg(10'000);
BENCHMARK(BM_ClosedLoopSampleFractionalDelayRun)->Arg(10'000);
BENCHMARK(BM_SimulateClosedLoopTrajectory)->Arg(10'000);
BENCHMARK_MAIN();
