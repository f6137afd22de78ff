// Uses every layer of the installed motortune package: design (core), simulate (core), identify
// (Ceres inside), tune (NLopt inside), JSON (io) and the report. Exits 0 only when each result is what
// the lab report and the simulation say it should be, so a package that links but misbehaves fails.
#include <cmath>
#include <cstdio>
#include <vector>

#include "motortune/design.hpp"
#include "motortune/identify.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/simulation.hpp"
#include "motortune/tune.hpp"

namespace {
int failures = 0;
void expect(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "consumer: FAILED: %s\n", what);
    ++failures;
  }
}
}  // namespace

int main() {
  using namespace motortune;
  PlantModel plant;  // the lab plant: K 4.9 rad/(V s), tau 0.085 s
  plant.K = 4.9;
  plant.tau = 0.085;
  plant.coulomb = 0.3;
  plant.static_friction = 0.3;
  plant.u_max = 12.0;

  // Lab report, PD pole placement zeta 0.6, wn 15: kp 3.903, kd 0.108.
  const PidGains pd = design_pd(plant.K, plant.tau, 0.6, 15.0);
  expect(std::fabs(pd.kp - 3.903) < 1e-3 && std::fabs(pd.kd - 0.108) < 1e-3, "design_pd lab numbers");

  // Open-loop staircase → identify: K back within 1 %.
  const Signal input = make_staircase({2.0, -3.0, 4.0, -1.5, 3.0, -4.0}, 0.5);
  SimulationOptions options;
  options.duration = 3.0;
  const Trajectory run = simulate_open_loop(plant, input, 0.001, options);
  Experiment experiment;
  experiment.source = "consumer";
  experiment.time = run.time;
  experiment.input = run.input;
  experiment.output = run.output;
  const IdentifyResult fit = identify({experiment}, IdentifyOptions{});
  expect(fit.status != IdentifyStatus::kFailed, "identify ran");
  expect(std::fabs(fit.plant.K / plant.K - 1.0) < 0.01, "identify K within 1 %");

  // Tune with a small budget: must produce finite gains and a finite cost.
  TuneSpec spec;
  spec.u_max = 12.0;
  TuneOptions tune_options;
  tune_options.max_evaluations = 60;
  tune_options.baselines = false;
  const TuneResult tuned = tune(plant, spec, tune_options);
  expect(std::isfinite(tuned.cost) && tuned.gains.kp > 0.0, "tune gave finite gains");

  // JSON round trip of the model (io layer).
  const io::ModelDocument doc = io::parse_model_json(io::dump_json(io::model_to_json(plant)), "consumer");
  expect(doc.plant.K == plant.K && doc.plant.tau == plant.tau, "model JSON round trip");

  if (failures == 0) std::printf("consumer: ok (K %.4f, tuned kp %.3g)\n", fit.plant.K, tuned.gains.kp);
  return failures == 0 ? 0 : 1;
}
