// Monte-Carlo experiment: over many noise seeds, is the identification efficient, unbiased and honest
// about its uncertainty?
//
// For each seed the lab plant (K 4.9, τ 0.085, Vc 0.4, offset 0.1) is simulated on the open-loop
// staircase (or in closed loop under the lab report's PD) with white noise and encoder quantization
// and identified. Per parameter it prints
//   spread      observed standard deviation of the estimates over the seeds
//   CRB         Cramér–Rao bound sqrt(diag σ²(JᵀJ)⁻¹) at the truth, σ² the noise plus quantization
//               variance (cramer_rao_stddev)
//   spread/CRB  efficiency: ≤ 1.2 required
//   bias/σ      (mean − truth) / spread: |·| < 0.2 required
//   reported/spread  mean reported stddev over the observed spread: within 20 % of 1 required
//   lin/spread, emp/spread  the same for the two σ sources (stddev_linearized, stddev_empirical): the
//               reported one is per parameter the larger
// Usage: identify_montecarlo [seeds=200] [duration_s=3] [closed] [key=value ...]
//   first_seed=1  noise=0.001 (rad)  counts=1303.8 (counts/rad; 0 = no quantization)
//   coulomb=0.4 (V, the truth's)  horizon=0 (s, identify's; 0 = automatic)  verbose (one line per seed)
//   ar=0 (AR(1) coefficient φ of the output noise: e_k = φ e_{k−1} + w_k, marginal σ `noise`; 0 = white)
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "motortune/identify.hpp"
#include "motortune/simulation.hpp"

using namespace motortune;

int main(int argc, char** argv) {
  constexpr double kPi = 3.14159265358979323846;
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 200;
  const double duration = argc > 2 ? std::atof(argv[2]) : 3.0;
  bool closed = false, verbose = false;
  int first_seed = 1;
  double noise = 1e-3;                           // [rad]
  double counts_per_rad = 8192.0 / (2.0 * kPi);  // 2048-line encoder
  double ar = 0.0;                                // AR(1) coefficient of the noise (0: white)
  PlantModel truth;
  truth.K = 4.9;
  truth.tau = 0.085;
  truth.coulomb = truth.static_friction = 0.4;
  truth.offset = 0.1;
  IdentifyOptions options;
  options.delay_samples = 0;  // the bound is for the continuous parameters at the true delay
  for (int i = 3; i < argc; ++i) {
    const std::string arg = argv[i];
    const std::size_t eq = arg.find('=');
    const std::string key = arg.substr(0, eq);
    const double value = eq == std::string::npos ? 0.0 : std::atof(arg.c_str() + eq + 1);
    if (arg == "closed") closed = true;
    else if (arg == "verbose") verbose = true;
    else if (key == "first_seed") first_seed = static_cast<int>(value);
    else if (key == "noise") noise = value;
    else if (key == "counts") counts_per_rad = value;
    else if (key == "coulomb") truth.coulomb = truth.static_friction = value;
    else if (key == "horizon") options.horizon = value;
    else if (key == "ar") ar = value;
    else {
      std::fprintf(stderr, "identify_montecarlo: unknown argument '%s' (see the usage in the source)\n", argv[i]);
      return 2;
    }
  }
  if (seeds < 2 || !(duration > 0.0)) {
    std::fprintf(stderr, "identify_montecarlo: needs at least 2 seeds and a positive duration\n");
    return 2;
  }
  const Signal input = make_staircase({2.0, -2.0, 4.0, -4.0, 6.0, -3.0, 1.5, -6.0, 3.0, -1.0, 5.0, -5.0}, 0.5);
  const Signal reference = make_staircase({1.0, -1.0, 2.0, 0.0, -2.0, 0.5, 3.0, -0.5}, 1.0);
  PidGains pd;  // lab report PD, ζ 0.8, ωn 10
  pd.kp = 1.735;
  pd.kd = 0.0735;
  pd.Tf = 0.005;
  pd.Ts = 0.001;
  auto log = [&](std::uint64_t seed) {
    SimulationOptions simulation;
    simulation.duration = duration;
    simulation.measurement.noise_stddev = ar > 0.0 ? 0.0 : noise;  // (coloured: added below)
    simulation.measurement.counts_per_unit = counts_per_rad;
    simulation.measurement.seed = seed;
    const Trajectory tr = closed ? simulate_closed_loop(truth, pd, reference, simulation)
                                 : simulate_open_loop(truth, input, 0.001, simulation);
    Experiment e;
    e.source = "seed " + std::to_string(seed);
    e.time = tr.time;
    e.input = tr.input;
    e.output = tr.output;
    if (ar > 0.0) {  // (open loop: the noise does not feed back; Box–Muller on mt19937_64, seeded)
      std::mt19937_64 engine(seed);
      auto gauss = [&engine] {
        const double u1 = (static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53;
        const double u2 = (static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53;
        return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
      };
      double colour = noise * gauss();
      for (double& y : e.output) {
        y += colour;
        colour = ar * colour + noise * std::sqrt(1.0 - ar * ar) * gauss();
      }
    }
    return e;
  };
  const double truth_values[4] = {truth.K, truth.tau, truth.coulomb, truth.offset};
  const char* names[4] = {"K", "tau", "coulomb", "offset"};
  std::vector<double> sum(4, 0.0), sum2(4, 0.0), reported(4, 0.0), linearized(4, 0.0), empirical(4, 0.0);
  int empirical_count = 0;
  int converged = 0;
  for (int s = first_seed; s < first_seed + seeds; ++s) {
    const Experiment e = log(static_cast<std::uint64_t>(s));
    const IdentifyResult r = identify({e}, options);
    converged += r.status == IdentifyStatus::kConverged;
    if (verbose) {
      // The fit's rmse beside the truth's (states refitted): a fit worse than the truth did not find
      // the optimum.
      std::printf("seed %d %s K %.6f tau %.6f (σ %.3g %s) coulomb %.6f offset %.6f iterations %d rmse %.6g "
                  "truth_rmse %.6g%s\n", s, to_string(r.status), r.values[0], r.values[1], r.stddev[1],
                  to_string(r.stddev_source[1]), r.values[2], r.values[3], r.iterations, r.fit.rmse,
                  evaluate_fit(truth, {e}, options).rmse,
                  r.has_warning(WarningKind::kHalvesDisagree) ? " halves_disagree" : "");
    }
    for (int i = 0; i < 4; ++i) {
      sum[i] += r.values[i];
      sum2[i] += r.values[i] * r.values[i];
      reported[i] += r.stddev[i];
      linearized[i] += r.stddev_linearized[i];
      empirical[i] += std::isfinite(r.stddev_empirical[i]) ? r.stddev_empirical[i] : 0.0;
    }
    empirical_count += std::isfinite(r.stddev_empirical[0]) ? 1 : 0;
  }
  // The bound at the truth, on the first seed's input (open loop: the same for all seeds).
  const double step = counts_per_rad > 0.0 ? 1.0 / counts_per_rad : 0.0;
  const double sigma = std::hypot(noise, step / std::sqrt(12.0));
  const std::vector<double> crb = cramer_rao_stddev(truth, {log(static_cast<std::uint64_t>(first_seed))}, options, sigma);
  std::printf("identify Monte Carlo: seeds %d..%d, %s, %.1f s at 1 kHz, noise %.1e rad%s + %.3g rad quantization, "
              "%d converged, %d with an empirical σ\n", first_seed, first_seed + seeds - 1,
              closed ? "closed-loop PD" : "open-loop staircase", duration, noise,
              ar > 0.0 ? (" AR(1) " + std::to_string(ar).substr(0, 4)).c_str() : "", step, converged, empirical_count);
  std::printf("%-8s %12s %12s %12s %12s %10s %8s %15s %10s %10s\n", "param", "truth", "mean", "spread", "CRB",
              "spread/CRB", "bias/σ", "reported/spread", "lin/spread", "emp/spread");
  bool ok = true;
  for (int i = 0; i < 4; ++i) {
    const double n = seeds;
    const double mean = sum[i] / n;
    const double spread = std::sqrt(std::max(0.0, (sum2[i] - n * mean * mean) / (n - 1.0)));
    const double efficiency = spread / crb[i];
    const double bias = (mean - truth_values[i]) / spread;
    const double honesty = reported[i] / n / spread;
    const double lin = linearized[i] / n / spread;
    const double emp = empirical_count > 0 ? empirical[i] / empirical_count / spread : std::nan("");
    std::printf("%-8s %12.6g %12.6g %12.4g %12.4g %10.3f %8.3f %15.3f %10.3f %10.3f\n", names[i], truth_values[i], mean,
                spread, crb[i], efficiency, bias, honesty, lin, emp);
    ok = ok && efficiency <= 1.2 && std::fabs(bias) < 0.2 && std::fabs(honesty - 1.0) <= 0.2;
  }
  std::printf("criteria (spread/CRB <= 1.2, |bias| < 0.2 σ, reported within 20 %%): %s\n", ok ? "met" : "NOT met");
  return ok ? 0 : 1;
}
