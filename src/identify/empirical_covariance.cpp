// Identification stage "covariance", the empirical half (empirical_covariance.hpp).
#include "empirical_covariance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace motortune::identification {
namespace {

// Eigenvalues of the bread below this fraction of the largest are its null space (the same test as
// the linearized covariance's kRankTolerance, on σ², so squared).
constexpr double kBreadRankTolerance = 1e-20;
// Generalized eigenvalues of (empirical, linearized) are trusted while the linearized one's Cholesky
// factor is this well conditioned (a correlation of 1 − 1e-12 is collinear, not a bound).
constexpr double kWhiteningTolerance = 1e-12;

// Reported parameter i = A_i · block ("static" = Vc + (Vs − Vc)).
Eigen::MatrixXd reported_map(const ParameterLayout& layout, const std::vector<ReportedParameter>& names) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(names.size()), layout.size);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    A(row, layout.index_of(names[i].slot)) = 1.0;
    if (names[i].is_static()) A(row, layout.index_of(Slot::kCoulomb)) = 1.0;
  }
  return A;
}

}  // namespace

std::vector<std::size_t> segment_groups(const ShootingProblem& problem, std::size_t& groups) {
  const std::size_t count = problem.segments.size();
  groups = std::min(kMaxGroups, count);
  std::vector<std::size_t> group(count, 0);
  if (groups < kMinGroups) {
    groups = 0;
    return group;
  }
  // By the midpoint of each segment's residuals in the cumulative count: contiguous, about equal sizes.
  const double total = static_cast<double>(problem.residuals());
  double before = 0.0;
  for (std::size_t j = 0; j < count; ++j) {
    const double size = static_cast<double>(problem.segments[j].size());
    const double mid = (before + 0.5 * size) / total;
    group[j] = std::min(groups - 1, static_cast<std::size_t>(mid * static_cast<double>(groups)));
    before += size;
  }
  // (Renumber: a very long segment may leave a group empty.)
  std::size_t next = 0;
  for (std::size_t j = 0; j < count; ++j) {
    const std::size_t g = group[j];
    group[j] = next;
    if (j + 1 == count || group[j + 1] != g) ++next;
  }
  groups = next;
  if (groups < kMinGroups) groups = 0;
  return group;
}

EmpiricalCovariance empirical_covariance(const Linearization& lin, const ShootingProblem& problem,
                                         const std::vector<ReportedParameter>& names,
                                         const std::vector<std::size_t>& unresolved) {
  EmpiricalCovariance out;
  const std::size_t np = names.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.stddev.assign(np, nan);
  out.covariance = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(np), static_cast<Eigen::Index>(np), nan);
  const int tangent = lin.tangent;
  if (tangent <= 0 || lin.rows.size() != problem.segments.size()) return out;
  std::size_t groups = 0;
  const std::vector<std::size_t> group = segment_groups(problem, groups);
  out.groups = groups;
  if (groups == 0) return out;

  // Bread and per-group scores in the scaled plant coordinates.
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(tangent, tangent);
  Eigen::MatrixXd scores = Eigen::MatrixXd::Zero(tangent, static_cast<Eigen::Index>(groups));
  for (std::size_t j = 0; j < lin.rows.size(); ++j) {
    const Eigen::MatrixXd& rows = lin.rows[j];
    if (rows.rows() == 0) continue;
    const auto R = rows.leftCols(tangent);
    H.noalias() += R.transpose() * R;
    scores.col(static_cast<Eigen::Index>(group[j])).noalias() += R.transpose() * rows.col(tangent);
  }
  const Eigen::VectorXd mean = scores.rowwise().mean();
  scores.colwise() -= mean;
  const Eigen::MatrixXd meat = scores * scores.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
  if (eig.info() != Eigen::Success) return out;
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  const double largest = lambda(tangent - 1);
  if (!(largest > 0.0) || !lambda.allFinite()) return out;
  Eigen::VectorXd inverse = Eigen::VectorXd::Zero(tangent);
  for (int i = 0; i < tangent; ++i)
    if (lambda(i) > kBreadRankTolerance * largest) inverse(i) = 1.0 / lambda(i);
  const Eigen::MatrixXd H_pinv = eig.eigenvectors() * inverse.asDiagonal() * eig.eigenvectors().transpose();
  const double correction = static_cast<double>(groups) / static_cast<double>(groups - 1);
  const Eigen::MatrixXd scaled = correction * H_pinv * meat * H_pinv;

  // Back to block coordinates, then to the reported parameters.
  const ParameterLayout layout = layout_of(problem.friction);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(lin.size, lin.size);
  for (int a = 0; a < tangent; ++a)
    for (int b = 0; b < tangent; ++b)
      C(lin.block_of_tangent[static_cast<std::size_t>(a)], lin.block_of_tangent[static_cast<std::size_t>(b)]) =
          scaled(a, b) / (lin.norm(a) * lin.norm(b));
  const Eigen::MatrixXd A = reported_map(layout, names);
  Eigen::MatrixXd cov = A * C * A.transpose();
  std::vector<bool> resolved(np, true);
  for (std::size_t i : unresolved)
    if (i < np) resolved[i] = false;
  bool any = false;
  for (std::size_t i = 0; i < np; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    if (!resolved[i] || !std::isfinite(cov(ii, ii))) {
      cov.row(ii).setConstant(nan);
      cov.col(ii).setConstant(nan);
      continue;
    }
    out.stddev[i] = std::sqrt(std::max(0.0, cov(ii, ii)));
    any = true;
  }
  for (std::size_t i = 0; i < np; ++i)
    if (!std::isfinite(out.stddev[i])) out.stddev[i] = nan;
  out.covariance = cov;
  out.available = any;
  return out;
}

void choose_uncertainty(const std::vector<double>& linearized_stddev,
                        const std::vector<std::vector<double>>& linearized_correlation,
                        const EmpiricalCovariance& empirical, std::vector<double>& stddev,
                        std::vector<std::vector<double>>& correlation, std::vector<StddevSource>& source) {
  const std::size_t np = linearized_stddev.size();
  stddev = linearized_stddev;
  correlation = linearized_correlation;
  source.assign(np, StddevSource::kLinearized);
  if (!empirical.available) return;
  // The parameters both estimates resolve.
  std::vector<std::size_t> both;
  for (std::size_t i = 0; i < np; ++i)
    if (std::isfinite(linearized_stddev[i]) && linearized_stddev[i] > 0.0 && std::isfinite(empirical.stddev[i]))
      both.push_back(i);
  for (std::size_t i : both)
    if (empirical.stddev[i] > linearized_stddev[i]) {
      stddev[i] = empirical.stddev[i];
      source[i] = StddevSource::kEmpirical;
    }
  const auto n = static_cast<Eigen::Index>(both.size());
  if (n == 0) return;
  Eigen::MatrixXd L(n, n), E(n, n);
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = 0; b < n; ++b) {
      const std::size_t i = both[static_cast<std::size_t>(a)], j = both[static_cast<std::size_t>(b)];
      const double rho = a == b ? 1.0 : linearized_correlation[i][j];
      L(a, b) = std::isfinite(rho) ? rho * linearized_stddev[i] * linearized_stddev[j] : 0.0;
      E(a, b) = empirical.covariance(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
    }
  if (!E.allFinite()) return;
  // Whitened by the linearized covariance L = U Uᵀ: W = U⁻¹ E U⁻ᵀ = Q Λ Qᵀ; the bound is U Q max(Λ, 1) Qᵀ Uᵀ.
  const Eigen::LLT<Eigen::MatrixXd> llt(L);
  if (llt.info() != Eigen::Success) return;
  const Eigen::MatrixXd U = llt.matrixL();
  const Eigen::VectorXd d = U.diagonal().cwiseAbs();
  if (!(d.minCoeff() > kWhiteningTolerance * d.maxCoeff())) return;
  const Eigen::MatrixXd Ui = U.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(n, n));
  const Eigen::MatrixXd W = Ui * E * Ui.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (W + W.transpose()));
  if (eig.info() != Eigen::Success) return;
  const Eigen::VectorXd raised = eig.eigenvalues().cwiseMax(1.0);
  const Eigen::MatrixXd UQ = U * eig.eigenvectors();
  const Eigen::MatrixXd bound = UQ * raised.asDiagonal() * UQ.transpose();
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = 0; b < n; ++b) {
      const std::size_t i = both[static_cast<std::size_t>(a)], j = both[static_cast<std::size_t>(b)];
      const double denom = std::sqrt(bound(a, a) * bound(b, b));
      correlation[i][j] = a == b ? 1.0 : (denom > 0.0 ? std::clamp(bound(a, b) / denom, -1.0, 1.0) : 0.0);
    }
}

}  // namespace motortune::identification
