#include "motortune/feedforward.hpp"

#include <cmath>
#include <cstddef>

#include "motortune/error.hpp"

namespace motortune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Index of `name` in `names`, or names.size().
std::size_t index_of(const std::vector<std::string>& names, const char* name) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return i;
  return names.size();
}

}  // namespace

Feedforward plant_feedforward(const PlantModel& plant) {
  Feedforward ff;
  ff.kS.value = plant.coulomb;
  ff.kV.value = 1.0 / plant.K;
  ff.kA.value = plant.tau / plant.K;
  ff.kG.value = plant.offset;
  return ff;
}

Feedforward plant_feedforward(const PlantModel& plant, const std::vector<std::string>& names,
                              const std::vector<double>& stddev, const std::vector<double>& correlation) {
  const std::size_t n = names.size();
  if (stddev.size() != n)
    throw InvalidArgument("feedforward: " + std::to_string(stddev.size()) + " stddev values for " +
                          std::to_string(n) + " parameter names");
  if (!correlation.empty() && correlation.size() != n * n)
    throw InvalidArgument("feedforward: the correlation matrix has " + std::to_string(correlation.size()) +
                          " entries, not " + std::to_string(n * n));
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(stddev[i]) || stddev[i] < 0.0)
      throw InvalidArgument("feedforward: stddev of " + names[i] + " must be finite and >= 0");
  Feedforward ff = plant_feedforward(plant);
  const std::size_t iK = index_of(names, "K");
  const std::size_t itau = index_of(names, "tau");
  const std::size_t iVc = index_of(names, "coulomb");
  const std::size_t ioff = index_of(names, "offset");
  const double K = plant.K;
  const double tau = plant.tau;
  if (iVc < n) ff.kS.stddev = stddev[iVc];
  if (ioff < n) ff.kG.stddev = stddev[ioff];
  if (iK < n) ff.kV.stddev = stddev[iK] / (K * K);
  if (iK < n && itau < n) {
    const double rho = correlation.empty() ? 0.0 : correlation[iK * n + itau];
    const double dK = -tau / (K * K);  // ∂(τ/K)/∂K
    const double dtau = 1.0 / K;       // ∂(τ/K)/∂τ
    const double sK = stddev[iK];
    const double stau = stddev[itau];
    const double variance = dK * dK * sK * sK + dtau * dtau * stau * stau + 2.0 * dK * dtau * rho * sK * stau;
    // A correlation matrix off by rounding can make a near-exact variance slightly negative.
    ff.kA.stddev = std::sqrt(variance > 0.0 ? variance : 0.0);
  } else {
    ff.kA.stddev = kNaN;
  }
  return ff;
}

double feedforward_output(const Feedforward& ff, double v_ref, double a_ref) {
  const double sign = v_ref > 0.0 ? 1.0 : (v_ref < 0.0 ? -1.0 : 0.0);
  return ff.kS.value * sign + ff.kV.value * v_ref + ff.kA.value * a_ref + ff.kG.value;
}

}  // namespace motortune
