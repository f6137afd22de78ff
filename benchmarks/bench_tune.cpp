// Tuning benchmarks. Targets: one cost evaluation of a 1,000-sample step + hold on the friction plant
// ≤ 10 µs (issue 4, the model alone: no sensor, no uncertainty set); a whole default tune — with the
// measurement path and the uncertainty set (issue 11) — ≤ 200 ms on one core.
#include <benchmark/benchmark.h>

#include "motortune/simulation.hpp"
#include "motortune/tune.hpp"

namespace {

using namespace motortune;

// The lab report's plant on its 12 V supply, with 0.3 V Coulomb friction.
PlantModel lab_plant(double static_friction = 0.3) {
  PlantModel p;
  p.K = 4.9;
  p.tau = 0.085;
  p.coulomb = 0.3;
  p.static_friction = static_friction;
  p.u_max = 12.0;
  return p;
}

TuneSpec lab_spec() {
  TuneSpec s;
  s.max_overshoot = 3.0;
  s.max_settling_time = 0.2;
  s.max_steady_state_error = 0.01;
  return s;
}

// One evaluation = step + hold of exactly 1,000 samples (horizon 0.999 s at Ts = 1 ms), the figures
// computed online, and the score.
void evaluation(benchmark::State& state, const PlantModel& plant, double kp, double ki, double kd) {
  TuneSpec spec = lab_spec();
  spec.horizon = 0.999;
  spec.unmodelled = false;
  EvaluationPath model_only;
  model_only.noise = false;
  model_only.noise_figures = false;
  CandidateEvaluator evaluator(plant, spec, model_only);
  const TuneSpec& resolved = evaluator.spec();
  const PidGains gains = make_controller(resolved, plant, kp, ki, kd, 0.0);
  for (auto _ : state) {
    const TuneMetrics m = evaluator.evaluate(gains);
    benchmark::DoNotOptimize(score(resolved, m, nullptr).cost);
  }
  state.counters["samples"] = static_cast<double>(evaluator.samples());
}

void BM_CostEvaluation1000_LabPid(benchmark::State& state) {
  evaluation(state, lab_plant(), 4.528, 7.806, 0.1429);  // lab PID p0 = 2
}
BENCHMARK(BM_CostEvaluation1000_LabPid)->Unit(benchmark::kMicrosecond);

void BM_CostEvaluation1000_SaturatingTuned(benchmark::State& state) {
  evaluation(state, lab_plant(), 204.7, 0.0068, 3.146);  // the tuned design for the lab spec
}
BENCHMARK(BM_CostEvaluation1000_SaturatingTuned)->Unit(benchmark::kMicrosecond);

void BM_CostEvaluation1000_Hunting(benchmark::State& state) {
  evaluation(state, lab_plant(1.0), 4.0, 40.0, 0.2);  // stick–slip limit cycle
}
BENCHMARK(BM_CostEvaluation1000_Hunting)->Unit(benchmark::kMicrosecond);

// Reference for the figures above: the same 1,000 samples of SampledPlant + PidController with no
// figures at all, i.e. the floor the online evaluation sits on. `loop` drives them and returns a sum
// of the outputs (kept from being optimized away).
template <typename Loop>
void bare_closed_loop(benchmark::State& state, Loop loop) {
  const PlantModel plant = lab_plant();
  const PidGains gains = make_controller(resolve_spec(lab_spec(), plant), plant, 4.528, 7.806, 0.1429, 0.0);
  SimulationOptions options;
  options.duration = 0.999;
  for (auto _ : state) {
    SampledPlant sampled(plant, gains.Ts, options);
    PidController controller(gains);
    benchmark::DoNotOptimize(loop(sampled, controller));
  }
}

void BM_BareClosedLoop1000_LabPid(benchmark::State& state) {
  bare_closed_loop(state, [](SampledPlant& sampled, PidController& controller) {
    double sum = 0.0;
    for (int k = 0; k < 1000; ++k) {
      const double y = sampled.measure();
      sampled.apply(controller.update(1.0, y));
      sum += y;
    }
    return sum;
  });
}
BENCHMARK(BM_BareClosedLoop1000_LabPid)->Unit(benchmark::kMicrosecond);

// The same through SampledPlant::run, the path CandidateEvaluator takes (state in registers).
void BM_BareClosedLoop1000Run_LabPid(benchmark::State& state) {
  bare_closed_loop(state, [](SampledPlant& sampled, PidController& controller) {
    double sum = 0.0;
    sampled.run(1000, [&](std::size_t, double y) {
      sum += y;
      return controller.update(1.0, y);
    });
    return sum;
  });
}
BENCHMARK(BM_BareClosedLoop1000Run_LabPid)->Unit(benchmark::kMicrosecond);

void whole_tune(benchmark::State& state, const TuneSpec& spec) {
  int evaluations = 0;
  bool satisfied = false;
  for (auto _ : state) {
    const TuneResult r = tune(lab_plant(), spec);
    evaluations = r.evaluations;
    satisfied = r.satisfied;
    benchmark::DoNotOptimize(r.gains.kp);
  }
  state.counters["evaluations"] = evaluations;
  state.counters["satisfied"] = satisfied ? 1.0 : 0.0;
}

// The sensor of the hardware-like lab log: 1 mrad of noise before a 4096-count ADC.
TuneSpec with_sensor(TuneSpec s) {
  s.noise_stddev = 1e-3;
  s.counts_per_unit = 4096.0 / (2.0 * 3.14159265358979);
  return s;
}

// `motortune tune model.json --u-max 12 --max-overshoot 3 --max-settling-time 0.3` on the model of the
// hardware-like log: the acceptance spec of issue 11, every other setting default (horizon 3 s, 2
// noise realizations, the uncertainty set of 6 plants).
void BM_WholeDefaultTune(benchmark::State& state) {
  TuneSpec s;
  s.max_overshoot = 3.0;
  s.max_settling_time = 0.3;
  whole_tune(state, with_sensor(s));
}
BENCHMARK(BM_WholeDefaultTune)->Unit(benchmark::kMillisecond);

// Every default (settling limit 5τ = 0.425 s, horizon 4.25 s), with the sensor.
void BM_WholeTuneAllDefaults(benchmark::State& state) { whole_tune(state, with_sensor(TuneSpec{})); }
BENCHMARK(BM_WholeTuneAllDefaults)->Unit(benchmark::kMillisecond);

// The lab spec (settling ≤ 0.2 s, horizon 2 s), with the sensor.
void BM_WholeTuneLabSpec(benchmark::State& state) { whole_tune(state, with_sensor(lab_spec())); }
BENCHMARK(BM_WholeTuneLabSpec)->Unit(benchmark::kMillisecond);

// The model alone (no sensor, no uncertainty set): what issue 4's 53 ms figure measured.
void BM_WholeTuneModelOnly(benchmark::State& state) {
  TuneSpec s = lab_spec();
  s.unmodelled = false;
  whole_tune(state, s);
}
BENCHMARK(BM_WholeTuneModelOnly)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
