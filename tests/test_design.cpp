// Analytic designs (lab report) and the linear analysis of a design.
#include "motortune/design.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "motortune/error.hpp"

namespace motortune {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;
constexpr double kLabK = 4.9;      // lab report plant [rad/(V·s)]
constexpr double kLabTau = 0.085;  // [s]
// Roots of cubics/quartics from a companion matrix polished by Newton: relative 1e-9 is generous.
constexpr double kRootTolerance = 1e-9;
// Margins: bisection to machine precision in ω, so the hand computations agree to rounding.
constexpr double kPhaseTolerance = 1e-6;     // [deg]
constexpr double kFrequencyTolerance = 1e-7;  // relative

// Half a unit of the last digit the lab report prints.
double printed(double digits_unit) { return 0.5 * digits_unit; }

PlantModel lab_plant(double delay = 0.0) {
  PlantModel plant;
  plant.K = kLabK;
  plant.tau = kLabTau;
  plant.delay = delay;
  return plant;
}

// Independent evaluation of 1 + C(s)P(s) at a complex s (for residuals at the poles).
Complex one_plus_loop(const PlantModel& p, const PidGains& g, Complex s) {
  const double Tf = g.kd != 0.0 ? g.Tf : 0.0;
  return 1.0 + (g.kp + g.ki / s + g.kd * s / (Tf * s + 1.0)) * p.K / (s * (p.tau * s + 1.0));
}

// Independent bisection for a monotone (over [a, b]) equation f(ω) = 0.
double solve(const std::function<double(double)>& f, double a, double b) {
  double fa = f(a);
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (a + b);
    const double fm = f(m);
    if ((fm < 0.0) == (fa < 0.0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

std::string message_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(Design, PdMatchesLabReport) {
  // Lab report: (ζ 0.8, ωn 10) → kp 1.735, kd 0.0735; (0.6, 15) → kp 3.903, kd 0.108.
  const PidGains slow = design_pd(kLabK, kLabTau, 0.8, 10.0);
  EXPECT_NEAR(slow.kp, 1.735, printed(1e-3));
  EXPECT_NEAR(slow.kd, 0.0735, printed(1e-4));
  EXPECT_EQ(slow.ki, 0.0);
  const PidGains fast = design_pd(kLabK, kLabTau, 0.6, 15.0);
  EXPECT_NEAR(fast.kp, 3.903, printed(1e-3));
  EXPECT_NEAR(fast.kd, 0.108, printed(1e-3));
  // Other fields keep their defaults.
  EXPECT_EQ(fast.Tf, 0.0);
  EXPECT_EQ(fast.Ts, PidGains{}.Ts);
  EXPECT_TRUE(std::isinf(fast.u_max));
}

TEST(Design, PidMatchesLabReport) {
  // Lab report: (0.6, 15), p0 = 1 → 4.215, 3.903, 0.1255; p0 = 2 → 4.528, 7.806, 0.1429.
  const PidGains one = design_pid(kLabK, kLabTau, 0.6, 15.0, 1.0);
  EXPECT_NEAR(one.kp, 4.215, printed(1e-3));
  EXPECT_NEAR(one.ki, 3.903, printed(1e-3));
  EXPECT_NEAR(one.kd, 0.1255, printed(1e-4));
  const PidGains two = design_pid(kLabK, kLabTau, 0.6, 15.0, 2.0);
  EXPECT_NEAR(two.kp, 4.528, printed(1e-3));
  EXPECT_NEAR(two.ki, 7.806, printed(1e-3));
  EXPECT_NEAR(two.kd, 0.1429, printed(1e-4));
}

TEST(Design, StandardFormMatchesLabReport) {
  // Lab report root locus: kp 2.9, Ti 0.31, Td 0.08 → ki 9.355, kd 0.232.
  const PidGains g = design_standard(2.9, 0.31, 0.08);
  EXPECT_DOUBLE_EQ(g.kp, 2.9);
  EXPECT_NEAR(g.ki, 9.355, printed(1e-3));
  EXPECT_NEAR(g.kd, 0.232, printed(1e-3));
  const PidGains pd = design_standard(2.0, HUGE_VAL, 0.05);  // Ti = ∞: no integral action
  EXPECT_EQ(pd.ki, 0.0);
  EXPECT_DOUBLE_EQ(pd.kd, 0.1);
}

TEST(Design, RefusesInfeasibleOrInvalidParameters) {
  const std::string pd_message = message_of([] { design_pd(kLabK, kLabTau, 0.5, 5.0); });
  EXPECT_NE(pd_message.find("2·zeta·wn·tau > 1"), std::string::npos) << pd_message;
  EXPECT_NE(pd_message.find("0.425"), std::string::npos) << pd_message;
  EXPECT_NE(pd_message.find("kd would be <= 0"), std::string::npos) << pd_message;
  EXPECT_THROW(design_pd(0.0, kLabTau, 0.6, 15.0), InvalidArgument);
  EXPECT_THROW(design_pd(kLabK, -0.1, 0.6, 15.0), InvalidArgument);
  EXPECT_THROW(design_pd(kLabK, kLabTau, 0.0, 15.0), InvalidArgument);
  EXPECT_THROW(design_pd(kLabK, kLabTau, 0.6, -1.0), InvalidArgument);
  EXPECT_THROW(design_pd(kLabK, kLabTau, 0.6, std::nan("")), InvalidArgument);
  EXPECT_NE(message_of([] { design_pd(kLabK, kLabTau, -0.6, 15.0); }).find("zeta"), std::string::npos);
  // PID: τ(2ζωn + p0) = 0.085·(2·0.5·5 + 1) = 0.51 ≤ 1.
  const std::string pid_message = message_of([] { design_pid(kLabK, kLabTau, 0.5, 5.0, 1.0); });
  EXPECT_NE(pid_message.find("tau·(2·zeta·wn + p0) > 1"), std::string::npos) << pid_message;
  EXPECT_NE(pid_message.find("0.51"), std::string::npos) << pid_message;
  EXPECT_THROW(design_pid(kLabK, kLabTau, 0.6, 15.0, 0.0), InvalidArgument);
  EXPECT_NE(message_of([] { design_pid(kLabK, kLabTau, 0.6, 15.0, -1.0); }).find("p0"), std::string::npos);
  // A large third pole makes PID feasible where PD is not: τ(2·0.5·5 + 10) = 1.275.
  EXPECT_NO_THROW(design_pid(kLabK, kLabTau, 0.5, 5.0, 10.0));
  EXPECT_THROW(design_standard(2.0, 0.0, 0.1), InvalidArgument);
  EXPECT_THROW(design_standard(2.0, 0.3, -0.1), InvalidArgument);
  EXPECT_THROW(design_standard(std::nan(""), 0.3, 0.1), InvalidArgument);
}

void expect_roots(std::vector<Complex> actual, std::vector<Complex> expected) {
  ASSERT_EQ(actual.size(), expected.size());
  const auto order = [](const Complex& a, const Complex& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  };
  std::sort(expected.begin(), expected.end(), order);
  for (std::size_t i = 0; i < actual.size(); ++i)
    EXPECT_LE(std::abs(actual[i] - expected[i]), kRootTolerance * std::max(1.0, std::abs(expected[i])))
        << "root " << i << ": " << actual[i] << " vs " << expected[i];
}

TEST(LinearAnalysis, PdPolesAreThePlacedPair) {
  for (const auto& [zeta, wn] : {std::pair{0.8, 10.0}, std::pair{0.6, 15.0}, std::pair{0.3, 40.0}}) {
    const LinearAnalysis a = analyze_linear(lab_plant(), design_pd(kLabK, kLabTau, zeta, wn));
    const double wd = wn * std::sqrt(1.0 - zeta * zeta);
    expect_roots(a.poles, {{-zeta * wn, -wd}, {-zeta * wn, wd}});
    EXPECT_TRUE(a.zeros.empty());  // derivative on measurement, no filter: no reference zeros
    EXPECT_TRUE(a.stable);
  }
}

TEST(LinearAnalysis, PidAddsTheThirdPoleAndThePiZero) {
  for (const double p0 : {1.0, 2.0, 20.0}) {
    const PidGains g = design_pid(kLabK, kLabTau, 0.6, 15.0, p0);
    const LinearAnalysis a = analyze_linear(lab_plant(), g);
    expect_roots(a.poles, {{-9.0, -12.0}, {-9.0, 12.0}, {-p0, 0.0}});
    expect_roots(a.zeros, {{-g.ki / g.kp, 0.0}});
    EXPECT_TRUE(a.stable);
  }
}

TEST(LinearAnalysis, ZerosFollowSetpointWeightDerivativeAndFilter) {
  PidGains g = design_pid(kLabK, kLabTau, 0.6, 15.0, 2.0);
  g.setpoint_weight = 0.5;
  expect_roots(analyze_linear(lab_plant(), g).zeros, {{-g.ki / (0.5 * g.kp), 0.0}});
  g.setpoint_weight = 1.0;
  g.Tf = 0.01;  // the filter adds its pole to the loop and its zero to the reference path
  const LinearAnalysis filtered = analyze_linear(lab_plant(), g);
  expect_roots(filtered.zeros, {{-g.ki / g.kp, 0.0}, {-100.0, 0.0}});
  ASSERT_EQ(filtered.poles.size(), 4u);
  for (const Complex& p : filtered.poles)
    EXPECT_LT(std::abs(one_plus_loop(lab_plant(), g, p)), 1e-8) << p;  // 1 + L(p) = 0
  // Derivative on error: zeros of kd s² + kp s + ki (Tf = 0).
  g.Tf = 0.0;
  g.derivative_on = DerivativeOn::kError;
  const double disc = g.kp * g.kp - 4.0 * g.kd * g.ki;
  ASSERT_GT(disc, 0.0);
  expect_roots(analyze_linear(lab_plant(), g).zeros,
               {{(-g.kp - std::sqrt(disc)) / (2.0 * g.kd), 0.0},
                {(-g.kp + std::sqrt(disc)) / (2.0 * g.kd), 0.0}});
  // PD on error: kp + kd s.
  PidGains pd = design_pd(kLabK, kLabTau, 0.6, 15.0);
  pd.derivative_on = DerivativeOn::kError;
  expect_roots(analyze_linear(lab_plant(), pd).zeros, {{-pd.kp / pd.kd, 0.0}});
}

TEST(LinearAnalysis, DetectsInstability) {
  // τ s³ + (1 + K kd) s² + K kp s + K ki is Hurwitz iff (1 + K kd) kp > τ ki (Routh).
  PidGains g;
  g.kp = 2.0;
  g.kd = 0.05;
  const double critical_ki = (1.0 + kLabK * g.kd) * g.kp / kLabTau;
  g.ki = 0.9 * critical_ki;
  EXPECT_TRUE(analyze_linear(lab_plant(), g).stable);
  g.ki = 1.1 * critical_ki;
  const LinearAnalysis unstable = analyze_linear(lab_plant(), g);
  EXPECT_FALSE(unstable.stable);
  EXPECT_LT(unstable.continuous.phase_margin, 0.0);
  // No gains: the open-loop integrator remains a pole at 0, which is not stable.
  EXPECT_FALSE(analyze_linear(lab_plant(), PidGains{}).stable);
}

TEST(LoopMargins, ProportionalOnMotorMatchesHandComputation) {
  PidGains p;
  p.kp = 2.0;
  const double loop_gain = kLabK * p.kp;
  // |L(jω)| = K kp/(ω√(1 + τ²ω²)) = 1 ⇒ ω² = (√(1 + 4τ²(K kp)²) − 1)/(2τ²).
  const double wc = std::sqrt((std::sqrt(1.0 + 4.0 * kLabTau * kLabTau * loop_gain * loop_gain) - 1.0) /
                              (2.0 * kLabTau * kLabTau));
  const LoopMargins m = loop_margins(lab_plant(), p);
  EXPECT_NEAR(m.crossover, wc, kFrequencyTolerance * wc);
  EXPECT_NEAR(m.phase_margin, 90.0 - std::atan(kLabTau * wc) * 180.0 / kPi, kPhaseTolerance);
  // Continuous: the phase −90° − atan(τω) never reaches −180°.
  EXPECT_TRUE(std::isinf(m.gain_margin));
  EXPECT_TRUE(std::isinf(m.phase_crossover));
  // |S(jωc)| = 1/(2 sin(PM/2)) ≤ Ms.
  EXPECT_GE(m.ms, 1.0 / (2.0 * std::sin(m.phase_margin * kPi / 360.0)) - 1e-12);
  EXPECT_GE(m.ms, 1.0);
}

TEST(LoopMargins, DelayMakesTheGainMarginFinite) {
  PidGains p;
  p.kp = 2.0;
  constexpr double delay = 0.01;
  const double loop_gain = kLabK * p.kp;
  // Phase −90° − atan(τω) − ωT = −180° ⇔ atan(τω) + ωT = π/2; GM = ω√(1 + τ²ω²)/(K kp).
  const double wp = solve([&](double w) { return std::atan(kLabTau * w) + w * delay - kPi / 2.0; },
                          1e-3, 1e4);
  const double gm = wp * std::sqrt(1.0 + kLabTau * kLabTau * wp * wp) / loop_gain;
  const double wc = std::sqrt((std::sqrt(1.0 + 4.0 * kLabTau * kLabTau * loop_gain * loop_gain) - 1.0) /
                              (2.0 * kLabTau * kLabTau));
  const double pm = 90.0 - (std::atan(kLabTau * wc) + wc * delay) * 180.0 / kPi;
  for (const bool as_extra : {false, true}) {
    SCOPED_TRACE(as_extra ? "extra delay" : "plant delay");
    const LoopMargins m = as_extra ? loop_margins(lab_plant(), p, delay) : loop_margins(lab_plant(delay), p);
    EXPECT_NEAR(m.phase_crossover, wp, kFrequencyTolerance * wp);
    EXPECT_NEAR(m.gain_margin, gm, 1e-7 * gm);
    EXPECT_NEAR(m.gain_margin_db, 20.0 * std::log10(gm), 1e-6);
    EXPECT_NEAR(m.phase_margin, pm, kPhaseTolerance);
    // |S| at the phase crossover is GM/(GM − 1) ≤ Ms.
    EXPECT_GE(m.ms, gm / (gm - 1.0) - 1e-9);
  }
}

TEST(LoopMargins, PeakSensitivityMatchesADenseScan) {
  const PidGains g = design_pid(kLabK, kLabTau, 0.6, 15.0, 2.0);
  const LoopMargins m = loop_margins(lab_plant(), g, 0.0005);
  double scanned = 0.0;
  for (int i = 0; i <= 400000; ++i) {
    const double w = std::pow(10.0, -1.0 + 5.0 * i / 400000.0);
    scanned = std::max(scanned, 1.0 / std::abs(1.0 + loop_response(lab_plant(), g, w, 0.0005)));
  }
  EXPECT_NEAR(m.ms, scanned, 1e-6 * scanned);  // the dense scan is itself within ~1e-8 of the peak
  EXPECT_GE(m.ms, scanned - 1e-12);
  EXPECT_NEAR(1.0 / std::abs(1.0 + loop_response(lab_plant(), g, m.ms_frequency, 0.0005)), m.ms, 1e-12);
}

TEST(LoopMargins, PidOnIntegratorHasNoSpuriousLowFrequencyCrossover) {
  // L has a double pole at 0: the phase starts at −180° (from above, the PI zero leads). Without
  // delay it never returns to −180°, so there is no phase crossover and GM is infinite.
  const PidGains g = design_pid(kLabK, kLabTau, 0.6, 15.0, 1.0);
  const LoopMargins m = loop_margins(lab_plant(), g);
  EXPECT_TRUE(std::isinf(m.gain_margin)) << "phase crossover at " << m.phase_crossover;
  EXPECT_GT(m.phase_margin, 0.0);
  // PI with Ti < τ: the phase stays below −180° at every frequency; it never crosses either.
  const PidGains lagging = design_standard(1.0, 0.02, 0.0);
  const LoopMargins lm = loop_margins(lab_plant(), lagging);
  EXPECT_TRUE(std::isinf(lm.phase_crossover));
  EXPECT_LT(lm.phase_margin, 0.0);
  EXPECT_FALSE(analyze_linear(lab_plant(), lagging).stable);
}

TEST(LoopMargins, SampledPidGainMarginMatchesDirectComputation) {
  const PidGains g = design_pid(kLabK, kLabTau, 0.6, 15.0, 1.0);
  const double hold = 0.5 * g.Ts;
  // arg L = atan2(kp ω, ki − kd ω²) − 180° − atan(τω) − ω Ts/2 = −180°.
  const auto phase_gap = [&](double w) {
    return std::atan2(g.kp * w, g.ki - g.kd * w * w) - std::atan(kLabTau * w) - w * hold;
  };
  const double wp = solve(phase_gap, 50.0, 1e5);
  const double magnitude = std::hypot(g.ki - g.kd * wp * wp, g.kp * wp) * kLabK /
                           (wp * wp * std::sqrt(1.0 + kLabTau * kLabTau * wp * wp));
  const LinearAnalysis a = analyze_linear(lab_plant(), g);
  EXPECT_NEAR(a.sampled.phase_crossover, wp, kFrequencyTolerance * wp);
  EXPECT_NEAR(a.sampled.gain_margin, 1.0 / magnitude, 1e-7 / magnitude);
  EXPECT_TRUE(std::isinf(a.continuous.gain_margin));
}

TEST(LoopMargins, SampledMarginsAreSmallerThanContinuous) {
  for (const PidGains& g : {design_pd(kLabK, kLabTau, 0.8, 10.0), design_pd(kLabK, kLabTau, 0.6, 15.0),
                            design_pid(kLabK, kLabTau, 0.6, 15.0, 2.0), design_standard(2.9, 0.31, 0.08)}) {
    const LinearAnalysis a = analyze_linear(lab_plant(), g);
    EXPECT_LT(a.sampled.phase_margin, a.continuous.phase_margin);
    EXPECT_TRUE(std::isfinite(a.sampled.gain_margin));
    EXPECT_LT(a.sampled.gain_margin, a.continuous.gain_margin);
    EXPECT_GE(a.sampled.ms, a.continuous.ms);
    EXPECT_NEAR(a.sampled.crossover, a.continuous.crossover, 1e-9 * a.continuous.crossover);  // |e^{-jωT}| = 1
    for (const LoopMargins* m : {&a.continuous, &a.sampled})
      EXPECT_GE(m->ms, 1.0 / (2.0 * std::sin(m->phase_margin * kPi / 360.0)) - 1e-12);
  }
}

TEST(LoopMargins, RejectsInvalidInputs) {
  PidGains g = design_pd(kLabK, kLabTau, 0.6, 15.0);
  EXPECT_THROW(loop_margins(lab_plant(), g, -0.001), InvalidArgument);
  PlantModel bad = lab_plant();
  bad.tau = 0.0;
  EXPECT_THROW(analyze_linear(bad, g), InvalidArgument);
  g.Ts = 0.0;
  EXPECT_THROW(analyze_linear(lab_plant(), g), InvalidArgument);
}

}  // namespace
}  // namespace motortune
