#include "motortune/design.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include <Eigen/Eigenvalues>

#include "motortune/error.hpp"

namespace motortune {
namespace {

using Complex = std::complex<double>;
// Polynomial coefficients, highest power first.
using Polynomial = std::vector<double>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadToDeg = 180.0 / kPi;

// Frequency grid of the margin search [rad/s]. 200 points per decade keep the rational part's phase
// change per step far below π, so brackets are never missed between grid points.
constexpr double kOmegaMin = 1e-3;
constexpr double kOmegaMax = 1e5;
constexpr int kPointsPerDecade = 200;
constexpr int kBisections = 60;  // halves a grid step (0.5 % in ω) to below 1e-18 relative
// Phase-crossing lines bisected one by one within a grid step; beyond, the step is summarized.
constexpr double kMaxLinesPerStep = 8.0;
// Phase closer than this to a crossing line is "on" the line: a loop that approaches −180° only
// asymptotically (double integrator, PI zero cancelling the motor pole) does not cross it.
constexpr double kOnLine = 1e-9;  // [rad]
// A real part within this fraction of the pole's magnitude of the imaginary axis is not "stable".
constexpr double kStabilityTolerance = 1e-10;

std::string number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void require_positive(double value, const char* name, const char* method) {
  if (!(std::isfinite(value) && value > 0.0))
    throw InvalidArgument(std::string(method) + " pole placement needs " + name +
                          " finite and > 0 (here " + number(value) + ")");
}

Polynomial multiply(const Polynomial& a, const Polynomial& b) {
  Polynomial c(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return c;
}

Polynomial add(Polynomial a, Polynomial b) {
  if (a.size() < b.size()) std::swap(a, b);
  const std::size_t shift = a.size() - b.size();
  for (std::size_t i = 0; i < b.size(); ++i) a[shift + i] += b[i];
  return a;
}

Polynomial scale(Polynomial a, double factor) {
  for (double& c : a) c *= factor;
  return a;
}

Polynomial trim_leading_zeros(Polynomial p) {
  std::size_t first = 0;
  while (first < p.size() && p[first] == 0.0) ++first;
  p.erase(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(first));
  return p;
}

Complex evaluate(const Polynomial& p, Complex s) {
  Complex value = 0.0;
  for (const double c : p) value = value * s + c;
  return value;
}

Complex evaluate_derivative(const Polynomial& p, Complex s) {
  Complex value = 0.0;
  const std::size_t degree = p.size() - 1;
  for (std::size_t i = 0; i < degree; ++i) value = value * s + p[i] * static_cast<double>(degree - i);
  return value;
}

// Roots of p (highest power first). Exact zero roots are split off first so that an integrator
// stays exactly at 0; the rest come from the eigenvalues of the companion matrix, polished by Newton
// steps on the original polynomial (accepted only when they reduce |p|, so a multiple root is never
// pushed away). Sorted by real part, then imaginary part.
std::vector<Complex> roots(Polynomial p) {
  p = trim_leading_zeros(std::move(p));
  std::vector<Complex> result;
  while (p.size() > 1 && p.back() == 0.0) {
    result.emplace_back(0.0, 0.0);
    p.pop_back();
  }
  const std::size_t degree = p.empty() ? 0 : p.size() - 1;
  if (degree == 1) {
    result.emplace_back(-p[1] / p[0], 0.0);
  } else if (degree >= 2) {
    const auto n = static_cast<Eigen::Index>(degree);
    Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index j = 0; j < n; ++j) companion(0, j) = -p[static_cast<std::size_t>(j) + 1] / p[0];
    for (Eigen::Index i = 1; i < n; ++i) companion(i, i - 1) = 1.0;
    const Eigen::EigenSolver<Eigen::MatrixXd> solver(companion, false);
    for (Eigen::Index i = 0; i < n; ++i) {
      Complex z = solver.eigenvalues()(i);
      for (int iteration = 0; iteration < 3; ++iteration) {
        const Complex derivative = evaluate_derivative(p, z);
        if (derivative == 0.0) break;
        const Complex candidate = z - evaluate(p, z) / derivative;
        if (!(std::abs(evaluate(p, candidate)) < std::abs(evaluate(p, z)))) break;
        z = candidate;
      }
      // A real polynomial's real root: drop the rounding-level imaginary part.
      if (std::fabs(z.imag()) <= 1e-14 * std::abs(z)) z = Complex(z.real(), 0.0);
      result.push_back(z);
    }
  }
  std::sort(result.begin(), result.end(), [](const Complex& a, const Complex& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return result;
}

// The derivative filter only exists when there is a derivative term (PidController with kd = 0 has
// no derivative state), so Tf is ignored for kd = 0 rather than leaving a cancelled pole-zero pair.
double effective_filter(const PidGains& g) { return g.kd != 0.0 ? g.Tf : 0.0; }

// C(s) = Nc(s)/Dc(s) with Dc = s^integrators (Tf s + 1): Nc = (kp s + ki)(Tf s + 1) + kd s² for
// ki ≠ 0, and the common factor s removed for ki = 0: Nc = kp (Tf s + 1) + kd s.
struct ControllerFraction {
  Polynomial numerator;
  int integrators = 0;
  double Tf = 0.0;
};

ControllerFraction controller_fraction(const PidGains& g) {
  ControllerFraction c;
  c.Tf = effective_filter(g);
  const Polynomial filter = {c.Tf, 1.0};
  if (g.ki != 0.0) {
    c.integrators = 1;
    c.numerator = add(multiply({g.kp, g.ki}, filter), {g.kd, 0.0, 0.0});
  } else {
    c.numerator = add(scale(filter, g.kp), {g.kd, 0.0});
  }
  c.numerator = trim_leading_zeros(c.numerator);
  return c;
}

// Continuous phase of the loop [rad] for ω > 0 — the unwrapped arg L(jω), built from its factors so
// that it is continuous by construction: arg of each (jω − z) is continuous for ω > 0 unless a zero
// lies on the positive imaginary axis, an integrator contributes exactly −90°, a lag −atan(τω), and
// the delay −ωT.
struct LoopPhase {
  double constant = 0.0;           // arg of the constant factors (sign of K and of the lead coefficient)
  std::vector<Complex> zeros;      // controller zeros
  int integrators = 0;             // plant integrator + controller integrators
  double tau = 0.0, Tf = 0.0;      // lags
  double delay = 0.0;              // total delay [s]

  double operator()(double omega) const {
    double phase = constant - 0.5 * kPi * integrators - std::atan(tau * omega) - std::atan(Tf * omega) -
                   omega * delay;
    for (const Complex& z : zeros) phase += std::arg(Complex(0.0, omega) - z);
    return phase;
  }
};

LoopPhase loop_phase(const PlantModel& plant, const PidGains& gains, double extra_delay) {
  const ControllerFraction c = controller_fraction(gains);
  LoopPhase phase;
  phase.zeros = roots(c.numerator);
  phase.constant = (plant.K < 0.0 ? kPi : 0.0) +
                   (!c.numerator.empty() && c.numerator.front() < 0.0 ? kPi : 0.0);
  phase.integrators = 1 + c.integrators;
  phase.tau = plant.tau;
  phase.Tf = c.Tf;
  phase.delay = plant.delay + extra_delay;
  return phase;
}

// Bisection on a function that changes sign over [a, b] (in log ω).
template <typename F>
double bisect(const F& f, double a, double b) {
  double fa = f(a);
  for (int i = 0; i < kBisections; ++i) {
    const double mid = std::sqrt(a * b);
    const double fm = f(mid);
    if ((fm < 0.0) == (fa < 0.0)) {
      a = mid;
      fa = fm;
    } else {
      b = mid;
    }
  }
  return std::sqrt(a * b);
}

// Wraps an angle to (−π, π].
double wrap(double angle) {
  double wrapped = std::remainder(angle, 2.0 * kPi);
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

void validate_analysis_inputs(const PlantModel& plant, const PidGains& gains, double extra_delay) {
  if (!(std::isfinite(plant.K) && plant.K != 0.0))
    throw InvalidArgument("linear analysis needs a finite, non-zero plant gain K (here " +
                          number(plant.K) + ")");
  if (!(std::isfinite(plant.tau) && plant.tau > 0.0))
    throw InvalidArgument("linear analysis needs plant tau finite and > 0 (here " + number(plant.tau) +
                          ")");
  if (!(std::isfinite(plant.delay) && plant.delay >= 0.0))
    throw InvalidArgument("linear analysis needs plant delay finite and >= 0 (here " +
                          number(plant.delay) + ")");
  const std::string problem = pid_gains_problem(gains);
  if (!problem.empty()) throw InvalidArgument("controller: " + problem);
  if (!(std::isfinite(extra_delay) && extra_delay >= 0.0))
    throw InvalidArgument("extra loop delay must be finite and >= 0 (here " + number(extra_delay) + ")");
}

}  // namespace

PidGains design_pd(double K, double tau, double zeta, double wn) {
  require_positive(K, "K", "PD");
  require_positive(tau, "tau", "PD");
  require_positive(zeta, "zeta", "PD");
  require_positive(wn, "wn", "PD");
  const double damping_term = 2.0 * zeta * wn * tau;
  if (!(damping_term > 1.0))
    throw InvalidArgument("PD pole placement needs 2·zeta·wn·tau > 1 (here 2·" + number(zeta) + "·" +
                          number(wn) + "·" + number(tau) + " = " + number(damping_term) +
                          "): kd would be <= 0; raise zeta or wn");
  PidGains gains;
  gains.kp = tau * wn * wn / K;
  gains.kd = (damping_term - 1.0) / K;
  return gains;
}

PidGains design_pid(double K, double tau, double zeta, double wn, double p0) {
  require_positive(K, "K", "PID");
  require_positive(tau, "tau", "PID");
  require_positive(zeta, "zeta", "PID");
  require_positive(wn, "wn", "PID");
  require_positive(p0, "p0 (the third closed-loop pole)", "PID");
  // With the third pole the derivative condition is τ(2ζωn + p0) > 1, weaker than the PD one.
  const double damping_term = tau * (2.0 * zeta * wn + p0);
  if (!(damping_term > 1.0))
    throw InvalidArgument("PID pole placement needs tau·(2·zeta·wn + p0) > 1 (here " + number(tau) +
                          "·(2·" + number(zeta) + "·" + number(wn) + " + " + number(p0) + ") = " +
                          number(damping_term) + "): kd would be <= 0; raise zeta, wn or p0");
  PidGains gains;
  gains.kp = tau * (wn * wn + 2.0 * zeta * wn * p0) / K;
  gains.ki = tau * wn * wn * p0 / K;
  gains.kd = (damping_term - 1.0) / K;
  return gains;
}

PidGains design_standard(double kp, double Ti, double Td) {
  if (!(std::isfinite(kp) && kp != 0.0))
    throw InvalidArgument("standard form needs kp finite and non-zero (here " + number(kp) + ")");
  if (!(Ti > 0.0))  // +∞ allowed: no integral action
    throw InvalidArgument("standard form needs Ti > 0 (here " + number(Ti) + "; use inf for no integral)");
  if (!(std::isfinite(Td) && Td >= 0.0))
    throw InvalidArgument("standard form needs Td finite and >= 0 (here " + number(Td) + ")");
  PidGains gains;
  gains.kp = kp;
  gains.ki = std::isinf(Ti) ? 0.0 : kp / Ti;
  gains.kd = kp * Td;
  return gains;
}

std::complex<double> loop_response(const PlantModel& plant, const PidGains& gains, double omega,
                                   double extra_delay) {
  const Complex s(0.0, omega);
  const Complex controller =
      gains.kp + gains.ki / s + gains.kd * s / (effective_filter(gains) * s + 1.0);
  const Complex motor = plant.K / (s * (plant.tau * s + 1.0));
  return controller * motor * std::exp(-s * (plant.delay + extra_delay));
}

LoopMargins loop_margins(const PlantModel& plant, const PidGains& gains, double extra_delay) {
  return loop_margins(plant, gains, extra_delay, MarginGrid{kOmegaMin, kOmegaMax, kPointsPerDecade});
}

LoopMargins loop_margins(const PlantModel& plant, const PidGains& gains, double extra_delay, const MarginGrid& grid) {
  validate_analysis_inputs(plant, gains, extra_delay);
  if (!(grid.omega_min > 0.0 && grid.omega_max > grid.omega_min && std::isfinite(grid.omega_max) &&
        grid.points_per_decade >= 10))
    throw InvalidArgument("margin grid: need 0 < omega_min < omega_max < inf and >= 10 points per decade");
  LoopMargins margins;
  const LoopPhase phase = loop_phase(plant, gains, extra_delay);
  const auto log_magnitude = [&](double w) {
    return std::log(std::abs(loop_response(plant, gains, w, extra_delay)));
  };
  const auto sensitivity = [&](double w) {
    return 1.0 / std::abs(1.0 + loop_response(plant, gains, w, extra_delay));
  };

  const double decades = std::log10(grid.omega_max / grid.omega_min);
  const int points = static_cast<int>(std::ceil(grid.points_per_decade * decades - 1e-9)) + 1;
  std::vector<double> omega(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i)
    omega[static_cast<std::size_t>(i)] =
        grid.omega_min * std::pow(10.0, decades * static_cast<double>(i) / static_cast<double>(points - 1));

  double best_gm_distance = std::numeric_limits<double>::infinity();  // |log|L|| at the phase crossover
  double worst_pm = std::numeric_limits<double>::infinity();
  std::size_t ms_index = 0;
  double ms = 0.0;
  double previous_log_magnitude = 0.0;
  bool have_anchor = false;
  double anchor_phase = 0.0, anchor_omega = 0.0;
  for (std::size_t i = 0; i < omega.size(); ++i) {
    const double w = omega[i];
    const double current_log_magnitude = log_magnitude(w);
    const double current_phase = phase(w);
    const double s_value = sensitivity(w);
    if (s_value > ms) {
      ms = s_value;
      ms_index = i;
    }
    // Gain crossovers: log|L| changes sign (L ≡ 0, log = −∞, has none).
    if (i > 0 && std::isfinite(previous_log_magnitude) && std::isfinite(current_log_magnitude) &&
        (previous_log_magnitude > 0.0) != (current_log_magnitude > 0.0)) {
      const double wc = bisect(log_magnitude, omega[i - 1], w);
      const double pm = wrap(kPi + phase(wc)) * kRadToDeg;
      if (pm < worst_pm) {  // several crossovers: the smallest margin, as MATLAB's margin()
        worst_pm = pm;
        margins.phase_margin = pm;
        margins.crossover = wc;
      }
    }
    // Phase crossovers: the continuous phase passes a line −π + 2πk strictly. Grid points within
    // kOnLine of a line decide nothing; a crossing is counted between the last decisive point (the
    // anchor) and the next one on the other side, so touching a line is not crossing it.
    const double offset = current_phase + kPi;
    const double nearest_line = -kPi + 2.0 * kPi * std::nearbyint(offset / (2.0 * kPi));
    if (std::fabs(current_phase - nearest_line) > kOnLine) {
      if (have_anchor) {
        const double k_before = std::floor((anchor_phase + kPi) / (2.0 * kPi));
        const double k_now = std::floor(offset / (2.0 * kPi));
        const double k_first = std::min(k_before, k_now) + 1.0, k_last = std::max(k_before, k_now);
        const auto try_line = [&](double k) {
          const double line = -kPi + 2.0 * kPi * k;
          const double wp = bisect([&](double x) { return phase(x) - line; }, anchor_omega, w);
          const double lm = log_magnitude(wp);
          if (std::fabs(lm) < best_gm_distance) {
            best_gm_distance = std::fabs(lm);
            margins.phase_crossover = wp;
            margins.gain_margin = std::exp(-lm);
            margins.gain_margin_db = -20.0 * lm / std::log(10.0);
          }
        };
        if (k_last - k_first < kMaxLinesPerStep) {
          for (double k = k_first; k <= k_last; k += 1.0) try_line(k);
        } else if (k_last >= k_first) {
          // A long delay winds the phase through many lines within one grid step, where |L| barely
          // changes: the crossing nearest the gain crossover (or the end of the step nearest |L| = 1)
          // decides the gain margin, so three bisections stand for them all. The work per grid point
          // stays bounded however long the delay (--delay 1e300 is answered at once).
          try_line(k_first);
          try_line(k_last);
          const double lm_a = log_magnitude(anchor_omega), lm_b = log_magnitude(w);
          if (std::isfinite(lm_a) && std::isfinite(lm_b) && (lm_a > 0.0) != (lm_b > 0.0)) {
            const double wc = bisect(log_magnitude, anchor_omega, w);
            const double k_near = std::clamp(std::floor((phase(wc) + kPi) / (2.0 * kPi) + 0.5), k_first, k_last);
            try_line(k_near);
          }
        }
      }
      have_anchor = true;
      anchor_phase = current_phase;
      anchor_omega = w;
    }
    previous_log_magnitude = current_log_magnitude;
  }

  // Sensitivity peak: golden-section refinement (in log ω) around the best grid point.
  double a = omega[ms_index == 0 ? 0 : ms_index - 1];
  double b = omega[std::min(ms_index + 1, omega.size() - 1)];
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  double la = std::log(a), lb = std::log(b);
  double lc = lb - golden * (lb - la), ld = la + golden * (lb - la);
  double sc = sensitivity(std::exp(lc)), sd = sensitivity(std::exp(ld));
  for (int i = 0; i < kBisections; ++i) {
    if (sc > sd) {
      lb = ld;
      ld = lc;
      sd = sc;
      lc = lb - golden * (lb - la);
      sc = sensitivity(std::exp(lc));
    } else {
      la = lc;
      lc = ld;
      sc = sd;
      ld = la + golden * (lb - la);
      sd = sensitivity(std::exp(ld));
    }
  }
  const double refined = std::max(sc, sd);
  if (refined > ms) {
    ms = refined;
    margins.ms_frequency = std::exp(sc > sd ? lc : ld);
  } else {
    margins.ms_frequency = omega[ms_index];
  }
  margins.ms = ms;
  return margins;
}

LinearAnalysis analyze_linear(const PlantModel& plant, const PidGains& gains) {
  validate_analysis_inputs(plant, gains, 0.0);
  LinearAnalysis analysis;
  const ControllerFraction c = controller_fraction(gains);
  const Polynomial filter = {c.Tf, 1.0};
  // 1 + C P = 0 with C = Nc/(s^i (Tf s + 1)), P = K/(s (τ s + 1)):
  //   s^(1+i) (τ s + 1)(Tf s + 1) + K Nc = 0.
  Polynomial denominator = multiply({plant.tau, 1.0}, filter);
  denominator = multiply(denominator, c.integrators == 1 ? Polynomial{1.0, 0.0, 0.0} : Polynomial{1.0, 0.0});
  const Polynomial characteristic = add(denominator, scale(c.numerator, plant.K));
  analysis.poles = roots(characteristic);

  // Reference path: U = (kp b + ki/s) R + [kd s/(Tf s + 1)] R (derivative on error only) − C Y.
  const double b = gains.setpoint_weight;
  Polynomial reference_numerator;
  if (gains.ki != 0.0) {
    reference_numerator = multiply({gains.kp * b, gains.ki}, filter);
    if (gains.derivative_on == DerivativeOn::kError)
      reference_numerator = add(reference_numerator, {gains.kd, 0.0, 0.0});
  } else {  // the same with the common factor s removed, as in the characteristic polynomial
    reference_numerator = scale(filter, gains.kp * b);
    if (gains.derivative_on == DerivativeOn::kError)
      reference_numerator = add(reference_numerator, {gains.kd, 0.0});
  }
  reference_numerator = trim_leading_zeros(reference_numerator);
  if (!reference_numerator.empty()) analysis.zeros = roots(reference_numerator);

  double largest = 1.0;
  for (const Complex& p : analysis.poles) largest = std::max(largest, std::abs(p));
  analysis.stable = !analysis.poles.empty();
  for (const Complex& p : analysis.poles)
    if (!(p.real() < -kStabilityTolerance * largest)) analysis.stable = false;

  analysis.continuous = loop_margins(plant, gains, 0.0);
  analysis.sampled = loop_margins(plant, gains, 0.5 * gains.Ts);
  return analysis;
}

}  // namespace motortune
