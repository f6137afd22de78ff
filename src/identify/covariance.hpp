// Identification stage "covariance": the linearized uncertainty of the fitted parameters, marginal over
// the segment states (no Ceres here: the Jacobian comes from shooting_fit.hpp).
//
// In:  a ShootingProblem at its fit (p, ω0) and the residual variance σ².
// Out: stddev = sqrt(diag(σ² (JᵀJ)⁻¹)) and the correlation of the reported parameters, and which of them
//      the log does not determine (rank deficiency: NaN stddev and correlation).
// Method: the Jacobian's columns scaled to unit norm (rank tests independent of units), each
// segment's rows [state | plant | residual] reduced by their own small QR (its Schur complement on the
// plant, residual carried along), the plant rows of any set of segments stacked, then an SVD; singular
// values below kRankTolerance of the largest are null. The same Linearization gives each half's
// one-step Gauss–Newton refit for the consistency check at the cost of one more small QR.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Dense>

#include "shooting_fit.hpp"

namespace motortune::identification {

struct Linearization {
  int size = 0;                        ///< plant block size (ParameterLayout::size)
  int tangent = 0;                     ///< plant columns (the offset held fixed drops out)
  std::vector<int> block_of_tangent;   ///< block index of each plant column
  Eigen::VectorXd norm;                ///< plant column norms
  std::vector<Eigen::MatrixXd> rows;   ///< per segment: [scaled plant columns | residual]
};

/// False when the Jacobian is not finite or a plant column is zero (a parameter the log does not show).
bool linearize(const ShootingProblem& problem, const PlantParameters& p, const std::vector<double>& omega0,
               Linearization& out);

/// The same from a given Jacobian (evaluate_jacobian's layout: the block's tangent, then one column per
/// segment state, `states` of them; each row touches one state column).
bool linearize_jacobian(const SparseJacobian& jacobian, int states, const ParameterLayout& layout, bool fit_offset,
                        Linearization& out);

/// What a set of segments says about the plant.
struct GroupEstimate {
  std::vector<double> values;                   ///< reported parameters refitted on the set (one Gauss–Newton step)
  std::vector<double> stddev;                   ///< σ² (JᵀJ)⁻¹, marginal over the states; NaN where unresolved
  std::vector<std::vector<double>> correlation;
  std::vector<std::size_t> unresolved;          ///< reported parameters the set does not determine
  double cost = 0.0;                            ///< ½ Σ r² at the refit (linearized)
  std::size_t residuals = 0;                    ///< rows of the set
};

/// Segments [from, to) of `lin` (a linearization of `problem` at p); σ² = `sigma2`, or where that is
/// negative the set's own residual variance 2·cost/(m − n) with `per_segment` states per segment.
GroupEstimate estimate_group(const Linearization& lin, const ShootingProblem& problem, std::size_t from,
                             std::size_t to, const PlantParameters& p,
                             const std::vector<ReportedParameter>& names, double sigma2, std::size_t per_segment);

/// The covariance of all segments; false when no parameter is resolved.
bool covariance_from(const Linearization& lin, const ShootingProblem& problem, const PlantParameters& p,
                     const std::vector<ReportedParameter>& names, double sigma2, std::vector<double>& stddev,
                     std::vector<std::vector<double>>& correlation, std::vector<std::size_t>* unresolved);

/// linearize + covariance_from.
bool parameter_covariance(const ShootingProblem& problem, const PlantParameters& p, const std::vector<double>& omega0,
                          const std::vector<ReportedParameter>& names, double sigma2, std::vector<double>& stddev,
                          std::vector<std::vector<double>>& correlation,
                          std::vector<std::size_t>* unresolved = nullptr);

/// The covariance stage's result: σ² and the reported parameters' stddev and correlation (NaN where
/// unavailable): linearized, empirical (empirical_covariance.hpp) and the chosen (per parameter the
/// larger), the linearization kept for the consistency check.
struct Uncertainty {
  double sigma2 = 0.0;                          ///< residual variance [out²]
  std::vector<double> stddev;                   ///< chosen
  std::vector<std::vector<double>> correlation; ///< chosen
  std::vector<StddevSource> source;             ///< of each chosen stddev
  std::vector<double> stddev_linearized;
  std::vector<std::vector<double>> correlation_linearized;
  std::vector<double> stddev_empirical;
  std::size_t groups = 0;                       ///< time blocks of the empirical one (0: none)
  bool available = false;                       ///< false: no covariance at all
  std::vector<std::size_t> unresolved;          ///< reported parameters the log does not determine
  bool linearized = false;
  Linearization lin;
};
Uncertainty uncertainty(const ShootingProblem& problem, const Fit& fit, const std::vector<ReportedParameter>& names);

/// The residual variance 2·cost/(m − n) of a fit of `problem` (n: parameters and segment states).
double residual_variance(const ShootingProblem& problem, std::size_t parameters, double cost);

}  // namespace motortune::identification
