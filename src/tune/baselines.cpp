// Reference designs scored like tuning candidates, and plants sampled from an identified model's
// uncertainty for robust tuning. No NLopt here.
#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "motortune/error.hpp"
#include "motortune/simulation.hpp"
#include "motortune/tune.hpp"

namespace motortune {
namespace {

struct Design {
  const char* name;
  PidGains (*make)(const PlantModel& plant, const TuneSpec& spec);
};

PidGains simc(const PlantModel& p, const TuneSpec& spec) {
  // Skogestad (2003), integrating process with lag k'e^{−θs}/(s(τ2 s+1)), series PID form.
  const double theta = p.delay + 0.5 * spec.sample_time;  // the hold adds Ts/2 of effective delay
  const double tau_c = std::max(theta, p.tau);
  if (!(p.K > 0.0)) throw InvalidArgument("SIMC needs K > 0");
  const double kc = 1.0 / (p.K * (tau_c + theta));
  const double tau_i = 4.0 * (tau_c + theta);
  const double tau_d = p.tau;
  PidGains g;
  g.kp = kc * (1.0 + tau_d / tau_i);
  g.ki = kc / tau_i;
  g.kd = kc * tau_d;
  return g;
}

constexpr Design kDesigns[] = {
    {"lab PD zeta 0.8 wn 10", [](const PlantModel& p, const TuneSpec&) { return design_pd(p.K, p.tau, 0.8, 10.0); }},
    {"lab PD zeta 0.6 wn 15", [](const PlantModel& p, const TuneSpec&) { return design_pd(p.K, p.tau, 0.6, 15.0); }},
    {"lab PID zeta 0.6 wn 15 p0 1",
     [](const PlantModel& p, const TuneSpec&) { return design_pid(p.K, p.tau, 0.6, 15.0, 1.0); }},
    {"lab PID zeta 0.6 wn 15 p0 2",
     [](const PlantModel& p, const TuneSpec&) { return design_pid(p.K, p.tau, 0.6, 15.0, 2.0); }},
    {"lab root locus kp 2.9 Ti 0.31 Td 0.08",
     [](const PlantModel&, const TuneSpec&) { return design_standard(2.9, 0.31, 0.08); }},
    {"SIMC tau_c = max(theta, tau)", simc},
};

int parameter_index(const std::string& name) {
  static const char* const kNames[] = {"K", "tau", "coulomb", "static", "offset", "delay"};
  for (int i = 0; i < 6; ++i)
    if (name == kNames[i]) return i;
  return -1;
}

double& parameter(PlantModel& p, int index) {
  switch (index) {
    case 0: return p.K;
    case 1: return p.tau;
    case 2: return p.coulomb;
    case 3: return p.static_friction;
    case 4: return p.offset;
    default: return p.delay;
  }
}

}  // namespace

std::vector<Baseline> score_baselines(const PlantModel& plant, const TuneSpec& spec_in) {
  CandidateEvaluator evaluator(plant, spec_in);
  const TuneSpec& spec = evaluator.spec();
  std::vector<Baseline> out;
  for (const Design& design : kDesigns) {
    Baseline b;
    b.name = design.name;
    try {
      const PidGains g = design.make(plant, spec);
      b.gains = make_controller(spec, plant, g.kp, g.ki, g.kd, spec.Tf);
    } catch (const InvalidArgument& e) {
      b.applicable = false;
      b.note = e.what();
      b.gains = make_controller(spec, plant, 0.0, 0.0, 0.0, spec.Tf);
      out.push_back(b);
      continue;
    }
    b.metrics = evaluator.evaluate(b.gains);
    try {
      b.margins = spec_margins(plant, b.gains, spec);
    } catch (const Error&) {
      b.margins = LoopMargins{};
    }
    b.score = score(spec, b.metrics, &b.margins);
    b.requirements = check_requirements(spec, b.metrics, b.margins);
    out.push_back(b);
  }
  return out;
}

std::vector<PidGains> loop_shaped_designs(const PlantModel& plant, const TuneSpec& spec_in) {
  const TuneSpec spec = resolve_spec(spec_in, plant);
  const double omega0 = std::isfinite(spec.max_settling_time) ? 5.0 / spec.max_settling_time : 1.0 / plant.tau;
  constexpr double kFilterRatio = 10.0;  // Tf = Td/N, N = 10: the textbook derivative filter
  std::vector<PidGains> out;
  for (const double factor : {0.5, 1.0, 2.0, 3.0, 5.0}) {
    const double wc = factor * omega0;
    const double td = plant.tau;
    const double ti = 4.0 / wc;
    const double tf = std::max(td / kFilterRatio, spec.sample_time);
    // |L(jωc)| = kc·K/ωc·|1 + 1/(jωc·Ti)|/|1 + jωc·Tf| = 1.
    const double integral = std::hypot(1.0, 1.0 / (wc * ti));
    const double filter = std::hypot(1.0, wc * tf);
    const double kc = wc * filter / (plant.K * integral);
    out.push_back(make_controller(spec, plant, kc * (1.0 + td / ti), kc / ti, kc * td, tf));
    // The PD of the same crossover (|L(jωc)| = 1 without the integral): against friction a PD with a
    // high kp is often the better start, and an integral zero at ωc/4 costs overshoot.
    const double kc_pd = wc * filter / plant.K;
    out.push_back(make_controller(spec, plant, kc_pd, 0.0, kc_pd * td, tf));
  }
  return out;
}

std::vector<PlantModel> sample_plants(const PlantModel& nominal, const PlantUncertainty& u, int count,
                                      std::uint64_t seed) {
  const std::size_t n_all = u.names.size();
  if (u.stddev.size() != n_all)
    throw InvalidArgument("uncertainty: " + std::to_string(u.stddev.size()) + " standard deviations for " +
                          std::to_string(n_all) + " names");
  if (!u.correlation.empty() && u.correlation.size() != n_all * n_all)
    throw InvalidArgument("uncertainty: correlation must be a " + std::to_string(n_all) + "x" +
                          std::to_string(n_all) + " matrix");
  if (count < 0) throw InvalidArgument("robust plant count must be >= 0");
  // Parameters that are not plant fields (e.g. an initial position) are marginalized out: a Gaussian's
  // marginal is the sub-block of its covariance.
  std::vector<std::size_t> keep;
  std::vector<int> field;
  for (std::size_t i = 0; i < n_all; ++i) {
    if (!std::isfinite(u.stddev[i]) || u.stddev[i] < 0.0)
      throw InvalidArgument("uncertainty: stddev of " + u.names[i] + " must be finite and >= 0");
    const int index = parameter_index(u.names[i]);
    if (index < 0) continue;
    keep.push_back(i);
    field.push_back(index);
  }
  const auto n = static_cast<Eigen::Index>(keep.size());
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index a = 0; a < n; ++a) {
    for (Eigen::Index b = 0; b < n; ++b) {
      const std::size_t i = keep[static_cast<std::size_t>(a)], j = keep[static_cast<std::size_t>(b)];
      double rho = i == j ? 1.0 : 0.0;
      if (!u.correlation.empty()) rho = u.correlation[i * n_all + j];
      if (!std::isfinite(rho) || std::fabs(rho) > 1.0 + 1e-9)
        throw InvalidArgument("uncertainty: correlation entries must be finite and in [-1, 1]");
      cov(a, b) = u.stddev[i] * u.stddev[j] * rho;
    }
  }
  Eigen::MatrixXd factor = Eigen::MatrixXd::Zero(n, n);
  if (n > 0) {
    const Eigen::MatrixXd sym = 0.5 * (cov + cov.transpose());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(sym);
    const double largest = std::max(eig.eigenvalues().maxCoeff(), 0.0);
    if (eig.eigenvalues().minCoeff() < -1e-9 * std::max(largest, 1e-300))
      throw InvalidArgument("uncertainty: correlation matrix is not positive semi-definite");
    factor = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  }
  NormalNoise noise(seed);
  std::vector<PlantModel> plants;
  plants.reserve(static_cast<std::size_t>(count));
  Eigen::VectorXd z(n);
  for (int s = 0; s < count; ++s) {
    for (Eigen::Index a = 0; a < n; ++a) z(a) = noise.next();
    const Eigen::VectorXd dx = factor * z;
    PlantModel p = nominal;
    double excess = nominal.static_friction - nominal.coulomb;
    for (Eigen::Index a = 0; a < n; ++a) {
      const int index = field[static_cast<std::size_t>(a)];
      if (index == 3) excess += dx(a);  // σ of "static" is that of the excess Vs − Vc
      else parameter(p, index) += dx(a);
    }
    // Project onto the physical domain.
    if (p.K * nominal.K <= 0.0) p.K = 0.05 * nominal.K;
    p.tau = std::max(p.tau, 0.05 * nominal.tau);
    p.coulomb = std::max(p.coulomb, 0.0);
    p.static_friction = p.coulomb + std::max(excess, 0.0);
    p.delay = std::max(p.delay, 0.0);
    plants.push_back(p);
  }
  return plants;
}

}  // namespace motortune
