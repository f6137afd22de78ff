// Identification stage "covariance", its empirical half: the cluster-robust (sandwich) covariance of
// the reported parameters over contiguous time blocks of shooting segments, and the choice between it
// and the linearized one (no Ceres here: it works on covariance.hpp's Linearization).
//
// In:  the Linearization of the final fit (per segment the plant rows [R_j | q_j] after its states are
//      eliminated, scaled columns), the reported parameters, and the linearized result.
// Out: EmpiricalCovariance — per reported parameter the sandwich σ and the covariance matrix; the
//      groups used. choose_uncertainty: per parameter the larger of the two σ with its source, and the
//      correlation of the smallest covariance that bounds both.
// Method (docs/identify.md, "Covariance"): the segments, in time order, are cut into G contiguous groups
// of about equal residual count (G = min(kMaxGroups, segments); none below kMinGroups). Each group's
// score is s_g = Σ_{j∈g} R_jᵀ q_j (= J_gᵀ r_g with the states profiled out), the bread H = Σ_j R_jᵀ R_j,
// and
//     C = G/(G−1) · H⁺ (Σ_g (s_g − s̄)(s_g − s̄)ᵀ) H⁺
// (s̄ ≈ 0 at the optimum). It needs no σ²: the residuals inside a block carry their own
// autocorrelation and any model mismatch that varies from block to block, which σ²(JᵀJ)⁻¹ assumes
// away.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Dense>

#include "covariance.hpp"

namespace motortune::identification {

constexpr std::size_t kMaxGroups = 16;  // blocks of the sandwich: more is a less noisy meat …
constexpr std::size_t kMinGroups = 6;   // … fewer than this and it is too noisy to report (≈ 30 % in σ)

struct EmpiricalCovariance {
  bool available = false;         ///< false: too few segments, or no resolved parameter
  std::size_t groups = 0;         ///< G
  std::vector<double> stddev;     ///< per reported parameter; NaN where unresolved or unavailable
  Eigen::MatrixXd covariance;     ///< of the reported parameters (NaN rows/columns where unresolved)
};

/// The sandwich over contiguous groups of the segments of `problem` (linearized as `lin` at the fit);
/// `unresolved`: the reported parameters the linearized covariance found unresolved (NaN here too).
EmpiricalCovariance empirical_covariance(const Linearization& lin, const ShootingProblem& problem,
                                         const std::vector<ReportedParameter>& names,
                                         const std::vector<std::size_t>& unresolved);

/// The groups of the sandwich: for each segment its group index (contiguous, in segment order, about
/// equal residual counts); `groups` the number of groups (0 when fewer than kMinGroups segments).
std::vector<std::size_t> segment_groups(const ShootingProblem& problem, std::size_t& groups);

/// Per parameter the larger of the linearized and the empirical σ (`source` says which; linearized
/// where the empirical is unavailable), and the correlation of the smallest covariance that bounds
/// both in the positive semi-definite order (in the whitened coordinates of the linearized one, the
/// empirical one's eigenvalues below 1 raised to 1); the linearized correlation where that fails.
void choose_uncertainty(const std::vector<double>& linearized_stddev,
                        const std::vector<std::vector<double>>& linearized_correlation,
                        const EmpiricalCovariance& empirical, std::vector<double>& stddev,
                        std::vector<std::vector<double>>& correlation, std::vector<StddevSource>& source);

}  // namespace motortune::identification
