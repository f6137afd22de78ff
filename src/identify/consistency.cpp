// Identification stage "consistency check" (consistency.hpp).
#include "consistency.hpp"

#include <algorithm>
#include <cmath>

namespace motortune::identification {
namespace {

constexpr double kConsistencySigmas = 5.0;
constexpr double kConsistencyRelative = 0.1;
constexpr double kConsistencyMotion = 0.2;  // … when each half holds this share of the moving samples

struct Halves {
  std::size_t split = 0, count = 0;  // segments [0, split) and [split, count)
  std::vector<double> value[2], stddev[2];
  std::size_t from(int h) const { return h == 0 ? 0 : split; }
  std::size_t to(int h) const { return h == 0 ? split : count; }
};

// The halves' refits by the optimizer, with their own residual variance.
bool refit_halves(const ShootingProblem& problem, const Fit& fit, const std::vector<ReportedParameter>& names,
                  int max_iterations, Halves& halves) {
  for (int h = 0; h < 2; ++h) {
    ShootingProblem part = problem;
    part.segments.assign(problem.segments.begin() + static_cast<std::ptrdiff_t>(halves.from(h)),
                         problem.segments.begin() + static_cast<std::ptrdiff_t>(halves.to(h)));
    const std::vector<double> omega0(fit.omega0.begin() + static_cast<std::ptrdiff_t>(halves.from(h)),
                                     fit.omega0.begin() + static_cast<std::ptrdiff_t>(halves.to(h)));
    const Fit f = solve(part, fit.p, omega0, max_iterations, kFineTolerance, fit.radius);
    if (f.termination == FitTermination::kFailure) return false;
    const double part_sigma2 = residual_variance(part, names.size(), f.cost);
    std::vector<std::vector<double>> unused;
    if (!parameter_covariance(part, f.p, f.omega0, names, part_sigma2, halves.stddev[h], unused)) return false;
    halves.value[h].clear();
    for (const ReportedParameter& r : names) halves.value[h].push_back(reported_value(f.p, r));
  }
  return true;
}

// The parameters whose halves differ by more than kConsistencySigmas combined σ and more than
// kConsistencyRelative of what matters: a fraction of the smaller half's value for K and τ; for
// the friction and offset (input units) a fraction of the friction level (or of the input range).
std::vector<std::size_t> disagreeing(const Halves& halves, const std::vector<ReportedParameter>& names,
                                     const InputRange& range) {
  const std::size_t np = names.size();
  std::vector<std::size_t> differ;
  double friction_level = 0.01 * range.scale();
  for (std::size_t i = 2; i < np; ++i)
    if (names[i].name != "offset" && std::isfinite(halves.value[0][i] + halves.value[1][i]))
      friction_level = std::max({friction_level, std::fabs(halves.value[0][i]), std::fabs(halves.value[1][i])});
  for (std::size_t i = 0; i < np; ++i) {
    const double a = halves.value[0][i], b = halves.value[1][i];
    const bool gain = names[i].name == "K" || names[i].name == "tau";
    const double scale = gain ? std::min(std::fabs(a), std::fabs(b)) : friction_level;
    const double combined = std::hypot(halves.stddev[0][i], halves.stddev[1][i]);
    const double difference = std::fabs(a - b);
    if (difference > kConsistencySigmas * combined && difference > kConsistencyRelative * scale) differ.push_back(i);
  }
  return differ;
}

}  // namespace

std::vector<HalfDisagreement> check_halves(const ShootingProblem& problem, const Fit& fit,
                                           const std::vector<ReportedParameter>& names,
                                           const std::vector<double>& values, const Uncertainty& uncertainty,
                                           const InputRange& range, double velocity_scale, int max_iterations,
                                           std::vector<double>& stddev) {
  const std::vector<Segment>& segments = problem.segments;
  const std::size_t residuals = problem.residuals();
  Halves halves;
  halves.count = segments.size();
  std::size_t counted = 0;
  while (halves.split < halves.count && 2 * counted < residuals) counted += segments[halves.split++].size();
  // Both halves must show motion: at rest the friction is only bounded (stuck: Vc ≥ |drive|) and the
  // smooth model's value there means nothing (bundled root_locus.csv rests from 1.5 s on).
  std::size_t motion[2] = {0, 0};
  const double moving = 0.05 * velocity_scale;
  for (std::size_t j = 0; j < halves.count; ++j) {
    const Segment& seg = segments[j];
    const std::vector<double>& omega = problem.data->series[seg.series].omega;
    for (std::size_t k = seg.begin; k < seg.end; ++k)
      if (std::fabs(omega[k]) > moving) ++motion[j < halves.split ? 0 : 1];
  }
  const std::size_t total_motion = motion[0] + motion[1];
  const bool both_move = total_motion > 0 && static_cast<double>(std::min(motion[0], motion[1])) >=
                                                 kConsistencyMotion * static_cast<double>(total_motion);
  if (!(halves.split >= 2 && halves.count - halves.split >= 2 && both_move)) return {};
  std::vector<std::size_t> differ;
  if (uncertainty.linearized) {
    // One Gauss–Newton step each from the same Jacobian: exact to second order where the halves agree.
    for (int h = 0; h < 2; ++h) {
      GroupEstimate g = estimate_group(uncertainty.lin, problem, halves.from(h), halves.to(h), fit.p, names, -1.0,
                                       problem.kind == OutputKind::kPosition ? 2 : 1);
      halves.value[h] = std::move(g.values);
      halves.stddev[h] = std::move(g.stddev);
    }
    differ = disagreeing(halves, names, range);
  }
  if (!differ.empty()) differ = refit_halves(problem, fit, names, max_iterations, halves)
                                    ? disagreeing(halves, names, range) : std::vector<std::size_t>{};
  std::vector<HalfDisagreement> out;
  for (std::size_t i : differ) {
    const double a = halves.value[0][i], b = halves.value[1][i];
    out.push_back({i, a, b});
    if (names[i].name != "K" && names[i].name != "tau") continue;  // (friction/offset σ stay statistical)
    // Honest spread: the joint value can lie outside both halves' (it fits neither), so the
    // reported σ covers the distance to the farther half.
    const double spread = std::max(std::fabs(values[i] - a), std::fabs(values[i] - b));
    if (!(stddev[i] >= spread)) stddev[i] = spread;
  }
  return out;
}

}  // namespace motortune::identification
