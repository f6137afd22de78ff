// Identification stage "initial guess" (initial_guess.hpp).
#include "initial_guess.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "exact_model.hpp"
#include "motortune/error.hpp"

namespace motortune::identification {

std::vector<double> central_difference(const std::vector<double>& t, const std::vector<double>& v, std::size_t m) {
  const std::size_t n = v.size();
  std::vector<double> d(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t a = k >= m ? k - m : 0;
    const std::size_t b = std::min(n - 1, k + m);
    d[k] = b > a ? (v[b] - v[a]) / (t[b] - t[a]) : 0.0;
  }
  return d;
}

std::vector<double> moving_average(const std::vector<double>& v, std::size_t m) {
  const std::size_t n = v.size();
  std::vector<double> prefix(n + 1, 0.0);
  for (std::size_t k = 0; k < n; ++k) prefix[k + 1] = prefix[k] + v[k];
  std::vector<double> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t a = k >= m ? k - m : 0;
    const std::size_t b = std::min(n - 1, k + m);
    out[k] = (prefix[b + 1] - prefix[a]) / static_cast<double>(b + 1 - a);
  }
  return out;
}

Derivatives differences(const FitData& data, OutputKind kind, std::size_t m) {
  Derivatives d;
  std::vector<double> all;
  for (const Series& s : data.series) {
    d.omega.push_back(kind == OutputKind::kPosition ? central_difference(s.t, s.y, m) : moving_average(s.y, m));
    d.accel.push_back(central_difference(s.t, d.omega.back(), m));
    all.insert(all.end(), d.omega.back().begin(), d.omega.back().end());
  }
  // The scale of the motion, over the samples that move: a closed-loop log rests most of the time
  // (stuck by friction, encoder still), and a percentile over all samples came out exactly 0 (ε = 0,
  // the smooth friction's slope infinite, non-finite residuals: bundled pd_z06_wn15.csv) or a single
  // count per window (ε 100× too small: pid_p0_1.csv fitted K 22 % low).
  std::vector<double> moving;
  for (double w : all)
    if (w != 0.0) moving.push_back(w);
  d.velocity_scale = std::max(quantile_abs(moving, 0.9), 1e-300);
  return d;
}

std::vector<std::vector<double>> delayed_input_prefix(const FitData& data, double delay) {
  std::vector<std::vector<double>> out;
  for (const Series& s : data.series) {
    const std::size_t n = s.t.size();
    std::vector<double> prefix(n + 1, 0.0);
    // (A cursor instead of Series::input's binary search per sample: the same row, as t_k − delay
    // only grows; the search was 8 % of identify on the benchmark log.)
    std::size_t j = n > 0 ? s.input_index(s.t[0] - delay) : 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double time = s.t[k] - delay;
      while (j + 1 < s.ti.size() && s.ti[j + 1] <= time + s.tolerance) ++j;
      prefix[k + 1] = prefix[k] + s.ui[j];
    }
    out.push_back(std::move(prefix));
  }
  return out;
}

bool linear_guess(const FitData& data, const Derivatives& der, const IdentifyOptions& options, std::size_t m,
                  double delay, PlantParameters& p) {
  return linear_guess(data, der, options, m, delayed_input_prefix(data, delay), p);
}

bool linear_guess(const FitData& data, const Derivatives& der, const IdentifyOptions& options, std::size_t m,
                  const std::vector<std::vector<double>>& input_prefix, PlantParameters& p) {
  const bool use_sign = options.friction != FrictionModel::kNone;
  const bool use_bias = options.fit_offset || options.friction == FrictionModel::kAsymmetric;
  const int columns = 2 + (use_sign ? 1 : 0) + (use_bias ? 1 : 0);
  const double moving = 0.05 * der.velocity_scale;
  Eigen::Matrix4d ata = Eigen::Matrix4d::Zero();
  Eigen::Vector4d atb = Eigen::Vector4d::Zero();
  std::size_t rows = 0;
  for (std::size_t i = 0; i < data.series.size(); ++i) {
    const Series& s = data.series[i];
    const std::size_t n = s.u.size();
    const std::vector<double>& prefix = input_prefix[i];
    for (std::size_t k = m; k + m < n; ++k) {
      const double w = der.omega[i][k];
      if (std::fabs(w) < moving) continue;  // at rest the friction force is unknown
      Eigen::Vector4d row = Eigen::Vector4d::Zero();
      int c = 0;
      row(c++) = (prefix[k + m + 1] - prefix[k - m]) / static_cast<double>(2 * m + 1);
      row(c++) = der.accel[i][k];
      if (use_sign) row(c++) = w > 0.0 ? 1.0 : -1.0;
      if (use_bias) row(c++) = 1.0;
      ata.noalias() += row * row.transpose();
      atb.noalias() += row * w;
      ++rows;
    }
  }
  if (rows < static_cast<std::size_t>(columns) * 5) return false;
  const Eigen::MatrixXd A = ata.topLeftCorner(columns, columns);
  const Eigen::VectorXd b = atb.head(columns);
  const Eigen::VectorXd x = A.ldlt().solve(b);
  if (!x.allFinite()) return false;
  int c = 0;
  const double K = x(c++);
  const double tau = -x(c++);
  const double kvc = use_sign ? -x(c++) : 0.0;
  const double koff = use_bias ? -x(c++) : 0.0;
  if (K == 0.0) return false;
  const double vc = kvc / K, off = koff / K;
  p = PlantParameters{};
  p.K = K;
  p.tau = tau;
  if (options.friction == FrictionModel::kAsymmetric) {
    p.coulomb_positive = vc + off;  // (offset ≡ (Vc+ − Vc−)/2, see identify.hpp)
    p.coulomb_negative = vc - off;
  } else {
    p.coulomb = vc;
    p.offset = off;
  }
  return true;
}

void clamp_guess(PlantParameters& p, const IdentifyOptions& options, double Ts, double span) {
  p.tau = std::clamp(p.tau, 2.0 * Ts, std::max(4.0 * Ts, span));
  p.coulomb = std::max(0.0, p.coulomb);
  p.coulomb_positive = std::max(0.0, p.coulomb_positive);
  p.coulomb_negative = std::max(0.0, p.coulomb_negative);
  p.static_excess = options.friction == FrictionModel::kStiction ? 0.1 * p.coulomb : 0.0;
  if (options.friction == FrictionModel::kNone) p.coulomb = 0.0;
  if (!options.fit_offset) p.offset = 0.0;
}

double shooting_cost(const FitData& data, const Derivatives& der, double delay, const PlantParameters& p,
                     FrictionModel friction, OutputKind kind) {
  if (!(p.K > 0.0) || !(p.tau > 0.0) || !all_finite(p)) return std::numeric_limits<double>::infinity();
  const PlantModel m = exact_plant(p, friction);
  double sse = 0.0;
  std::vector<double> yhat;
  for (const Segment& seg : data.segments)
    sse += segment_sse(m, data.series[seg.series], seg, delay, der.omega[seg.series][seg.begin], kind, yhat);
  return std::isfinite(sse) ? sse : std::numeric_limits<double>::infinity();
}

DelayRange delay_range(const IdentifyOptions& options) {
  if (options.delay_samples >= 0) return {options.delay_samples, options.delay_samples};
  return {0, options.max_delay_samples};
}

double delay_step(const FitData& data) { return data.sample_time; }

double guess_horizon(const IdentifyOptions& options, double sample_time) {
  return options.horizon > 0.0 ? options.horizon : std::max(0.5, 20.0 * sample_time);
}

InitialGuess initial_guess(const FitData& data, const IdentifyOptions& options, const DelayRange& delays) {
  const double Ts = data.sample_time;
  double span = 0.0;
  std::size_t shortest = std::numeric_limits<std::size_t>::max();
  for (const Series& s : data.series) {
    span = std::max(span, s.t.back() - s.t.front());
    shortest = std::min(shortest, s.t.size());
  }
  const FrictionModel friction = options.friction;
  const OutputKind kind = options.output_kind;
  InitialGuess best;
  best.cost = std::numeric_limits<double>::infinity();
  // The filter span, at the shortest delay. (Delays in steps of the median row interval.)
  const double step = delay_step(data);
  best.delay_index = delays.min;
  best.delay = delays.min * step;
  const std::vector<std::vector<double>> at_shortest = delayed_input_prefix(data, best.delay);
  for (std::size_t m : {1, 2, 3, 5, 8, 12, 20, 30, 50}) {
    if (4 * (2 * m + 1) > shortest) break;
    Derivatives der = differences(data, kind, m);
    PlantParameters p;
    if (!linear_guess(data, der, options, m, at_shortest, p) || !(p.K > 0.0)) continue;
    clamp_guess(p, options, Ts, span);
    const double cost = shooting_cost(data, der, best.delay, p, friction, kind);
    if (cost < best.cost) {
      best.cost = cost;
      best.span = m;
      best.p = p;
      best.derivatives = std::move(der);
    }
  }
  if (best.span == 0) {
    // Nothing usable: either no motion to regress on, or the output moves against the input.
    const Derivatives der = differences(data, kind, 2);
    PlantParameters p;
    if (linear_guess(data, der, options, 2, best.delay, p) && p.K < 0.0) {
      throw DataError(data.series.front().source->source +
                      ": the output moves against the input (negative gain); check the wiring or pass "
                      "--output-scale with a negative factor");
    }
    throw DataError(data.series.front().source->source +
                    ": the motor hardly moves in this log; a fit needs stretches of clear motion");
  }
  // The delay, at that span.
  for (int d = delays.min + 1; d <= delays.max; ++d) {
    PlantParameters p;
    if (!linear_guess(data, best.derivatives, options, best.span, d * step, p) || !(p.K > 0.0)) continue;
    clamp_guess(p, options, Ts, span);
    const double cost = shooting_cost(data, best.derivatives, d * step, p, friction, kind);
    if (cost < best.cost) {
      best.cost = cost;
      best.delay_index = d;
      best.delay = d * step;
      best.p = p;
    }
  }
  return best;
}

}  // namespace motortune::identification
