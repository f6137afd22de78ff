// Identification stage "covariance" (covariance.hpp).
#include "covariance.hpp"

#include "empirical_covariance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace motortune::identification {
namespace {

// σ_min/σ_max of the column-scaled Jacobian below which it is rank deficient: far above the SVD's
// rounding (1e-16), low enough that a nearly collinear pair (Coulomb and offset when the motor never
// reverses) still gets its covariance and the correlation warning.
constexpr double kRankTolerance = 1e-10;
// A parameter whose (scaled) direction has more than this component along the null space of the
// Jacobian is not identifiable; far above rounding, far below a collinear pair's ~0.7.
constexpr double kNullLeakage = 1e-6;

}  // namespace

double residual_variance(const ShootingProblem& problem, std::size_t parameters, double cost) {
  const std::size_t residuals = problem.residuals();
  const std::size_t per_segment = problem.kind == OutputKind::kPosition ? 2 : 1;  // (θ0, ω0) or ω0
  const std::size_t unknowns = parameters + per_segment * problem.segments.size();
  const double dof = residuals > unknowns ? static_cast<double>(residuals - unknowns) : 1.0;
  return 2.0 * cost / dof;
}

bool linearize(const ShootingProblem& problem, const PlantParameters& p, const std::vector<double>& omega0,
               Linearization& out) {
  SparseJacobian jacobian;
  return evaluate_jacobian(problem, p, omega0, jacobian) &&
         linearize_jacobian(jacobian, static_cast<int>(omega0.size()), layout_of(problem.friction), problem.fit_offset,
                            out);
}

bool linearize_jacobian(const SparseJacobian& jacobian, int states, const ParameterLayout& layout, bool fit_offset,
                        Linearization& out) {
  out.size = layout.size;
  const int tangent = jacobian.num_cols - states;  // (offset fixed: one column less than the block)
  out.tangent = tangent;
  out.block_of_tangent.clear();
  for (int i = 0; i < out.size; ++i)
    if (!(layout.slots[static_cast<std::size_t>(i)] == Slot::kOffset && !fit_offset))
      out.block_of_tangent.push_back(i);
  if (static_cast<int>(out.block_of_tangent.size()) != tangent) return false;  // (a layout this code does not know)
  Eigen::VectorXd norm = Eigen::VectorXd::Zero(jacobian.num_cols);
  for (std::size_t k = 0; k < jacobian.values.size(); ++k) {
    const double v = jacobian.values[k];
    if (!std::isfinite(v)) return false;
    norm(jacobian.cols[k]) += v * v;
  }
  norm = norm.cwiseSqrt();
  // A plant column of zeros is a parameter the log does not show at all. A state column of zeros is
  // a segment that rests throughout under the exact model: its ω0 acts on nothing.
  if (tangent > 0 && !(norm.head(tangent).minCoeff() > 0.0)) return false;
  out.norm = norm.head(tangent);
  // Rows by segment (each row holds its segment's state column: the residual blocks are per segment).
  std::vector<std::vector<int>> rows_of_state(static_cast<std::size_t>(states));
  for (int r = 0; r < jacobian.num_rows; ++r) {
    for (int k = jacobian.rows[static_cast<std::size_t>(r)]; k < jacobian.rows[static_cast<std::size_t>(r) + 1]; ++k) {
      const int c = jacobian.cols[static_cast<std::size_t>(k)];
      if (c >= tangent) {
        rows_of_state[static_cast<std::size_t>(c - tangent)].push_back(r);
        break;
      }
    }
  }
  out.rows.assign(static_cast<std::size_t>(states), Eigen::MatrixXd());
  for (int j = 0; j < states; ++j) {
    const std::vector<int>& rows = rows_of_state[static_cast<std::size_t>(j)];
    const bool active = norm(tangent + j) > 0.0;
    const int offset = active ? 1 : 0;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()), offset + tangent + 1);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const int r = rows[i];
      const auto row = static_cast<Eigen::Index>(i);
      for (int k = jacobian.rows[static_cast<std::size_t>(r)]; k < jacobian.rows[static_cast<std::size_t>(r) + 1]; ++k) {
        const int c = jacobian.cols[static_cast<std::size_t>(k)];
        const double v = jacobian.values[static_cast<std::size_t>(k)];
        if (c >= tangent) {
          if (active) A(row, 0) = v / norm(c);
        } else {
          A(row, offset + c) = v / norm(c);
        }
      }
      A(row, offset + tangent) = jacobian.residuals[static_cast<std::size_t>(r)];
    }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
    const Eigen::Index kept = std::min<Eigen::Index>(A.rows(), A.cols());
    const Eigen::MatrixXd R = qr.matrixQR().topRows(kept).triangularView<Eigen::Upper>();
    // (Active: row 0 is the state's, solved by it. Fewer rows than columns: what is left is all.)
    const Eigen::Index first = std::min<Eigen::Index>(offset, kept);
    out.rows[static_cast<std::size_t>(j)] = R.block(first, offset, kept - first, tangent + 1);
  }
  return true;
}

// Where the set's Jacobian is rank deficient, the parameters with a component along its null space are
// not identifiable (it shows only a combination of them, e.g. Coulomb friction and offset of a motor
// that never reverses): their stddev and correlations are NaN and `unresolved` names them; the others
// get theirs from the pseudo-inverse, exact for them (they lie in the row space of J).
GroupEstimate estimate_group(const Linearization& lin, const ShootingProblem& problem, std::size_t from,
                             std::size_t to, const PlantParameters& p,
                             const std::vector<ReportedParameter>& names, double sigma2, std::size_t per_segment) {
  GroupEstimate g;
  const int tangent = lin.tangent;
  const int size = lin.size;
  const std::size_t np = names.size();
  Eigen::Index stacked = 0;
  for (std::size_t j = from; j < to; ++j) {
    stacked += lin.rows[j].rows();
    g.residuals += problem.segments[j].size();
  }
  Eigen::MatrixXd S(stacked, tangent + 1);
  Eigen::Index at = 0;
  for (std::size_t j = from; j < to; ++j) {
    S.middleRows(at, lin.rows[j].rows()) = lin.rows[j];
    at += lin.rows[j].rows();
  }
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(S);
  const Eigen::Index kept = std::min<Eigen::Index>(S.rows(), tangent + 1);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(tangent + 1, tangent + 1);
  R.topRows(kept) = qr.matrixQR().topRows(kept).triangularView<Eigen::Upper>();
  const Eigen::MatrixXd Rp = R.topLeftCorner(tangent, tangent);
  const Eigen::VectorXd q = R.col(tangent).head(tangent);
  const double rest = R(tangent, tangent);  // residual norm no plant change can remove
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Rp, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd& singular = svd.singularValues();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  g.stddev.assign(np, nan);
  g.correlation.assign(np, std::vector<double>(np, nan));
  g.values.assign(np, nan);
  Eigen::Index rank = 0;
  if (tangent > 0 && singular(0) > 0.0 && singular.allFinite())
    while (rank < singular.size() && singular(rank) > kRankTolerance * singular(0)) ++rank;
  const Eigen::MatrixXd V = svd.matrixV();
  // Gauss–Newton step in the scaled plant coordinates, minimum norm along the null space.
  const Eigen::VectorXd uq = svd.matrixU().leftCols(rank).transpose() * q;
  const Eigen::VectorXd step_scaled = -(V.leftCols(rank) * (uq.array() / singular.head(rank).array()).matrix());
  double remaining = rest * rest;
  for (Eigen::Index i = rank; i < tangent; ++i) {
    const double part = svd.matrixU().col(i).dot(q);
    remaining += part * part;
  }
  g.cost = 0.5 * remaining;
  if (sigma2 < 0.0) {
    const std::size_t unknowns = np + per_segment * (to - from);
    sigma2 = 2.0 * g.cost / (g.residuals > unknowns ? static_cast<double>(g.residuals - unknowns) : 1.0);
  }
  // Back to block coordinates.
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(size, size);  // (JᵀJ)⁺ of the block
  Eigen::VectorXd step = Eigen::VectorXd::Zero(size);
  Eigen::MatrixXd null_directions = Eigen::MatrixXd::Zero(size, tangent - rank);  // scaled, per block row
  {
    const Eigen::MatrixXd Vr = lin.norm.cwiseInverse().asDiagonal() * V.leftCols(rank);
    const Eigen::MatrixXd tangent_covariance =
        Vr * singular.head(rank).array().square().inverse().matrix().asDiagonal() * Vr.transpose();
    for (int a = 0; a < tangent; ++a) {
      const int ba = lin.block_of_tangent[static_cast<std::size_t>(a)];
      step(ba) = step_scaled(a) / lin.norm(a);
      // (A full-rank log has no null directions: an empty matrix's row() is an offset on a null
      // pointer, undefined behaviour that clang's UBSan reports.)
      if (tangent > rank) null_directions.row(ba) = V.block(a, rank, 1, tangent - rank);
      for (int b = 0; b < tangent; ++b) C(ba, lin.block_of_tangent[static_cast<std::size_t>(b)]) = tangent_covariance(a, b);
    }
  }
  // Reported parameter i = A_i · block; "static" = Vc + (Vs − Vc).
  const ParameterLayout layout = layout_of(problem.friction);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(np), size);
  double block[5];
  to_block(p, layout, block);
  const Eigen::Map<const Eigen::VectorXd> block_values(block, size);
  for (std::size_t i = 0; i < np; ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    A(row, layout.index_of(names[i].slot)) = 1.0;
    if (names[i].is_static()) A(row, layout.index_of(Slot::kCoulomb)) = 1.0;
  }
  const Eigen::VectorXd refit = A * (block_values + step);
  const Eigen::MatrixXd cov = sigma2 * A * C * A.transpose();
  // Resolved: the parameter's direction in the scaled plant coordinates has no component along the
  // null space (rounding leaves ~1e-12 on a resolved one, a collinear pair ~0.7).
  std::vector<bool> resolved(np, rank > 0);
  for (std::size_t i = 0; i < np && rank > 0 && rank < tangent; ++i) {
    Eigen::VectorXd direction = Eigen::VectorXd::Zero(size);  // A_i in scaled coordinates
    for (int a = 0; a < tangent; ++a) {
      const int ba = lin.block_of_tangent[static_cast<std::size_t>(a)];
      direction(ba) = A(static_cast<Eigen::Index>(i), ba) / lin.norm(a);
    }
    if (!(direction.norm() > 0.0)) continue;
    const double leakage = (null_directions.transpose() * direction).norm() / direction.norm();
    if (!(leakage <= kNullLeakage)) resolved[i] = false;
  }
  for (std::size_t i = 0; i < np; ++i) {
    if (!resolved[i]) {
      g.unresolved.push_back(i);
      continue;
    }
    const auto ii = static_cast<Eigen::Index>(i);
    g.values[i] = refit(ii);
    g.stddev[i] = std::sqrt(std::max(0.0, cov(ii, ii)));
  }
  for (std::size_t i = 0; i < np; ++i)
    for (std::size_t j = 0; j < np; ++j) {
      if (!resolved[i] || !resolved[j]) continue;
      const auto ii = static_cast<Eigen::Index>(i), jj = static_cast<Eigen::Index>(j);
      const double denom = std::sqrt(cov(ii, ii) * cov(jj, jj));
      g.correlation[i][j] = denom > 0.0 ? cov(ii, jj) / denom : (i == j ? 1.0 : 0.0);
    }
  return g;
}

bool covariance_from(const Linearization& lin, const ShootingProblem& problem, const PlantParameters& p,
                     const std::vector<ReportedParameter>& names, double sigma2, std::vector<double>& stddev,
                     std::vector<std::vector<double>>& correlation, std::vector<std::size_t>* unresolved) {
  GroupEstimate g = estimate_group(lin, problem, 0, problem.segments.size(), p, names, sigma2, 1);
  if (g.unresolved.size() == names.size()) return false;
  stddev = std::move(g.stddev);
  correlation = std::move(g.correlation);
  if (unresolved) *unresolved = std::move(g.unresolved);
  return true;
}

bool parameter_covariance(const ShootingProblem& problem, const PlantParameters& p, const std::vector<double>& omega0,
                          const std::vector<ReportedParameter>& names, double sigma2, std::vector<double>& stddev,
                          std::vector<std::vector<double>>& correlation, std::vector<std::size_t>* unresolved) {
  Linearization lin;
  return linearize(problem, p, omega0, lin) &&
         covariance_from(lin, problem, p, names, sigma2, stddev, correlation, unresolved);
}

Uncertainty uncertainty(const ShootingProblem& problem, const Fit& fit, const std::vector<ReportedParameter>& names) {
  Uncertainty u;
  const std::size_t np = names.size();
  u.sigma2 = residual_variance(problem, np, fit.cost);
  u.stddev.assign(np, std::numeric_limits<double>::quiet_NaN());
  u.correlation.assign(np, std::vector<double>(np, std::numeric_limits<double>::quiet_NaN()));
  u.linearized = linearize(problem, fit.p, fit.omega0, u.lin);
  u.available =
      u.linearized && covariance_from(u.lin, problem, fit.p, names, u.sigma2, u.stddev, u.correlation, &u.unresolved);
  if (!u.available) u.unresolved.clear();
  u.stddev_linearized = u.stddev;
  u.correlation_linearized = u.correlation;
  u.stddev_empirical.assign(np, std::numeric_limits<double>::quiet_NaN());
  u.source.assign(np, StddevSource::kLinearized);
  if (!u.available) return u;
  const EmpiricalCovariance empirical = empirical_covariance(u.lin, problem, names, u.unresolved);
  u.groups = empirical.groups;
  u.stddev_empirical = empirical.stddev;
  choose_uncertainty(u.stddev_linearized, u.correlation_linearized, empirical, u.stddev, u.correlation, u.source);
  return u;
}

}  // namespace motortune::identification
