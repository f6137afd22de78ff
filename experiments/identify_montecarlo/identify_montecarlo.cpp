// Monte-Carlo experiment: over many noise seeds, is the identification efficient, unbiased and honest
// about its uncertainty?
//
// For each seed the lab plant (K 4.9, τ 0.085, Vc 0.4, offset 0.1) is simulated on the open-loop
// staircase with white noise and encoder quantization and identified. Per parameter it prints
//   spread      observed standard deviation of the estimates over the seeds
//   CRB         Cramér–Rao bound sqrt(diag σ²(JᵀJ)⁻¹) at the truth, σ² the noise plus quantization
//               variance (cramer_rao_stddev)
//   spread/CRB  efficiency: ≤ 1.2 required
//   bias/σ      (mean − truth) / spread: |·| < 0.2 required
//   reported/spread  mean reported stddev over the observed spread: within 20 % of 1 required
// Usage: identify_montecarlo [seeds=200] [duration_s=3] [closed]   ("closed": PD closed-loop logs)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "motortune/identify.hpp"
#include "motortune/simulation.hpp"

using namespace motortune;

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 200;
  const double duration = argc > 2 ? std::atof(argv[2]) : 3.0;
  const bool closed = argc > 3 && std::strcmp(argv[3], "closed") == 0;
  constexpr double kPi = 3.14159265358979323846;
  constexpr double kNoise = 1e-3;                           // [rad]
  constexpr double kCountsPerRad = 8192.0 / (2.0 * kPi);    // 2048-line encoder
  PlantModel truth;
  truth.K = 4.9;
  truth.tau = 0.085;
  truth.coulomb = truth.static_friction = 0.4;
  truth.offset = 0.1;
  const Signal input = make_staircase({2.0, -2.0, 4.0, -4.0, 6.0, -3.0, 1.5, -6.0, 3.0, -1.0, 5.0, -5.0}, 0.5);
  const Signal reference = make_staircase({1.0, -1.0, 2.0, 0.0, -2.0, 0.5, 3.0, -0.5}, 1.0);
  PidGains pd;  // lab report PD, ζ 0.8, ωn 10
  pd.kp = 1.735;
  pd.kd = 0.0735;
  pd.Tf = 0.005;
  pd.Ts = 0.001;
  auto log = [&](std::uint64_t seed) {
    SimulationOptions options;
    options.duration = duration;
    options.measurement.noise_stddev = kNoise;
    options.measurement.counts_per_unit = kCountsPerRad;
    options.measurement.seed = seed;
    const Trajectory tr = closed ? simulate_closed_loop(truth, pd, reference, options)
                                 : simulate_open_loop(truth, input, 0.001, options);
    Experiment e;
    e.source = "seed " + std::to_string(seed);
    e.time = tr.time;
    e.input = tr.input;
    e.output = tr.output;
    return e;
  };
  const double truth_values[4] = {truth.K, truth.tau, truth.coulomb, truth.offset};
  const char* names[4] = {"K", "tau", "coulomb", "offset"};
  IdentifyOptions options;
  options.delay_samples = 0;  // the bound is for the continuous parameters at the true delay
  std::vector<double> sum(4, 0.0), sum2(4, 0.0), reported(4, 0.0);
  int converged = 0;
  for (int s = 1; s <= seeds; ++s) {
    const IdentifyResult r = identify({log(static_cast<std::uint64_t>(s))}, options);
    converged += r.status == IdentifyStatus::kConverged;
    for (int i = 0; i < 4; ++i) {
      sum[i] += r.values[i];
      sum2[i] += r.values[i] * r.values[i];
      reported[i] += r.stddev[i];
    }
  }
  // The bound at the truth, on the first seed's input (open loop: the same for all seeds).
  const double sigma = std::hypot(kNoise, 1.0 / (kCountsPerRad * std::sqrt(12.0)));
  const std::vector<double> crb = cramer_rao_stddev(truth, {log(1)}, options, sigma);
  std::printf("identify Monte Carlo: %d seeds, %s, %.1f s at 1 kHz, noise %.1e rad + 1/%.0f rad quantization, "
              "%d converged\n", seeds, closed ? "closed-loop PD" : "open-loop staircase", duration, kNoise,
              kCountsPerRad, converged);
  std::printf("%-8s %12s %12s %12s %12s %10s %8s %15s\n", "param", "truth", "mean", "spread", "CRB",
              "spread/CRB", "bias/σ", "reported/spread");
  bool ok = true;
  for (int i = 0; i < 4; ++i) {
    const double n = seeds;
    const double mean = sum[i] / n;
    const double spread = std::sqrt(std::max(0.0, (sum2[i] - n * mean * mean) / (n - 1.0)));
    const double efficiency = spread / crb[i];
    const double bias = (mean - truth_values[i]) / spread;
    const double honesty = reported[i] / n / spread;
    std::printf("%-8s %12.6g %12.6g %12.4g %12.4g %10.3f %8.3f %15.3f\n", names[i], truth_values[i], mean,
                spread, crb[i], efficiency, bias, honesty);
    ok = ok && efficiency <= 1.2 && std::fabs(bias) < 0.2 && std::fabs(honesty - 1.0) <= 0.2;
  }
  std::printf("criteria (spread/CRB <= 1.2, |bias| < 0.2 σ, reported within 20 %%): %s\n", ok ? "met" : "NOT met");
  return ok ? 0 : 1;
}
