// motortune — plant identification with Ceres (the only translation unit that includes Ceres).
//
// Steps of identify():
//   1. check and window the experiments; median sampling interval; shooting segments;
//   2. initial guess by linear least squares on filtered differences; the filter span and then the
//      delay are chosen among candidates by the exact model's simulated (shooting) cost;
//   3. multiple-shooting output-error fit (smooth friction, automatic derivatives, DENSE_SCHUR with the
//      segment states eliminated, inner iterations over the states) in two stages of ε: a smoother
//      one (3ε; on a long log on a stratified subset of the segments) on which the delay is
//      hill-climbed by whole samples (probes of a few warm iterations), then the final one at ε on
//      all segments;
//   4. covariance (SVD of the column-scaled Jacobian, reduced segment by segment, scaled by the
//      residual variance), correlation, split-half consistency, warnings;
//   5. exact-model (KarnoppMotor) fit figures and traces on the same segments.
#include "motortune/identify.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <glog/logging.h>

#include "motortune/error.hpp"

namespace motortune {
namespace {

// Canonical parameters p = (K, τ, c1, c2, offset); the meaning of c1, c2 per FrictionModel (see
// smooth_plant); the Ceres block holds only the slots a model uses (kSlots).
constexpr int kParameters = 5;
constexpr std::size_t kMinSamples = 20;
constexpr double kGapFactor = 5.0;             // an interval this many medians long splits a segment
constexpr double kEpsilonFraction = 5e-4;      // ε = this × velocity scale (Monte Carlo: bias < 0.2σ)
constexpr double kStribeckFactor = 10.0;       // ωs = this × ε
constexpr double kSubstepFraction = 0.1;       // integrator sub-step ≤ this × τ̂
constexpr double kCorrelationWarning = 0.99;
// σ_min/σ_max of the column-scaled Jacobian below which it is rank deficient: far above the SVD's
// rounding (1e-16), low enough that a nearly collinear pair (Coulomb and offset when the motor never
// reverses) still gets its covariance and the correlation warning.
constexpr double kRankTolerance = 1e-10;
// A parameter whose (scaled) direction has more than this component along the null space of the
// Jacobian is not identifiable; far above rounding, far below a collinear pair's ~0.7.
constexpr double kNullLeakage = 1e-6;
constexpr double kGainFloor = 1e-6;            // K ≥ this × the initial guess's K (> 0, see plant.hpp)
// A change of static friction that moves the squared error by less than this × σ² is not seen by
// the log (a 2-σ change of one parameter moves it by 4 σ²); probed in 2 × this many steps
// (check_static_friction).
constexpr double kStaticResolution = 4.0;
constexpr int kStaticProbes = 8;
constexpr double kCoarseEpsilon = 3.0;         // ε multiplier of the first (delay-search) stage
// Ceres' default first trust region. A fit that starts where another ended starts with that one's
// final region instead: from the default, the warm final fit of a 25,000-sample closed-loop log
// rejected 6 steps (each a full residual evaluation and inner iterations) before its first success.
constexpr double kColdRadius = 1e4;
constexpr int kProbeIterations = 3;            // warm iterations that judge a delay candidate
// A shorter delay is preferred while its cost is at most this fraction above the lowest: on the bundled
// closed-loop logs spurious delays gained 0.08–2 % (quantized residuals, far from white), a real one
// gains far more per sample on any log that resolves it.
constexpr double kDelayPreference = 0.02;
// Split-half check: K or τ refitted on each half of the segments that differ by more than this many
// combined σ and by more than kConsistencyRelative of the value flag a log the model does not explain.
constexpr double kConsistencySigmas = 5.0;
constexpr double kConsistencyRelative = 0.1;
constexpr double kConsistencyMotion = 0.2;     // … when each half holds this share of the moving samples
constexpr double kCoarseTolerance = 1e-6;      // relative cost change ending the coarse stage
constexpr double kFineTolerance = 1e-8;        // … and the final stage
constexpr int kStallIterations = 10;           // a fit whose cost changed by less than
constexpr double kStallTolerance = 1e-6;       // … this (relative) over that many iterations converged
constexpr int kCrossingSubsteps = 8;           // sub-steps per interval where the velocity may reverse
constexpr std::size_t kMinSegmentSamples = 4;
constexpr double kRestFraction = 0.05;         // |ω̂| below this × velocity scale: at rest
constexpr double kStatePriorFraction = 0.01;   // σ of the rest-start state prior, × velocity scale
constexpr std::size_t kCoarseSamples = 6000;   // the coarse stage and delay search fit about this many
// A cost change below this × σ² (σ² ≈ 2 cost/m) ends a fit: were the remaining gain that small, no
// parameter would be more than sqrt(2 × this) ≈ 0.05 of its σ from the optimum.
constexpr double kCostResolution = 1e-3;

double scalar(double x) { return x; }
template <typename T, int N>
double scalar(const ceres::Jet<T, N>& x) {
  return x.a;
}

std::string format_number(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

// "SOURCE:LINE:COLUMN" of sample i in column `column` of an experiment.
std::string where(const Experiment& e, std::size_t i, std::size_t column) {
  std::string s = e.source;
  if (!e.line.empty() && i < e.line.size()) {
    s += ":" + std::to_string(e.line[i]);
    if (column > 0) s += ":" + std::to_string(column);
  } else {
    s += ": sample " + std::to_string(i + 1);
  }
  return s;
}

std::string column_name(const char* what, std::size_t column) {
  return column > 0 ? std::string(what) + " (column " + std::to_string(column) + ")" : std::string(what);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double quantile_abs(const std::vector<double>& v, double q) {
  std::vector<double> a;
  a.reserve(v.size());
  for (double x : v) a.push_back(std::fabs(x));
  if (a.empty()) return 0.0;
  const auto index = static_cast<std::size_t>(q * static_cast<double>(a.size() - 1));
  std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(index), a.end());
  return a[index];
}

// ---------------------------------------------------------------------------------------------------
// Data prepared for fitting.

struct Segment {
  std::size_t series = 0;
  std::size_t begin = 0;  // first sample
  std::size_t end = 0;    // one past the last sample
};

struct Series {
  const Experiment* source = nullptr;
  std::vector<double> t, u, y;
  std::vector<double> omega;    // velocity estimate (smoothed differences, or y for velocity logs)
  std::vector<double> shifted;  // u_{k−d} for the current delay candidate
  std::vector<int> substeps;    // sub-steps of the smooth model over [t_k, t_{k+1}] (plan_substeps)
};

struct Prepared {
  std::vector<Series> series;
  std::vector<Segment> segments;
  double sample_time = 0.0;
  double horizon = 0.0;
};

// Parameters of the smooth model from p, per friction model.
template <typename T>
SmoothPlant<T> smooth_plant(const T* p, FrictionModel friction) {
  SmoothPlant<T> plant{p[0], p[1], T(0.0), T(0.0), p[4]};
  switch (friction) {
    case FrictionModel::kNone:
      break;
    case FrictionModel::kCoulomb:
      plant.coulomb = p[2];
      plant.static_friction = p[2];
      break;
    case FrictionModel::kStiction:
      plant.coulomb = p[2];
      plant.static_friction = p[2] + p[3];
      break;
    case FrictionModel::kAsymmetric:
      plant.coulomb = T(0.5) * (p[2] + p[3]);
      plant.static_friction = plant.coulomb;
      plant.offset = p[4] + T(0.5) * (p[2] - p[3]);
      break;
  }
  return plant;
}

PlantModel exact_plant(const double* p, FrictionModel friction) {
  const SmoothPlant<double> s = smooth_plant(p, friction);
  PlantModel m;
  m.K = s.K;
  m.tau = s.tau;
  m.coulomb = std::max(0.0, s.coulomb);
  m.static_friction = std::max(m.coulomb, s.static_friction);
  m.offset = s.offset;
  return m;
}

// Layout of the Ceres parameter block per friction model: block entry i is canonical slot
// kSlots[model][i] of p = (K, τ, c1, c2, offset). Only what a model uses enters the block, so the
// Jets stay short (1 segment state + 3..5 parameters).
constexpr int kSlots[4][5] = {{0, 1, 4, -1, -1},   // none: K, τ, offset
                              {0, 1, 2, 4, -1},    // coulomb: K, τ, Vc, offset
                              {0, 1, 2, 3, 4},     // stiction: K, τ, Vc, Vs − Vc, offset
                              {0, 1, 2, 3, -1}};   // asymmetric: K, τ, Vc+, Vc−
constexpr int kBlockSize[4] = {3, 4, 5, 4};

int model_index(FrictionModel friction) { return static_cast<int>(friction); }

// ωs of the smooth model. Only the stiction model has Vs above Vc; in the others Vs ≡ Vc, the bump's
// term vanishes identically, and ωs = 0 skips its exponential.
double stribeck_velocity(FrictionModel friction, double epsilon) {
  return friction == FrictionModel::kStiction ? kStribeckFactor * epsilon : 0.0;
}

// Whether the final fit (and the covariance) uses the exact Karnopp integrator. With Vs = Vc the exact
// trajectory is continuous and piecewise smooth in the parameters, and the fit then has no model error
// at all; the smooth model's creep at rest (ω = ε·atanh(v/Vc) while stuck) biased a closed-loop PD
// log, which rests mostly with |v| just below Vc, by 1 mrad rms: τ −2.4σ over 100 seeds. Only the
// static excess Vs − Vc has no derivative in the exact model (it acts through stick decisions), so
// the stiction model stays smooth.
bool exact_fit(FrictionModel friction) { return friction != FrictionModel::kStiction; }

// Residuals of one shooting segment: ŷ_k − y_k, ŷ simulated (smooth model, or the exact integrator
// when `exact`) from the segment's own initial state. The state block is ω0 alone: θ enters the model additively (θ_k = θ0 + θ̃_k,
// nothing feeds back from θ), so the optimal θ0 = mean(y − θ̃) is eliminated in closed form
// (variable projection) — exact, and one Jet dimension less per sample.
// Sub-steps of the interval of length h that starts at velocity ω under input u (double: decided
// on values, never differentiated). Where the velocity may reach zero within the interval (|ω| below
// what the largest acceleration covers in h), the friction switches: it is resolved with
// crossing_substeps finer steps, or the crossing lags by a step and biases τ and the friction.
int interval_substeps(const SmoothPlant<double>& plant, double omega, double u, double h, double substep,
                      const Regularization& reg, int crossing_substeps) {
  int substeps = std::max(1, static_cast<int>(std::ceil(h / substep - 1e-9)));
  const double w = std::fabs(omega);
  const double acceleration =
      (std::fabs(plant.K) * (std::fabs(u) + std::fabs(plant.offset) + std::fabs(plant.static_friction)) + w) /
      plant.tau;
  // At rest with a drive the static friction holds (|v| ≤ Vs), the motor sticks and the smooth model
  // sits at its creep equilibrium, which one step resolves: nothing to refine. (A closed loop rests
  // mostly with |v| just below Vc, where the controller left it.)
  const bool stuck = w < 10.0 * reg.epsilon && std::fabs(u - plant.offset) < plant.static_friction;
  if (w < acceleration * h && !stuck) substeps *= crossing_substeps;
  return substeps;
}

template <int kBlock>
struct SegmentResidual {
  const double* t;
  const double* u;  // shifted input
  const double* y;
  const int* substeps;  // sub-steps of each interval (the plan, see plan_substeps)
  int n;
  FrictionModel friction;
  OutputKind kind;
  Regularization reg;
  double huber;    // 0 = none
  bool exact;      // the exact Karnopp integrator (ExactIntegrator) instead of the smooth model

  template <typename T>
  T robust(const T& r) const {
    using std::sqrt;
    if (huber <= 0.0) return r;
    const double a = std::fabs(scalar(r));
    if (a <= huber) return r;
    // ρ(r²) = 2δ|r| − δ²; returning sign(r)·sqrt(ρ) makes ½Σ r̃² the Huber cost.
    const T magnitude = sqrt(T(2.0 * huber) * (r < T(0.0) ? -r : r) - T(huber * huber));
    return r < T(0.0) ? -magnitude : magnitude;
  }

  template <typename T>
  bool operator()(const T* state, const T* block, T* residual) const {
    T p[5] = {T(0.0), T(0.0), T(0.0), T(0.0), T(0.0)};
    for (int i = 0; i < kBlock; ++i) p[kSlots[model_index(friction)][i]] = block[i];
    const SmoothPlant<T> plant = smooth_plant(p, friction);
    const bool position = kind == OutputKind::kPosition;
    T theta(0.0);
    T omega = state[0];
    residual[0] = (position ? theta : omega) - T(y[0]);
    auto simulate = [&](auto&& advance) {  // advance(k): over [t_{k−1}, t_k]
      for (int k = 1; k < n; ++k) {
        advance(k);
        residual[k] = (position ? theta : omega) - T(y[k]);
      }
    };
    if (exact) {
      ExactIntegrator<T> integrator(plant);
      simulate([&](int k) { integrator.advance(theta, omega, u[k - 1], t[k] - t[k - 1]); });
    } else {
      SmoothIntegrator<T> integrator(plant, reg);
      simulate([&](int k) { integrator.advance(theta, omega, u[k - 1], t[k] - t[k - 1], substeps[k - 1]); });
    }
    if (position) {
      T mean(0.0);
      for (int k = 0; k < n; ++k) mean += residual[k];
      mean /= T(static_cast<double>(n));
      for (int k = 0; k < n; ++k) residual[k] -= mean;
    }
    if (huber > 0.0)
      for (int k = 0; k < n; ++k) residual[k] = robust(residual[k]);
    return true;
  }
};

// Centered difference of v over ±m samples with the real intervals (one-sided at the ends).
std::vector<double> central_difference(const std::vector<double>& t, const std::vector<double>& v,
                                       std::size_t m) {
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

// Exact-model simulation of one segment from ω0 (θ starts at 0 and is then shifted by the optimal
// θ0 = mean(y − θ̃) for position logs, as in the fit); writes ŷ into `out` (size n).
void simulate_exact(const PlantModel& m, const Series& s, const Segment& seg, double omega0,
                    OutputKind kind, double* out) {
  const KarnoppMotor motor(m);
  MotorState x;
  x.velocity = omega0;
  const std::size_t n = seg.end - seg.begin;
  for (std::size_t k = seg.begin; k < seg.end; ++k) {
    out[k - seg.begin] = kind == OutputKind::kPosition ? x.position : x.velocity;
    if (k + 1 < seg.end) x = motor.advance(x, s.shifted[k] - m.offset, s.t[k + 1] - s.t[k]);
  }
  if (kind != OutputKind::kPosition) return;
  double theta0 = 0.0;
  for (std::size_t k = 0; k < n; ++k) theta0 += s.y[seg.begin + k] - out[k];
  theta0 /= static_cast<double>(n);
  for (std::size_t k = 0; k < n; ++k) out[k] += theta0;
}

// Σ (ŷ − y)² of one segment simulated exactly from ω0 (simulate_exact; `yhat` is scratch).
double segment_sse(const PlantModel& m, const Series& s, const Segment& seg, double omega0, OutputKind kind,
                   std::vector<double>& yhat) {
  yhat.resize(seg.end - seg.begin);
  simulate_exact(m, s, seg, omega0, kind, yhat.data());
  double sse = 0.0;
  for (std::size_t k = seg.begin; k < seg.end; ++k) sse += (yhat[k - seg.begin] - s.y[k]) * (yhat[k - seg.begin] - s.y[k]);
  return sse;
}

// Whether a segment starts held at rest: the data's velocity below `rest_velocity` and a drive
// |u − offset| its static friction holds (the StatePrior's segments; the exact fit starts them at 0).
bool starts_held(const Series& s, const Segment& seg, double rest_velocity, double offset, double static_friction) {
  return std::fabs(s.omega[seg.begin]) < rest_velocity && std::fabs(s.shifted[seg.begin] - offset) <= static_friction;
}

void shift_inputs(Prepared& data, int delay) {
  for (Series& s : data.series) {
    s.shifted.resize(s.u.size());
    for (std::size_t k = 0; k < s.u.size(); ++k) {
      s.shifted[k] = s.u[k >= static_cast<std::size_t>(delay) ? k - static_cast<std::size_t>(delay) : 0];
    }
  }
}

// Sum of squared exact-model residuals over all segments, each started from the data's velocity
// estimate: the cheap criterion that picks the initial guess among candidates.
double shooting_cost(Prepared& data, const double* p, FrictionModel friction, OutputKind kind) {
  if (!(p[0] > 0.0) || !(p[1] > 0.0) || !std::isfinite(p[0] + p[1] + p[2] + p[3] + p[4]))
    return std::numeric_limits<double>::infinity();
  const PlantModel m = exact_plant(p, friction);
  double sse = 0.0;
  std::vector<double> yhat;
  for (const Segment& seg : data.segments)
    sse += segment_sse(m, data.series[seg.series], seg, data.series[seg.series].omega[seg.begin], kind, yhat);
  return std::isfinite(sse) ? sse : std::numeric_limits<double>::infinity();
}

// ---------------------------------------------------------------------------------------------------
// Initial guess: ω = K ū − τ ω' − K Vc sign ω − K offset over moving samples, by least squares on
// differences filtered over ±m samples (ū: the delayed input averaged over the same window).

struct Derivatives {
  std::vector<std::vector<double>> omega, accel;
  double velocity_scale = 1.0;
};

Derivatives differences(const Prepared& data, OutputKind kind, std::size_t m) {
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

// Returns false when the regression is singular (too little motion).
bool linear_guess(const Prepared& data, const Derivatives& der, const IdentifyOptions& options,
                  std::size_t m, int delay, double* p) {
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
    std::vector<double> prefix(n + 1, 0.0);
    for (std::size_t k = 0; k < n; ++k)
      prefix[k + 1] = prefix[k] + s.u[k >= static_cast<std::size_t>(delay) ? k - static_cast<std::size_t>(delay) : 0];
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
  p[0] = K;
  p[1] = tau;
  p[2] = vc;
  p[3] = 0.0;
  p[4] = off;
  if (options.friction == FrictionModel::kAsymmetric) {
    p[2] = vc + off;  // Vc+ (see header: offset ≡ (Vc+ − Vc−)/2)
    p[3] = vc - off;  // Vc−
    p[4] = 0.0;
  }
  return true;
}

// Projects a raw guess onto the model's domain.
void clamp_guess(double* p, const IdentifyOptions& options, double Ts, double span) {
  p[1] = std::clamp(p[1], 2.0 * Ts, std::max(4.0 * Ts, span));
  p[2] = std::max(0.0, p[2]);
  p[3] = std::max(0.0, p[3]);
  if (options.friction == FrictionModel::kStiction) p[3] = 0.1 * p[2];
  if (options.friction == FrictionModel::kNone) p[2] = p[3] = 0.0;
  if (!options.fit_offset) p[4] = 0.0;
}

// ---------------------------------------------------------------------------------------------------

struct Fit {
  double p[kParameters] = {0.0, 0.0, 0.0, 0.0, 0.0};
  std::vector<double> omega0;  // segment initial velocities
  double cost = 0.0;
  int iterations = 0;
  ceres::TerminationType termination = ceres::FAILURE;
  std::string message;
  double radius = kColdRadius;  // Levenberg–Marquardt trust region at the end, to warm-start the next fit
};

struct Setup {
  Prepared& data;
  const IdentifyOptions& options;
  Regularization reg;
  double substep = 0.0;
  double tau_lower = 0.0;
  double gain_lower = 0.0;     // K > 0, the plant's sign convention (a stop short of 0) [out/(in·s)]
  double state_prior = 0.0;    // weight of the stuck segment states' prior residuals [s] (0: none)
  double rest_velocity = 0.0;  // |ω̂| below which a segment starts at rest [out/s]
  double hold_offset = 0.0;    // offset and static friction of the initial guess: the motor at rest
  double hold_friction = 0.0;  // … sticks while |u − offset| ≤ static friction [in]
  bool exact = false;          // fit with the exact integrator (not the smooth model)
};

// Prior s·(ω0 − ω̂) on the initial velocity of a segment that starts stuck (at rest, |ω̂| below
// rest_velocity, with a drive the static friction holds), ω̂ the data's velocity estimate. There the
// true velocity is 0 and stays 0, and ω0 hardly shows in the output: a friction-braked blip whose
// size goes with ω0², a degenerate nuisance that fits noise and quantization steps (a closed loop
// rests most of the time, and a 25,000-sample log has dozens of such segment starts). Free, those
// states crept for tens of iterations of Levenberg–Marquardt; the prior holds them at the data
// (σ kStatePriorFraction × the velocity scale), and has no weight where the output determines ω0.
// (A motor at rest but driven beyond its friction starts to move at once: no prior there, its
// state is determined by the data.) The smooth stages only: the exact fit starts such segments at
// ω0 = 0, where they stay.
struct StatePrior {
  double estimate;  // ω̂ [out/s]
  double weight;    // s [s]
  template <typename T>
  bool operator()(const T* state, T* residual) const {
    residual[0] = T(weight) * (state[0] - T(estimate));
    return true;
  }
};

// The sub-step plan: each interval's count (interval_substeps) decided on the smooth model's
// trajectory at (p, ω0) at the start of a fit and then held while the optimizer iterates, so that the
// cost is a smooth function of the parameters (decided at every evaluation, the count switched with
// them and the cost jumped at each switch). Each fit starts from the previous one's result, so the
// final plan is decided next to the optimum.
void plan_substeps(const Setup& setup, const double* p, const std::vector<double>& omega0) {
  Prepared& data = setup.data;
  const SmoothPlant<double> plant = smooth_plant(p, setup.options.friction);
  for (Series& s : data.series) s.substeps.assign(s.t.size(), 1);
  if (setup.exact) return;  // (the exact integrator takes no sub-steps)
  for (std::size_t j = 0; j < data.segments.size(); ++j) {
    const Segment& seg = data.segments[j];
    Series& s = data.series[seg.series];
    double theta = 0.0, omega = omega0[j];
    SmoothIntegrator<double> integrator(plant, setup.reg);
    std::vector<int>& plan = s.substeps;
    for (std::size_t k = seg.begin; k + 1 < seg.end; ++k) {
      const double h = s.t[k + 1] - s.t[k];
      plan[k] = interval_substeps(plant, omega, s.shifted[k], h, setup.substep, setup.reg, kCrossingSubsteps);
      integrator.advance(theta, omega, s.shifted[k], h, plan[k]);
    }
  }
}

template <int kBlock>
void add_segments(ceres::Problem& problem, const Setup& setup, double* block, std::vector<double>& omega0) {
  for (std::size_t j = 0; j < setup.data.segments.size(); ++j) {
    const Segment& seg = setup.data.segments[j];
    const Series& s = setup.data.series[seg.series];
    const int n = static_cast<int>(seg.end - seg.begin);
    auto* f = new SegmentResidual<kBlock>{&s.t[seg.begin], &s.shifted[seg.begin], &s.y[seg.begin],
                                          &s.substeps[seg.begin], n, setup.options.friction,
                                          setup.options.output_kind, setup.reg, setup.options.huber_scale,
                                          setup.exact};
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<SegmentResidual<kBlock>, ceres::DYNAMIC, 1, kBlock>(f, n), nullptr,
        &omega0[j], block);
    if (!setup.exact && setup.state_prior > 0.0 &&
        starts_held(s, seg, setup.rest_velocity, setup.hold_offset, setup.hold_friction))
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<StatePrior, 1, 1>(
                                   new StatePrior{s.omega[seg.begin], setup.state_prior}),
                               nullptr, &omega0[j]);
  }
}

void to_block(const double* p, FrictionModel friction, double* block) {
  for (int i = 0; i < kBlockSize[model_index(friction)]; ++i) block[i] = p[kSlots[model_index(friction)][i]];
}
void from_block(const double* block, FrictionModel friction, double* p) {
  for (int i = 0; i < kBlockSize[model_index(friction)]; ++i) p[kSlots[model_index(friction)][i]] = block[i];
}

// Adds the residual blocks; `block` (5 doubles, first kBlockSize used) and omega0 must outlive it.
void build(ceres::Problem& problem, const Setup& setup, double* block, std::vector<double>& omega0,
           bool parameters_constant) {
  const FrictionModel friction = setup.options.friction;
  const int size = kBlockSize[model_index(friction)];
  switch (size) {
    case 3: add_segments<3>(problem, setup, block, omega0); break;
    case 4: add_segments<4>(problem, setup, block, omega0); break;
    default: add_segments<5>(problem, setup, block, omega0); break;
  }
  if (parameters_constant) {
    problem.SetParameterBlockConstant(block);
    return;
  }
  problem.SetParameterLowerBound(block, 0, setup.gain_lower);
  problem.SetParameterLowerBound(block, 1, setup.tau_lower);
  for (int i = 0; i < size; ++i) {
    const int slot = kSlots[model_index(friction)][i];
    if (slot == 2 || slot == 3) problem.SetParameterLowerBound(block, i, 0.0);
    if (slot == 4 && !setup.options.fit_offset)
      problem.SetManifold(block, new ceres::SubsetManifold(size, {i}));
  }
}

ceres::Solver::Options solver_options(const IdentifyOptions& options, double* block,
                                      std::vector<double>& omega0) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_SCHUR;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (double& w : omega0) ordering->AddElementToGroup(&w, 0);  // eliminated first
  ordering->AddElementToGroup(block, 1);
  o.linear_solver_ordering = ordering;
  o.max_num_iterations = options.max_iterations;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  // Relative cost change 1e-8 moves the parameters by ~1e-4·sqrt(N) of their σ: far below noise.
  o.function_tolerance = 1e-8;
  o.gradient_tolerance = 1e-12;
  o.parameter_tolerance = 1e-8;
  // No projected line search at the bounds: Ceres runs one on every step of a bounded problem, and
  // with the default cubic interpolation it evaluated the Jacobian at each trial point (three
  // Jacobians per iteration). The bounds still hold: every step is projected onto them.
  o.max_num_line_search_step_size_iterations = 0;
  return o;
}

Fit solve(const Setup& setup, const double* p0, const std::vector<double>& omega0, int max_iterations,
          double function_tolerance = kFineTolerance, double initial_radius = kColdRadius) {
  Fit fit;
  std::copy(p0, p0 + kParameters, fit.p);
  fit.omega0 = omega0;
  double block[kParameters];
  to_block(fit.p, setup.options.friction, block);
  plan_substeps(setup, fit.p, fit.omega0);
  ceres::Problem problem;
  build(problem, setup, block, fit.omega0, false);
  ceres::Solver::Options o = solver_options(setup.options, block, fit.omega0);
  // Inner iterations: after each step every segment state is refitted on its own (they are
  // independent given the plant), the nonlinear part of a variable projection. Jointly, the damping
  // is common to all states, and a few whose effect is nonlinear (a stop or a reversal right after
  // the segment start) held back the step of all: 16 iterations of the final fit and 10 rejected
  // steps on a 25,000-sample closed-loop log, 3 with inner iterations, at the same optimum.
  o.use_inner_iterations = true;
  auto inner = std::make_shared<ceres::ParameterBlockOrdering>();
  for (double& w : fit.omega0) inner->AddElementToGroup(&w, 0);
  o.inner_iteration_ordering = inner;
  o.max_num_iterations = max_iterations;
  o.initial_trust_region_radius = initial_radius;
  std::size_t rows = 0;
  for (const Segment& seg : setup.data.segments) rows += seg.end - seg.begin;
  o.function_tolerance = std::max(function_tolerance, 2.0 * kCostResolution / static_cast<double>(std::max<std::size_t>(1, rows)));
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  from_block(block, setup.options.friction, fit.p);
  fit.cost = summary.final_cost;
  fit.iterations = static_cast<int>(summary.num_successful_steps + summary.num_unsuccessful_steps);
  fit.termination = summary.termination_type;
  fit.message = summary.message;
  if (!summary.iterations.empty() && summary.iterations.back().trust_region_radius > 0.0)
    fit.radius = summary.iterations.back().trust_region_radius;
  // The cost is not smooth everywhere (the sub-step count switches where the velocity may reverse),
  // so Levenberg–Marquardt can creep on at a relative change just above the tolerance for the whole
  // iteration budget (closed-loop PD round trip: 100 iterations, parameters settled to 1e-4).
  // A cost that stalled over the last kStallIterations counts as converged.
  const auto& steps = summary.iterations;
  if (fit.termination == ceres::NO_CONVERGENCE && steps.size() > static_cast<std::size_t>(kStallIterations)) {
    const double before = steps[steps.size() - 1 - static_cast<std::size_t>(kStallIterations)].cost;
    if (before - fit.cost <= kStallTolerance * fit.cost) {
      fit.termination = ceres::CONVERGENCE;
      fit.message = "Cost stalled: relative change " + format_number((before - fit.cost) / fit.cost) + " over the last " +
                    std::to_string(kStallIterations) + " iterations (" + summary.message + ")";
    }
  }
  return fit;
}

// The library never prints: Ceres reports some solver failures through glog. While a public function
// runs, only errors that abort get through; the caller's threshold is restored afterwards, so an
// application that uses glog itself keeps its own setting. (glog's flag is process-global: concurrent
// identify calls are not supported, which the single-threaded CLI and tests do not need.)
class QuietGlog {
 public:
  QuietGlog() : saved_(FLAGS_minloglevel) { FLAGS_minloglevel = std::max(saved_, 3); }
  ~QuietGlog() { FLAGS_minloglevel = saved_; }
  QuietGlog(const QuietGlog&) = delete;
  QuietGlog& operator=(const QuietGlog&) = delete;

 private:
  int saved_;
};

// Windows and validates the experiments.
Prepared prepare(const std::vector<Experiment>& experiments, const IdentifyOptions& options) {
  Prepared data;
  std::vector<double> intervals;
  for (const Experiment& e : experiments) {
    check_experiment(e, options.output_kind);
    Series s;
    s.source = &e;
    for (std::size_t k = 0; k < e.time.size(); ++k) {
      if (e.time[k] < options.window_start || e.time[k] > options.window_end) continue;
      s.t.push_back(e.time[k]);
      s.u.push_back(e.input[k]);
      s.y.push_back(e.output[k]);
    }
    if (s.t.size() < kMinSamples) {
      throw DataError(e.source + ": only " + std::to_string(s.t.size()) +
                      " samples inside the fit window; at least " + std::to_string(kMinSamples) +
                      " are needed");
    }
    for (std::size_t k = 1; k < s.t.size(); ++k) intervals.push_back(s.t[k] - s.t[k - 1]);
    data.series.push_back(std::move(s));
  }
  data.sample_time = median(intervals);
  return data;
}

void make_segments(Prepared& data, double horizon) {
  data.horizon = horizon;
  data.segments.clear();
  const double gap = kGapFactor * data.sample_time;
  for (std::size_t i = 0; i < data.series.size(); ++i) {
    const Series& s = data.series[i];
    std::size_t begin = 0;
    auto close = [&](std::size_t end) {
      if (end - begin >= kMinSegmentSamples) {
        data.segments.push_back(Segment{i, begin, end});
      } else if (!data.segments.empty() && data.segments.back().series == i &&
                 data.segments.back().end == begin) {
        data.segments.back().end = end;  // a short remnant joins its predecessor
      }
      begin = end;
    };
    for (std::size_t k = 1; k < s.t.size(); ++k) {
      if (s.t[k] - s.t[k - 1] > gap) {
        close(k);
      } else if (s.t[k] - s.t[begin] >= horizon && s.t.back() - s.t[k] >= 0.5 * horizon) {
        close(k);  // (no remnant shorter than half a horizon at the end)
      }
    }
    close(s.t.size());
  }
  if (data.segments.empty())
    throw DataError(data.series.front().source->source +
                    ": no stretch of the log without sampling gaps is long enough to fit");
}

std::vector<double> initial_omega(const Prepared& data) {
  std::vector<double> omega0;
  for (const Segment& seg : data.segments) omega0.push_back(data.series[seg.series].omega[seg.begin]);
  return omega0;
}

FitFigures exact_figures(const PlantModel& m, Prepared& data, const std::vector<double>& omega0,
                         OutputKind kind, std::vector<FitTrace>* traces) {
  FitFigures f;
  f.segments = data.segments.size();
  f.horizon = data.horizon;
  std::vector<double> mean(data.series.size(), 0.0);
  std::vector<std::size_t> count(data.series.size(), 0);
  for (const Segment& seg : data.segments) {
    const Series& s = data.series[seg.series];
    for (std::size_t k = seg.begin; k < seg.end; ++k) mean[seg.series] += s.y[k];
    count[seg.series] += seg.end - seg.begin;
  }
  for (std::size_t i = 0; i < mean.size(); ++i)
    mean[i] /= static_cast<double>(std::max<std::size_t>(1, count[i]));
  if (traces) {
    traces->assign(data.series.size(), FitTrace{});
    for (std::size_t i = 0; i < data.series.size(); ++i) (*traces)[i].source = data.series[i].source->source;
  }
  double sse = 0.0, sst = 0.0;
  std::vector<double> yhat;
  for (std::size_t j = 0; j < data.segments.size(); ++j) {
    const Segment& seg = data.segments[j];
    const Series& s = data.series[seg.series];
    yhat.resize(seg.end - seg.begin);
    simulate_exact(m, s, seg, omega0[j], kind, yhat.data());
    for (std::size_t k = seg.begin; k < seg.end; ++k) {
      const double r = yhat[k - seg.begin] - s.y[k];
      sse += r * r;
      sst += (s.y[k] - mean[seg.series]) * (s.y[k] - mean[seg.series]);
      if (traces) {
        FitTrace& tr = (*traces)[seg.series];
        tr.time.push_back(s.t[k]);
        tr.measured.push_back(s.y[k]);
        tr.simulated.push_back(yhat[k - seg.begin]);
      }
    }
    f.samples += seg.end - seg.begin;
  }
  f.rmse = std::sqrt(sse / static_cast<double>(std::max<std::size_t>(1, f.samples)));
  f.nrmse_fit_percent = sst > 0.0 ? 100.0 * (1.0 - std::sqrt(sse / sst)) : 0.0;
  return f;
}

void validate_options(const IdentifyOptions& o) {
  if (o.max_delay_samples < 0 || o.max_delay_samples > 10000)
    throw InvalidArgument("max delay must be between 0 and 10000 samples");
  if (o.delay_samples < -1 || o.delay_samples > 10000)
    throw InvalidArgument("delay must be between 0 and 10000 samples (or -1 to search)");
  if (!std::isfinite(o.horizon) || o.horizon < 0.0) throw InvalidArgument("horizon must be finite and >= 0");
  if (!std::isfinite(o.huber_scale) || o.huber_scale < 0.0)
    throw InvalidArgument("huber scale must be finite and >= 0");
  if (std::isnan(o.window_start) || std::isnan(o.window_end) || !(o.window_start < o.window_end))
    throw InvalidArgument("fit window: start must be before end");
  if (o.max_iterations < 1) throw InvalidArgument("max iterations must be >= 1");
  if (!std::isfinite(o.epsilon) || o.epsilon < 0.0) throw InvalidArgument("epsilon must be finite and >= 0");
  if (std::isnan(o.u_max) || o.u_max <= 0.0) throw InvalidArgument("u_max must be > 0");
}

// Index of the parameter slots that are fitted, with their model.json names.
std::vector<std::pair<int, std::string>> fitted_names(FrictionModel friction, bool fit_offset) {
  std::vector<std::pair<int, std::string>> names = {{0, "K"}, {1, "tau"}};
  switch (friction) {
    case FrictionModel::kNone:
      break;
    case FrictionModel::kCoulomb:
      names.push_back({2, "coulomb"});
      break;
    case FrictionModel::kStiction:
      names.push_back({2, "coulomb"});
      names.push_back({3, "static_excess"});
      break;
    case FrictionModel::kAsymmetric:
      names.push_back({2, "coulomb_positive"});
      names.push_back({3, "coulomb_negative"});
      break;
  }
  if (fit_offset && friction != FrictionModel::kAsymmetric) names.push_back({4, "offset"});
  return names;
}

// The residuals linearized at (p, ω0), each segment's state eliminated: the Jacobian's columns scaled
// to unit norm (so that rank tests do not depend on units), then each segment's rows [state | plant |
// residual] reduced by their own small QR. Its first row holds the segment's state and is solved by
// it whatever the plant; the rows left, in the plant columns and the residual, are that segment's
// whole say on the plant (its Schur complement, with the residual carried along). Any set of
// segments then gives its plant covariance and its Gauss–Newton refit from the stack of their rows
// alone, with no new Jacobian: the split-half check costs one more small QR per half.
struct Linearization {
  int size = 0;                        // plant block size (kBlockSize)
  int tangent = 0;                     // plant columns (the offset held fixed drops out)
  std::vector<int> block_of_tangent;   // block index of each plant column
  Eigen::VectorXd norm;                // plant column norms
  std::vector<Eigen::MatrixXd> rows;   // per segment: [scaled plant columns | residual]
};

bool linearize(const Setup& setup, const double* p, const std::vector<double>& omega0_in, Linearization& out) {
  const FrictionModel friction = setup.options.friction;
  out.size = kBlockSize[model_index(friction)];
  double block[kParameters];
  to_block(p, friction, block);
  std::vector<double> omega0 = omega0_in;
  plan_substeps(setup, p, omega0);
  ceres::Problem problem;
  build(problem, setup, block, omega0, false);
  // From the Jacobian directly, not ceres::Covariance (it printed through SuiteSparse — "CHOLMOD
  // error" — or glog, and judged rank on the unscaled matrix).
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks.push_back(block);
  for (double& w : omega0) evaluate.parameter_blocks.push_back(&w);
  double cost = 0.0;
  std::vector<double> residuals;
  ceres::CRSMatrix jacobian;
  if (!problem.Evaluate(evaluate, &cost, &residuals, nullptr, &jacobian) || !std::isfinite(cost)) return false;
  const int states = static_cast<int>(omega0.size());
  const int tangent = jacobian.num_cols - states;  // (offset fixed: one column less than the block)
  out.tangent = tangent;
  out.block_of_tangent.clear();
  for (int i = 0; i < out.size; ++i)
    if (!(kSlots[model_index(friction)][i] == 4 && !setup.options.fit_offset)) out.block_of_tangent.push_back(i);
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
      A(row, offset + tangent) = residuals[static_cast<std::size_t>(r)];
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

// What a set of segments says about the plant, from a Linearization at p.
struct GroupEstimate {
  std::vector<double> values;                   // reported parameters refitted on the set (one Gauss–Newton step)
  std::vector<double> stddev;                   // σ² (JᵀJ)⁻¹, marginal over the states; NaN where unresolved
  std::vector<std::vector<double>> correlation;
  std::vector<std::size_t> unresolved;          // reported parameters the set does not determine
  double cost = 0.0;                            // ½ Σ r² at the refit (linearized)
  std::size_t residuals = 0;                    // rows of the set
};

// `segments` [from, to) of the Linearization; σ² = `sigma2`, or where that is negative the set's own
// residual variance 2·cost/(m − n). Where the set's Jacobian is rank deficient, the parameters with a
// component along its null space are not identifiable (it shows only a combination of them, e.g.
// Coulomb friction and offset of a motor that never reverses): their stddev and correlations are NaN
// and `unresolved` names them; the others get theirs from the pseudo-inverse, exact for them (they
// lie in the row space of J).
GroupEstimate estimate_group(const Linearization& lin, const Prepared& data, std::size_t from, std::size_t to,
                             const double* p, FrictionModel friction,
                             const std::vector<std::pair<int, std::string>>& names, double sigma2,
                             std::size_t per_segment) {
  GroupEstimate g;
  const int tangent = lin.tangent;
  const int size = lin.size;
  const std::size_t np = names.size();
  Eigen::Index stacked = 0;
  for (std::size_t j = from; j < to; ++j) {
    stacked += lin.rows[j].rows();
    g.residuals += data.segments[j].end - data.segments[j].begin;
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
  const Eigen::VectorXd step_scaled =
      -(V.leftCols(rank) * (uq.array() / singular.head(rank).array()).matrix());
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
      null_directions.row(ba) = V.block(a, rank, 1, tangent - rank);
      for (int b = 0; b < tangent; ++b) C(ba, lin.block_of_tangent[static_cast<std::size_t>(b)]) = tangent_covariance(a, b);
    }
  }
  // Reported parameter i = A_i · block; "static" = Vc + (Vs − Vc).
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(np), size);
  auto block_index = [&](int slot) {
    for (int i = 0; i < size; ++i)
      if (kSlots[model_index(friction)][i] == slot) return i;
    return -1;
  };
  double block[kParameters];
  to_block(p, friction, block);
  const Eigen::Map<const Eigen::VectorXd> block_values(block, size);
  for (std::size_t i = 0; i < np; ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    A(row, block_index(names[i].first)) = 1.0;
    if (names[i].second == "static_excess") A(row, block_index(2)) = 1.0;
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

// σ² (JᵀJ)⁻¹ of the reported parameters at (p, ω0) over all segments (estimate_group); false when J
// is not finite or shows a parameter not at all (no covariance).
// The same from a Linearization of all segments (the joint fit keeps it for the split-half check).
bool covariance_from(const Linearization& lin, const Prepared& data, const double* p, FrictionModel friction,
                     const std::vector<std::pair<int, std::string>>& names, double sigma2,
                     std::vector<double>& stddev, std::vector<std::vector<double>>& correlation,
                     std::vector<std::size_t>* unresolved) {
  GroupEstimate g = estimate_group(lin, data, 0, data.segments.size(), p, friction, names, sigma2, 1);
  if (g.unresolved.size() == names.size()) return false;
  stddev = std::move(g.stddev);
  correlation = std::move(g.correlation);
  if (unresolved) *unresolved = std::move(g.unresolved);
  return true;
}

bool parameter_covariance(const Setup& setup, const double* p, const std::vector<double>& omega0,
                          const std::vector<std::pair<int, std::string>>& names, double sigma2,
                          std::vector<double>& stddev, std::vector<std::vector<double>>& correlation,
                          std::vector<std::size_t>* unresolved = nullptr) {
  Linearization lin;
  return linearize(setup, p, omega0, lin) &&
         covariance_from(lin, setup.data, p, setup.options.friction, names, sigma2, stddev, correlation, unresolved);
}

// Segment initial velocities that fit the data best for fixed plant parameters p (canonical).
std::vector<double> fit_states(const Setup& setup, const double* p) {
  double block[kParameters];
  to_block(p, setup.options.friction, block);
  std::vector<double> omega0 = initial_omega(setup.data);
  plan_substeps(setup, p, omega0);
  ceres::Problem problem;
  build(problem, setup, block, omega0, true);
  ceres::Solver::Options o = solver_options(setup.options, block, omega0);
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  return omega0;
}

// Static friction acts only through the stick test, at break-away. Where the drive jumps past Vs (a
// staircase, a loop's set-point steps) the log shows where the motor sticks but not where it breaks
// away, and the smooth model's Stribeck bump alone sets the value: on a closed-loop PD log Vs came out
// 0.94 ± 6e-8 for a true 0.6, and the exact model fitted that log as well for any Vs from 0.4 to 1.0.
// So the exact model (at the fitted states) is probed over Vs from Vc up; the run of probes around the
// fit whose squared error is within kStaticResolution σ² of the fit's is the range the log allows.
// Where that is wider than ±2 stddev, the stddev is widened to a quarter of it and a warning gives it.
void check_static_friction(IdentifyResult& result, const PlantModel& plant, Prepared& data,
                           const std::vector<double>& omega0, OutputKind kind, double sigma2) {
  std::size_t index = result.names.size();
  for (std::size_t i = 0; i < result.names.size(); ++i)
    if (result.names[i] == "static") index = i;
  const double excess = plant.static_friction - plant.coulomb;
  if (index == result.names.size() || !(excess > 0.0) || result.fit.samples == 0 || !(sigma2 > 0.0)) return;
  const double n = static_cast<double>(result.fit.samples);
  const double sse = result.fit.rmse * result.fit.rmse * n;
  auto seen = [&](double vs) {
    PlantModel probe = plant;
    probe.static_friction = vs;
    const double r = exact_figures(probe, data, omega0, kind, nullptr).rmse;
    return std::fabs(r * r * n - sse) > kStaticResolution * sigma2;
  };
  // Probes at Vc + span·k/(2 kStaticProbes), k = 0 … 2 kStaticProbes, span = the larger of twice the
  // fitted excess and Vc itself (a fit just above Vc would otherwise probe a sliver); the run starts at
  // the probe nearest the fit.
  const double span = std::max(2.0 * excess, plant.coulomb);
  auto at = [&](int k) { return plant.coulomb + span * static_cast<double>(k) / (2.0 * kStaticProbes); };
  const int nearest = std::clamp(static_cast<int>(std::lround(excess / span * 2.0 * kStaticProbes)), 0, 2 * kStaticProbes);
  int low = nearest, high = nearest;
  while (low > 0 && !seen(at(low - 1))) --low;
  while (high < 2 * kStaticProbes && !seen(at(high + 1))) ++high;
  const double from = at(low), to = at(high);
  const double width = to - from;
  double& stddev = result.stddev[index];
  if (!(width > 4.0 * stddev)) return;
  stddev = 0.25 * width;
  result.warnings.push_back(
      "static (" + format_number(plant.static_friction) + ") is determined by this log only to within " +
      format_number(from) + (low == 0 ? " (= coulomb)" : "") + " to " + format_number(to) +
      (high == 2 * kStaticProbes ? " or more" : "") +
      ": the exact model fits it as well anywhere there (the drive jumps past the break-away level "
      "instead of crossing it slowly); its stddev is widened to a quarter of that range; record a slow "
      "ramp of the input from rest in both directions");
}

// Data prepared for a known plant (validation, Cramér–Rao): derivatives, segments, regularization.
// `exact`: the states are fitted with the exact integrator (see exact_fit).
Setup known_plant_setup(Prepared& data, const PlantModel& plant, const IdentifyOptions& options, bool exact) {
  const double Ts = data.sample_time;
  const std::size_t m = static_cast<std::size_t>(std::clamp(std::round(0.25 * plant.tau / Ts), 1.0, 50.0));
  const Derivatives der = differences(data, options.output_kind, m);
  for (std::size_t i = 0; i < data.series.size(); ++i) data.series[i].omega = der.omega[i];
  const double horizon =
      options.horizon > 0.0 ? options.horizon : std::clamp(5.0 * plant.tau, std::max(0.2, 20.0 * Ts), 1.0);
  make_segments(data, std::max(horizon, 3.0 * Ts));
  Setup setup{data, options, {}, 0.0, 0.05 * Ts};
  setup.reg.epsilon = options.epsilon > 0.0 ? options.epsilon : kEpsilonFraction * der.velocity_scale;
  setup.reg.stribeck_velocity = stribeck_velocity(options.friction, setup.reg.epsilon);
  setup.substep = std::max(kSubstepFraction * plant.tau, 0.25 * Ts);
  setup.exact = exact;
  shift_inputs(data, static_cast<int>(std::lround(plant.delay / Ts)));
  return setup;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------

void check_experiment(const Experiment& e, OutputKind kind) {
  const std::size_t n = e.time.size();
  if (e.input.size() != n || e.output.size() != n || (!e.line.empty() && e.line.size() != n))
    throw DataError(e.source + ": time, input and output columns have different lengths");
  if (n < kMinSamples) {
    throw DataError(e.source + ": too few samples (" + std::to_string(n) + "); at least " +
                    std::to_string(kMinSamples) + " are needed to fit the plant");
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(e.time[k])) throw DataError(where(e, k, e.time_column) + ": time is not a finite number");
    if (!std::isfinite(e.input[k])) throw DataError(where(e, k, e.input_column) + ": input is not a finite number");
    if (!std::isfinite(e.output[k])) throw DataError(where(e, k, e.output_column) + ": output is not a finite number");
    if (k > 0 && !(e.time[k] > e.time[k - 1])) {
      throw DataError(where(e, k, e.time_column) + ": time " + format_number(e.time[k]) +
                      " is not after the previous sample's " + format_number(e.time[k - 1]) +
                      "; time must be strictly increasing (several runs in one file: use --segment)");
    }
  }
  const auto [lo, hi] = std::minmax_element(e.output.begin(), e.output.end());
  if (*hi - *lo <= 1e-12 * std::max(1.0, std::fabs(*hi))) {
    throw DataError(e.source + ": the " + column_name("output", e.output_column) + " never changes (" +
                    format_number(*lo) + " throughout): the " +
                    (kind == OutputKind::kPosition ? "motor never moved" : "velocity is constant") +
                    ", there is nothing to fit; check the column choice and that the motor was powered");
  }
}

IdentifyResult identify(const std::vector<Experiment>& experiments, const IdentifyOptions& options_in) {
  const QuietGlog quiet;
  validate_options(options_in);
  if (experiments.empty()) throw InvalidArgument("identify needs at least one experiment");
  IdentifyOptions options = options_in;
  if (options.friction == FrictionModel::kAsymmetric) options.fit_offset = false;
  Prepared data = prepare(experiments, options);
  const FrictionModel friction = options.friction;
  const OutputKind kind = options.output_kind;

  // An input that never changes: K·(u − offset − f) is all the data shows.
  double u_lo = std::numeric_limits<double>::infinity(), u_hi = -u_lo;
  for (const Series& s : data.series)
    for (double u : s.u) u_lo = std::min(u_lo, u), u_hi = std::max(u_hi, u);
  {
    const bool separable = friction == FrictionModel::kNone && !options.fit_offset;
    if (u_hi - u_lo <= 1e-12 * std::max(1.0, std::fabs(u_hi)) && !separable) {
      const Experiment& e = *data.series.front().source;
      throw DataError(e.source + ": the " + column_name("input", e.input_column) + " never changes (" +
                      format_number(u_lo) +
                      " throughout): with a constant input only K·(u − offset − friction) is observed, so "
                      "the gain K cannot be separated from the friction and the offset; record steps of "
                      "both polarities and several amplitudes (or fit with --friction none --no-offset)");
    }
  }

  IdentifyResult result;
  result.friction = friction;
  result.output_kind = kind;
  const double Ts = data.sample_time;
  result.sample_time = Ts;
  double span = 0.0;
  std::size_t shortest = std::numeric_limits<std::size_t>::max();
  for (const Series& s : data.series) {
    span = std::max(span, s.t.back() - s.t.front());
    shortest = std::min(shortest, s.t.size());
  }
  const int min_delay = options.delay_samples >= 0 ? options.delay_samples : 0;
  const int max_delay = options.delay_samples >= 0 ? options.delay_samples : options.max_delay_samples;

  // 2. Initial guess: the filter span and then the delay that give the lowest simulated (exact
  //    model, provisional segments) cost.
  make_segments(data, options.horizon > 0.0 ? options.horizon : std::max(0.5, 20.0 * Ts));
  double guess[kParameters] = {0.0, 0.0, 0.0, 0.0, 0.0};
  double best_cost = std::numeric_limits<double>::infinity();
  std::size_t best_m = 0;
  int guess_delay = min_delay;
  Derivatives best_der;
  for (std::size_t m : {1, 2, 3, 5, 8, 12, 20, 30, 50}) {
    if (4 * (2 * m + 1) > shortest) break;
    Derivatives der = differences(data, kind, m);
    double p[kParameters];
    if (!linear_guess(data, der, options, m, min_delay, p) || !(p[0] > 0.0)) continue;
    clamp_guess(p, options, Ts, span);
    for (std::size_t i = 0; i < data.series.size(); ++i) data.series[i].omega = der.omega[i];
    shift_inputs(data, min_delay);
    const double cost = shooting_cost(data, p, friction, kind);
    if (cost < best_cost) {
      best_cost = cost;
      best_m = m;
      std::copy(p, p + kParameters, guess);
      best_der = std::move(der);
    }
  }
  if (best_m == 0) {
    // Nothing usable: either no motion to regress on, or the output moves against the input.
    Derivatives der = differences(data, kind, 2);
    double p[kParameters];
    if (linear_guess(data, der, options, 2, min_delay, p) && p[0] < 0.0) {
      throw DataError(data.series.front().source->source +
                      ": the output moves against the input (negative gain); check the wiring or pass "
                      "--output-scale with a negative factor");
    }
    throw DataError(data.series.front().source->source +
                    ": the motor hardly moves in this log; a fit needs stretches of clear motion");
  }
  for (std::size_t i = 0; i < data.series.size(); ++i) data.series[i].omega = best_der.omega[i];
  for (int d = min_delay + 1; d <= max_delay; ++d) {
    double p[kParameters];
    if (!linear_guess(data, best_der, options, best_m, d, p) || !(p[0] > 0.0)) continue;
    clamp_guess(p, options, Ts, span);
    shift_inputs(data, d);
    const double cost = shooting_cost(data, p, friction, kind);
    if (cost < best_cost) {
      best_cost = cost;
      guess_delay = d;
      std::copy(p, p + kParameters, guess);
    }
  }

  // 3. Multiple-shooting fit on the final segments.
  const double horizon =
      options.horizon > 0.0 ? options.horizon : std::clamp(5.0 * guess[1], std::max(0.2, 20.0 * Ts), 1.0);
  make_segments(data, std::max(horizon, 3.0 * Ts));
  Setup setup{data, options, {}, 0.0, 0.0};
  setup.reg.epsilon = options.epsilon > 0.0 ? options.epsilon : kEpsilonFraction * best_der.velocity_scale;
  setup.reg.stribeck_velocity = stribeck_velocity(options.friction, setup.reg.epsilon);
  setup.substep = std::max(kSubstepFraction * guess[1], 0.25 * Ts);  // (a floor against a wild guess)
  setup.tau_lower = 0.05 * Ts;
  setup.gain_lower = kGainFloor * guess[0];
  result.epsilon = setup.reg.epsilon;
  if (kind == OutputKind::kPosition) {
    // The prior on the states of segments that start stuck (see StatePrior), scaled by the noise
    // σ̂ of the initial guess's simulated cost (an overestimate, the guess's model error counts as
    // noise: that only stiffens a prior that is meant to hold). (Velocity logs observe ω0 directly.)
    std::size_t samples = 0;
    for (const Segment& seg : data.segments) samples += seg.end - seg.begin;
    const double noise = std::sqrt(best_cost / static_cast<double>(std::max<std::size_t>(1, samples)));
    setup.rest_velocity = kRestFraction * best_der.velocity_scale;
    setup.state_prior = noise / (kStatePriorFraction * best_der.velocity_scale);
    const SmoothPlant<double> held = smooth_plant(guess, friction);
    setup.hold_offset = held.offset;
    setup.hold_friction = std::max(held.coulomb, held.static_friction);
  }

  // Continuation in ε: the delay is chosen on a smoother cost (ε × kCoarseEpsilon, quick convergence),
  // the final refinement uses ε (small model error). Delay candidates are probed with a few warm
  // iterations and only followed when they lower the cost.
  // On a long log the coarse stage and the delay search run on a subset of the segments (about
  // kCoarseSamples samples): they only have to rank delays and bring the parameters close, and the one
  // fit on all segments then starts near its optimum. The subset is stratified by the segments' mean
  // velocity (every r-th in that order), so that it holds both directions and all speeds in their
  // proportions; every r-th in time order aliased with a periodic excitation (an alternating staircase:
  // one direction under-represented, Coulomb 9 % and offset 35 % off).
  const std::vector<Segment> all_segments = data.segments;
  std::vector<std::size_t> coarse_index;
  {
    std::size_t samples = 0;
    for (const Segment& seg : all_segments) samples += seg.end - seg.begin;
    const std::size_t stride = std::max<std::size_t>(1, (samples + kCoarseSamples / 2) / kCoarseSamples);
    std::vector<std::pair<double, std::size_t>> order;
    for (std::size_t j = 0; j < all_segments.size(); ++j) {
      const Segment& seg = all_segments[j];
      const std::vector<double>& w = data.series[seg.series].omega;
      const double mean = std::accumulate(w.begin() + static_cast<std::ptrdiff_t>(seg.begin),
                                          w.begin() + static_cast<std::ptrdiff_t>(seg.end), 0.0) /
                          static_cast<double>(seg.end - seg.begin);
      order.push_back({mean, j});
    }
    std::sort(order.begin(), order.end());
    for (std::size_t i = stride / 2; i < order.size(); i += stride) coarse_index.push_back(order[i].second);
    std::sort(coarse_index.begin(), coarse_index.end());
    data.segments.clear();
    for (std::size_t j : coarse_index) data.segments.push_back(all_segments[j]);
  }
  const double fine_epsilon = setup.reg.epsilon;
  setup.reg.epsilon = kCoarseEpsilon * fine_epsilon;
  setup.reg.stribeck_velocity = stribeck_velocity(options.friction, setup.reg.epsilon);
  shift_inputs(data, guess_delay);
  Fit best = solve(setup, guess, initial_omega(data), options.max_iterations, kCoarseTolerance);
  int best_delay = guess_delay;
  int iterations = best.iterations;
  for (int direction : {+1, -1}) {
    for (int d = best_delay + direction; d >= min_delay && d <= max_delay; d += direction) {
      shift_inputs(data, d);
      Fit candidate = solve(setup, best.p, best.omega0, kProbeIterations, kCoarseTolerance, best.radius);
      iterations += candidate.iterations;
      if (candidate.termination == ceres::FAILURE || !(candidate.cost < best.cost)) break;
      if (candidate.termination == ceres::NO_CONVERGENCE) {
        const Fit more = solve(setup, candidate.p, candidate.omega0, options.max_iterations, kCoarseTolerance, candidate.radius);
        iterations += more.iterations;
        candidate = more;
      }
      best = std::move(candidate);
      best_delay = d;
    }
  }
  // Occam: a longer delay must earn its place. In closed loop the delay trades off against K and τ
  // along a nearly flat valley (the bundled PD log: cost 0.08 % lower at 9 samples than at the true 0,
  // with K 15 % low), and the climb can start anywhere in it; take the shortest delay whose converged
  // cost is within kDelayPreference of the lowest found.
  {
    const double lowest = best.cost;
    bool shorter = false;
    for (int d = best_delay - 1; d >= min_delay; --d) {
      shift_inputs(data, d);
      // A few warm iterations usually suffice to show the cost is within reach; only otherwise
      // converge before rejecting.
      Fit candidate = solve(setup, best.p, best.omega0, kProbeIterations, kCoarseTolerance, best.radius);
      iterations += candidate.iterations;
      if (candidate.termination == ceres::NO_CONVERGENCE && !(candidate.cost <= lowest * (1.0 + kDelayPreference))) {
        const Fit more = solve(setup, candidate.p, candidate.omega0, options.max_iterations, kCoarseTolerance, candidate.radius);
        iterations += more.iterations;
        candidate = more;
      }
      if (candidate.termination == ceres::FAILURE || !(candidate.cost <= lowest * (1.0 + kDelayPreference))) break;
      best = std::move(candidate);
      best_delay = d;
      shorter = true;
    }
    if (shorter) {  // (an accepted probe ran a few iterations only)
      shift_inputs(data, best_delay);
      Fit more = solve(setup, best.p, best.omega0, options.max_iterations, kCoarseTolerance, best.radius);
      iterations += more.iterations;
      if (more.termination != ceres::FAILURE) best = std::move(more);
    }
  }
  shift_inputs(data, best_delay);
  setup.reg.epsilon = fine_epsilon;
  setup.reg.stribeck_velocity = stribeck_velocity(options.friction, setup.reg.epsilon);
  setup.exact = exact_fit(friction);
  if (coarse_index.size() < all_segments.size()) {
    data.segments = all_segments;
    std::vector<double> omega0 = initial_omega(data);
    for (std::size_t i = 0; i < coarse_index.size(); ++i) omega0[coarse_index[i]] = best.omega0[i];
    best.omega0 = std::move(omega0);
  }
  if (setup.exact) {
    // A segment that starts at rest with a drive its friction holds may start exactly at rest: in the
    // exact model ω0 = 0 then stays 0 (stuck, no derivative), where a small ω0 from the data's noisy
    // velocity estimate makes a friction-braked blip whose size goes with ω0² and that the optimizer
    // hardly moves (closed-loop PD Monte Carlo, 200 seeds: offset bias 0.26 σ). Which start it is,
    // the segment's exact-model cost decides: a motor still creeping to a stop is not at rest.
    const PlantModel held = exact_plant(best.p, friction);
    std::vector<double> yhat;
    for (std::size_t j = 0; j < data.segments.size(); ++j) {
      const Segment& seg = data.segments[j];
      const Series& s = data.series[seg.series];
      if (best.omega0[j] == 0.0 || !starts_held(s, seg, setup.rest_velocity, held.offset, held.static_friction))
        continue;
      if (segment_sse(held, s, seg, 0.0, kind, yhat) <= segment_sse(held, s, seg, best.omega0[j], kind, yhat))
        best.omega0[j] = 0.0;
    }
  }
  {
    // (From the smooth to the exact model the coarse fit's trust region says nothing: warm, a seed of
    // the closed-loop Monte Carlo stopped after 2 steps at K 0.2 % off, parameter tolerance reached.)
    Fit fine = solve(setup, best.p, best.omega0, options.max_iterations, kFineTolerance,
                     setup.exact ? kColdRadius : best.radius);
    iterations += fine.iterations;
    if (fine.termination != ceres::FAILURE) best = std::move(fine);
  }
  shift_inputs(data, best_delay);
  result.iterations = iterations;
  result.termination = best.message;
  result.status = best.termination == ceres::CONVERGENCE      ? IdentifyStatus::kConverged
                  : best.termination == ceres::NO_CONVERGENCE ? IdentifyStatus::kNoConvergence
                                                              : IdentifyStatus::kFailed;
  result.delay_samples = best_delay;

  PlantModel plant = exact_plant(best.p, friction);
  plant.delay = best_delay * Ts;
  plant.u_max = options.u_max;
  result.plant = plant;
  if (friction == FrictionModel::kAsymmetric) {
    result.coulomb_positive = best.p[2];
    result.coulomb_negative = best.p[3];
  }

  // 4. Covariance of the fitted parameters, marginal over the segment states.
  const auto names = fitted_names(friction, options.fit_offset);
  const std::size_t np = names.size();
  std::size_t residuals = 0;
  for (const Segment& seg : data.segments) residuals += seg.end - seg.begin;
  const std::size_t per_segment = kind == OutputKind::kPosition ? 2 : 1;  // (θ0, ω0) or ω0
  const std::size_t unknowns = np + per_segment * data.segments.size();
  const double dof = residuals > unknowns ? static_cast<double>(residuals - unknowns) : 1.0;
  const double sigma2 = 2.0 * best.cost / dof;
  result.residual_stddev = std::sqrt(sigma2);
  for (const auto& [index, name] : names) {
    result.names.push_back(name == "static_excess" ? "static" : name);
    result.values.push_back(name == "static_excess" ? best.p[2] + best.p[3] : best.p[index]);
  }
  result.stddev.assign(np, std::numeric_limits<double>::quiet_NaN());
  result.correlation.assign(np, std::vector<double>(np, std::numeric_limits<double>::quiet_NaN()));
  std::vector<std::size_t> unresolved;
  Linearization lin;
  const bool linearized = linearize(setup, best.p, best.omega0, lin);
  if (!linearized || !covariance_from(lin, data, best.p, friction, names, sigma2, result.stddev, result.correlation,
                                      &unresolved)) {
    result.warnings.push_back(
        "the covariance could not be computed (the Jacobian is rank deficient): some parameters are "
        "not identifiable from this log; excite the motor with steps of both polarities and several "
        "amplitudes");
  } else if (!unresolved.empty()) {
    std::string list;
    for (std::size_t k = 0; k < unresolved.size(); ++k)
      list += (k == 0 ? "" : k + 1 == unresolved.size() ? " and " : ", ") + result.names[unresolved[k]];
    result.warnings.push_back(
        list + " cannot be told apart in this log (the Jacobian is rank deficient along a combination of "
        "them): their values are one of many that fit equally well, their stddev and correlations are "
        "null; excite the motor with steps of both polarities and several amplitudes");
  }

  // Split-half consistency: refit each half of the segments (in time order) from the joint fit. Where
  // the model holds, the halves agree within their σ; an unlogged load, a plant that changes during
  // the log or friction the model lacks make them disagree while the joint fit may still look good
  // (bundled disturbance_pid.csv, a −1.5 V load step halfway: 96 % fit at τ 8× the truth). Then the
  // σ of the joint fit is not the error: the half-to-half spread is reported instead where larger.
  std::vector<std::string> inconsistent;
  {
    std::size_t split = 0, counted = 0;
    while (split < data.segments.size() && 2 * counted < residuals)
      counted += data.segments[split].end - data.segments[split].begin, ++split;
    const std::size_t count = data.segments.size();
    // Both halves must show motion: at rest the friction is only bounded (stuck: Vc ≥ |drive|) and the
    // smooth model's value there means nothing (bundled root_locus.csv rests from 1.5 s on).
    std::size_t motion[2] = {0, 0};
    const double moving = 0.05 * best_der.velocity_scale;
    for (std::size_t j = 0; j < count; ++j) {
      const Segment& seg = data.segments[j];
      for (std::size_t k = seg.begin; k < seg.end; ++k)
        if (std::fabs(best_der.omega[seg.series][k]) > moving) ++motion[j < split ? 0 : 1];
    }
    const std::size_t total_motion = motion[0] + motion[1];
    const bool both_move = total_motion > 0 && static_cast<double>(std::min(motion[0], motion[1])) >=
                                                   kConsistencyMotion * static_cast<double>(total_motion);
    if (split >= 2 && count - split >= 2 && both_move) {
      // The halves' refits, first linearized at the joint fit (one Gauss–Newton step each from the
      // same Jacobian, exact to second order where the halves agree, as they do where the model
      // holds); only if that shows a disagreement are they refitted by the optimizer, so that what is
      // reported (and the widened σ) comes from converged fits.
      std::vector<double> half_value[2], half_stddev[2];
      auto linearized_halves = [&]() {
        if (!linearized) return false;
        for (int h = 0; h < 2; ++h) {
          GroupEstimate g = estimate_group(lin, data, h == 0 ? 0 : split, h == 0 ? split : count, best.p, friction,
                                           names, -1.0, per_segment);
          half_value[h] = std::move(g.values);
          half_stddev[h] = std::move(g.stddev);
        }
        return true;
      };
      auto refitted_halves = [&]() {
        for (int h = 0; h < 2; ++h) {
          const std::size_t from = h == 0 ? 0 : split, to = h == 0 ? split : count;
          Prepared part = data;
          part.segments.assign(data.segments.begin() + static_cast<std::ptrdiff_t>(from),
                               data.segments.begin() + static_cast<std::ptrdiff_t>(to));
          const std::vector<double> omega0(best.omega0.begin() + static_cast<std::ptrdiff_t>(from),
                                           best.omega0.begin() + static_cast<std::ptrdiff_t>(to));
          const Setup part_setup{part, options, setup.reg, setup.substep, setup.tau_lower, setup.gain_lower, setup.state_prior,
                                 setup.rest_velocity, setup.hold_offset, setup.hold_friction, setup.exact};
          const Fit f = solve(part_setup, best.p, omega0, options.max_iterations, kFineTolerance, best.radius);
          if (f.termination == ceres::FAILURE) return false;
          std::size_t m = 0;
          for (const Segment& seg : part.segments) m += seg.end - seg.begin;
          const std::size_t n = np + per_segment * part.segments.size();
          const double part_sigma2 = 2.0 * f.cost / (m > n ? static_cast<double>(m - n) : 1.0);
          std::vector<std::vector<double>> unused;
          if (!parameter_covariance(part_setup, f.p, f.omega0, names, part_sigma2, half_stddev[h], unused))
            return false;
          half_value[h].clear();
          for (const auto& [index, name] : names)
            half_value[h].push_back(name == "static_excess" ? f.p[2] + f.p[3] : f.p[index]);
        }
        return true;
      };
      // The parameters whose halves differ by more than kConsistencySigmas combined σ and more than
      // kConsistencyRelative of what matters: a fraction of the smaller half's value for K and τ; for
      // the friction and offset (input units) a fraction of the friction level (or of the input range).
      auto disagreeing = [&]() {
        std::vector<std::size_t> differ;
        double friction_level = 0.01 * std::max(std::fabs(u_lo), std::fabs(u_hi));
        for (std::size_t i = 2; i < np; ++i)
          if (result.names[i] != "offset" && std::isfinite(half_value[0][i] + half_value[1][i]))
            friction_level = std::max({friction_level, std::fabs(half_value[0][i]), std::fabs(half_value[1][i])});
        for (std::size_t i = 0; i < np; ++i) {
          const double a = half_value[0][i], b = half_value[1][i];
          const bool gain = result.names[i] == "K" || result.names[i] == "tau";
          const double scale = gain ? std::min(std::fabs(a), std::fabs(b)) : friction_level;
          const double combined = std::hypot(half_stddev[0][i], half_stddev[1][i]);
          const double difference = std::fabs(a - b);
          if (difference > kConsistencySigmas * combined && difference > kConsistencyRelative * scale)
            differ.push_back(i);
        }
        return differ;
      };
      std::vector<std::size_t> differ;
      if (linearized_halves()) differ = disagreeing();
      if (!differ.empty()) differ = refitted_halves() ? disagreeing() : std::vector<std::size_t>{};
      for (std::size_t i : differ) {
        const double a = half_value[0][i], b = half_value[1][i];
        inconsistent.push_back(result.names[i] + " " + format_number(a) + " vs " + format_number(b));
        if (result.names[i] != "K" && result.names[i] != "tau") continue;  // (friction/offset σ stay statistical)
        // Honest spread: the joint value can lie outside both halves' (it fits neither), so the
        // reported σ covers the distance to the farther half.
        const double spread = std::max(std::fabs(result.values[i] - a), std::fabs(result.values[i] - b));
        if (!(result.stddev[i] >= spread)) result.stddev[i] = spread;
      }
    }
  }

  // Warnings.
  if (!inconsistent.empty()) {
    std::string list;
    for (const std::string& item : inconsistent) list += (list.empty() ? "" : ", ") + item;
    result.warnings.push_back(
        "the two halves of the log disagree (" + list +
        "; first vs second half): the model does not explain the whole log (an unlogged load or "
        "disturbance, a plant that changes, or friction the model lacks); the fitted values are "
        "unreliable (the stddev of K and tau is widened to reach both halves' values, the others "
        "cover noise only); fit a window where the model holds");
  }
  if (best.p[1] > data.horizon)
    result.warnings.push_back("tau (" + format_number(best.p[1]) + " s) is longer than the shooting horizon (" +
                              format_number(data.horizon) +
                              " s): within a segment only K/tau is seen, so K and tau are not resolved "
                              "separately; check the log (or give a longer --horizon)");
  for (std::size_t i = 0; i < np; ++i)
    for (std::size_t j = i + 1; j < np; ++j) {
      const double c = result.correlation[i][j];
      if (std::isfinite(c) && std::fabs(c) > kCorrelationWarning) {
        result.warnings.push_back("|correlation(" + result.names[i] + ", " + result.names[j] + ")| = " +
                                  format_number(std::fabs(c)) + " > " + format_number(kCorrelationWarning) +
                                  ": this log hardly separates them; their individual values are unreliable");
      }
    }
  if (best.p[0] <= setup.gain_lower * 1.001)
    result.warnings.push_back("K is at its lower bound (" + format_number(setup.gain_lower) +
                              ", a millionth of the initial guess): the output hardly follows the input; "
                              "check the column choice and the log");
  if (best.p[1] <= setup.tau_lower * 1.001)
    result.warnings.push_back("tau is at its lower bound (" + format_number(setup.tau_lower) +
                              " s): the time constant is not resolved at this sampling rate");
  const double u_scale = std::max(std::fabs(u_lo), std::fabs(u_hi));
  if (friction != FrictionModel::kNone) {
    const bool asym = friction == FrictionModel::kAsymmetric;
    if (best.p[2] <= 1e-6 * u_scale)
      result.warnings.push_back(std::string(asym ? "coulomb_positive" : "coulomb") +
                                " is at its bound 0: no such friction is visible in this log");
    if (friction != FrictionModel::kCoulomb && best.p[3] <= 1e-6 * u_scale)
      result.warnings.push_back(asym ? "coulomb_negative is at its bound 0: no such friction is visible in this log"
                                     : "static is at its bound (static = coulomb): no stiction is visible in this log");
    const double moving = 0.05 * best_der.velocity_scale;
    bool positive = false, negative = false;
    for (const auto& w : best_der.omega)
      for (double v : w) positive = positive || v > moving, negative = negative || v < -moving;
    if (!(positive && negative)) {
      result.warnings.push_back(
          "too little excitation for the friction terms: the motor never reverses, so Coulomb friction "
          "and offset act alike; record motion in both directions");
    }
  }
  if (result.status != IdentifyStatus::kConverged)
    result.warnings.push_back("the optimizer did not converge: " + best.message);

  // 5. Exact-model figures.
  result.fit = exact_figures(plant, data, best.omega0, kind, &result.traces);
  if (friction == FrictionModel::kStiction) check_static_friction(result, plant, data, best.omega0, kind, sigma2);
  return result;
}

FitFigures evaluate_fit(const PlantModel& plant, const std::vector<Experiment>& experiments,
                        const IdentifyOptions& options_in, std::vector<FitTrace>* traces) {
  const QuietGlog quiet;
  validate_options(options_in);
  const std::string problem_text = plant_model_problem(plant);
  if (!problem_text.empty()) throw InvalidArgument("plant model: " + problem_text);
  if (experiments.empty()) throw InvalidArgument("validation needs at least one experiment");
  IdentifyOptions options = options_in;
  options.friction = FrictionModel::kStiction;  // the general layout: c1 = Vc, c2 = Vs − Vc
  options.fit_offset = true;
  Prepared data = prepare(experiments, options);
  // (Without stiction the states that fit the exact model best; the smooth model's would carry its
  // creep at rest into the figures.)
  const Setup setup = known_plant_setup(data, plant, options, !(plant.static_friction > plant.coulomb));
  const double p[kParameters] = {plant.K, plant.tau, plant.coulomb,
                                 std::max(0.0, plant.static_friction - plant.coulomb), plant.offset};
  const std::vector<double> omega0 = fit_states(setup, p);
  return exact_figures(plant, data, omega0, options.output_kind, traces);
}

std::vector<double> cramer_rao_stddev(const PlantModel& plant, const std::vector<Experiment>& experiments,
                                      const IdentifyOptions& options_in, double noise_stddev) {
  const QuietGlog quiet;
  validate_options(options_in);
  const std::string problem_text = plant_model_problem(plant);
  if (!problem_text.empty()) throw InvalidArgument("plant model: " + problem_text);
  if (experiments.empty()) throw InvalidArgument("the bound needs at least one experiment");
  IdentifyOptions options = options_in;
  if (options.friction == FrictionModel::kAsymmetric) options.fit_offset = false;
  Prepared data = prepare(experiments, options);
  const Setup setup = known_plant_setup(data, plant, options, exact_fit(options.friction));
  double p[kParameters] = {plant.K, plant.tau, plant.coulomb,
                           std::max(0.0, plant.static_friction - plant.coulomb), plant.offset};
  if (options.friction == FrictionModel::kAsymmetric) {
    p[2] = plant.coulomb + plant.offset;
    p[3] = plant.coulomb - plant.offset;
    p[4] = 0.0;
  }
  const std::vector<double> omega0 = fit_states(setup, p);
  const auto names = fitted_names(options.friction, options.fit_offset);
  std::vector<double> stddev;
  std::vector<std::vector<double>> correlation;
  if (!parameter_covariance(setup, p, omega0, names, noise_stddev * noise_stddev, stddev, correlation))
    stddev.assign(names.size(), std::numeric_limits<double>::quiet_NaN());
  return stddev;
}

}  // namespace motortune
