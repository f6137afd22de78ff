// Tests of the tuning layer: online candidate figures, requirements, baselines, the NLopt search,
// robust sampling and the tuning files (spec.json, gains.json, exports).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "motortune/design.hpp"
#include "motortune/error.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/io/gain_export.hpp"
#include "motortune/io/tune_json.hpp"
#include "motortune/metrics.hpp"
#include "motortune/simulation.hpp"
#include "motortune/tune.hpp"

namespace motortune {
namespace {

// The lab report's plant (K 4.9 rad/(V·s), τ 0.085 s) on its 12 V supply, with 0.3 V of Coulomb
// friction: an assumed level that reproduces the report's PD steady-state error ≈ Vc/kp
// (0.17 rad for kp 1.735).
PlantModel lab_plant() {
  PlantModel p;
  p.K = 4.9;
  p.tau = 0.085;
  p.coulomb = 0.3;
  p.static_friction = 0.3;
  p.u_max = 12.0;
  return p;
}

// The issue's spec that the lab designs miss: 1 rad step, overshoot ≤ 3 %, 2 % settling ≤ 0.2 s,
// steady-state error ≤ 0.01 rad.
TuneSpec lab_spec() {
  TuneSpec s;
  s.step = 1.0;
  s.max_overshoot = 3.0;
  s.max_settling_time = 0.2;
  s.max_steady_state_error = 0.01;
  return s;
}

StepMetrics stored_metrics(const PlantModel& plant, const PidGains& gains, const TuneSpec& spec) {
  SimulationOptions options;
  options.duration = effective_horizon(spec);
  const Trajectory t = simulate_closed_loop(plant, gains, make_step(spec.step), options);
  StepMetricsOptions mo;
  mo.settling_band = spec.settling_band;
  mo.u_max = gains.u_max;
  // The tuner's figures are of the motor (the true angle), not of its sensor.
  return step_metrics(t.time, t.reference, t.position, t.input, mo);
}

// Online and stored figures come from the same samples; they differ only by the order of rounding.
constexpr double kFigureTolerance = 1e-9;

void expect_same(double online, double stored, const char* what) {
  if (std::isnan(stored)) {
    EXPECT_TRUE(std::isnan(online)) << what << ": online " << online << ", stored NaN";
  } else {
    EXPECT_NEAR(online, stored, kFigureTolerance * std::max(1.0, std::fabs(stored))) << what;
  }
}

TEST(CandidateEvaluator, OnlineFiguresMatchStepMetricsOfTheStoredTrajectory) {
  struct Case {
    PlantModel plant;
    double kp, ki, kd, Tf;
  };
  PlantModel delayed = lab_plant();
  delayed.delay = 0.0025;          // 2.5 samples: split hold intervals
  delayed.counts_per_unit = 600.0;  // quantized sensor
  delayed.static_friction = 0.5;
  PlantModel linear;
  linear.K = 4.9;
  linear.tau = 0.085;
  PlantModel sticky = lab_plant();
  sticky.static_friction = 1.0;
  const std::vector<Case> cases = {
      {lab_plant(), 1.735, 0.0, 0.0735, 0.0},   // PD: steady-state error, never overshoots
      {lab_plant(), 2.9, 9.355, 0.232, 0.0},    // root locus: overshoot, slow integral creep
      {lab_plant(), 200.0, 0.01, 3.0, 0.002},   // saturating, filtered D
      {delayed, 4.0, 5.0, 0.15, 0.001},
      {linear, 3.9, 0.0, 0.108, 0.0},           // underdamped linear loop, no friction
      {sticky, 4.0, 40.0, 0.2, 0.0},            // friction hunting: never settles
  };
  TuneSpec spec = lab_spec();
  spec.max_settling_time = 0.3;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE("case " + std::to_string(i));
    const Case& c = cases[i];
    CandidateEvaluator evaluator(c.plant, spec);
    const PidGains g = make_controller(spec, c.plant, c.kp, c.ki, c.kd, c.Tf);
    const TuneMetrics online = evaluator.evaluate(g);
    const StepMetrics stored = stored_metrics(c.plant, g, spec);
    ASSERT_FALSE(online.unstable);
    expect_same(online.final_value, stored.final_value, "final value");
    expect_same(online.steady_state_error, stored.steady_state_error, "steady-state error");
    expect_same(online.rise_time, stored.rise_time, "rise time");
    expect_same(online.settling_time, stored.settling_time, "settling time");
    expect_same(online.overshoot_percent, stored.overshoot_percent, "overshoot");
    expect_same(online.peak, stored.peak, "peak");
    expect_same(online.peak_time, stored.peak_time, "peak time");
    expect_same(online.iae, stored.iae, "IAE");
    expect_same(online.itae, stored.itae, "ITAE");
    expect_same(online.max_abs_input, stored.max_abs_input, "max |u|");
    expect_same(online.saturated_fraction, stored.saturated_fraction, "saturated fraction");
  }
}

TEST(CandidateEvaluator, DetectsHuntingWithStaticAboveCoulombAndStrongIntegral) {
  // kp 4, ki 40, kd 0.2 is linearly stable (sampled-loop phase margin ≈ 35°); on Coulomb friction
  // alone the motor comes to rest, with static friction above Coulomb it keeps breaking away.
  TuneSpec spec = lab_spec();
  spec.max_settling_time = 0.5;  // horizon 5 s: the hold is the last 2.5 s
  PlantModel coulomb_only = lab_plant();
  PlantModel sticky = lab_plant();
  sticky.static_friction = 1.0;
  const PidGains g = make_controller(spec, sticky, 4.0, 40.0, 0.2, 0.0);
  ASSERT_GT(sampled_margins(sticky, g).phase_margin, 20.0);

  CandidateEvaluator calm(coulomb_only, spec);
  const TuneMetrics settled = calm.evaluate(g);
  EXPECT_FALSE(settled.hunting);
  EXPECT_EQ(settled.hold_reversals, 0);

  CandidateEvaluator hunting(sticky, spec);
  const TuneMetrics cycling = hunting.evaluate(g);
  EXPECT_TRUE(cycling.hunting);
  EXPECT_GE(cycling.hold_reversals, 2);
  EXPECT_GT(cycling.hold_swing, effective_hunting_threshold(spec));
  const auto requirements = check_requirements(spec, cycling, sampled_margins(sticky, g));
  bool reported = false;
  for (const Requirement& q : requirements)
    if (q.name == "hunting_reversals") reported = !q.met;
  EXPECT_TRUE(reported);
  EXPECT_FALSE(score(spec, cycling, nullptr).satisfied);
}

TEST(CandidateEvaluator, DivergingOrInvalidCandidatesCostAFinitePenaltyWithoutThrowing) {
  PlantModel linear;  // no saturation: an unstable loop grows without bound
  linear.K = 4.9;
  linear.tau = 0.085;
  linear.delay = 0.01;
  const TuneSpec spec = lab_spec();
  CandidateEvaluator evaluator(linear, spec);
  const TuneMetrics diverged = evaluator.evaluate(make_controller(spec, linear, 300.0, 0.0, 0.0, 0.0));
  EXPECT_TRUE(diverged.unstable);
  EXPECT_EQ(score(spec, diverged, nullptr).cost, kUnstableCost);
  const TuneMetrics nan_gain = evaluator.evaluate(make_controller(spec, linear, std::nan(""), 1.0, 0.1, 0.0));
  EXPECT_TRUE(nan_gain.unstable);
  EXPECT_TRUE(std::isfinite(score(spec, nan_gain, nullptr).cost));
}

TEST(TuneSpec, ValidationNamesTheOffendingField) {
  TuneSpec s;
  s.max_overshoot = -1.0;
  try {
    validate_spec(s);
    FAIL() << "negative overshoot accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("max_overshoot"), std::string::npos) << e.what();
  }
  s = TuneSpec{};
  s.sample_time = 0.0;
  EXPECT_THROW(validate_spec(s), InvalidArgument);
  s = TuneSpec{};
  s.step = 0.0;
  EXPECT_THROW(CandidateEvaluator(lab_plant(), s), InvalidArgument);
}

TEST(Baselines, LabDesignsReproduceTheReportGains) {
  // Lab report: PD (0.8, 10) → kp 1.735, kd 0.0735; PD (0.6, 15) → 3.903, 0.108; PID p0 = 1 →
  // 4.215, 3.903, 0.1255; p0 = 2 → 4.528, 7.806, 0.1429; root locus → 2.9, 9.355, 0.232.
  constexpr double kReportRounding = 6e-4;  // the report prints 3–4 significant digits
  const std::vector<Baseline> b = score_baselines(lab_plant(), lab_spec());
  ASSERT_EQ(b.size(), 6u);
  const double expected[5][3] = {{1.735, 0.0, 0.0735}, {3.903, 0.0, 0.108}, {4.215, 3.903, 0.1255},
                                 {4.528, 7.806, 0.1429}, {2.9, 9.355, 0.232}};
  for (int i = 0; i < 5; ++i) {
    SCOPED_TRACE(b[static_cast<std::size_t>(i)].name);
    const PidGains& g = b[static_cast<std::size_t>(i)].gains;
    EXPECT_NEAR(g.kp, expected[i][0], kReportRounding * 10);
    EXPECT_NEAR(g.ki, expected[i][1], kReportRounding * 10);
    EXPECT_NEAR(g.kd, expected[i][2], kReportRounding);
  }
  // SIMC with θ = Ts/2 = 0.5 ms, τc = max(θ, τ) = τ: Kc = 1/(K(τc + θ)), τI = 4(τc + θ), τD = τ.
  const double kc = 1.0 / (4.9 * (0.085 + 0.0005));
  const double ti = 4.0 * (0.085 + 0.0005);
  EXPECT_NEAR(b[5].gains.kp, kc * (1.0 + 0.085 / ti), 1e-12);
  EXPECT_NEAR(b[5].gains.ki, kc / ti, 1e-12);
  EXPECT_NEAR(b[5].gains.kd, kc * 0.085, 1e-12);
}

TEST(Tune, MeetsASpecTheLabDesignsMissAndHoldsWhenResimulated) {
  const PlantModel plant = lab_plant();
  const TuneSpec spec = lab_spec();
  const TuneResult r = tune(plant, spec);
  ASSERT_EQ(r.baselines.size(), 6u);
  for (std::size_t i = 0; i < 5; ++i)  // the lab's five designs
    EXPECT_FALSE(r.baselines[i].score.satisfied) << r.baselines[i].name;
  ASSERT_TRUE(r.satisfied) << r.optimizer_message;
  EXPECT_EQ(r.status, TuneStatus::kSatisfied);
  for (const Requirement& q : r.requirements) EXPECT_TRUE(q.met) << q.name << " " << q.achieved;

  // A separate path: the stored closed-loop log of simulate_closed_loop, judged by step_metrics.
  const StepMetrics m = stored_metrics(plant, r.gains, spec);
  EXPECT_LE(m.overshoot_percent, spec.max_overshoot);
  EXPECT_LE(m.settling_time, spec.max_settling_time);
  EXPECT_LE(std::fabs(m.steady_state_error), spec.max_steady_state_error);
  EXPECT_FALSE(r.metrics.hunting);

  // Beats every design on the objective it minimizes, and on the plain IAE.
  for (const Baseline& b : r.baselines) {
    if (!b.applicable) continue;
    EXPECT_LT(r.cost, b.score.cost) << b.name;
    EXPECT_LT(r.nominal_score.objective, b.score.objective) << b.name;
  }
  EXPECT_EQ(r.history.size(), static_cast<std::size_t>(r.evaluations));
  EXPECT_LE(r.evaluations, TuneOptions{}.max_evaluations);
}

TEST(Tune, InfeasibleSpecSaysWhichRequirementMissesAndByHowMuch) {
  // 1 rad in 20 ms is beyond the 12 V supply: at full voltage the motor needs ≈ 54 ms for 1 rad
  // from rest (½·(K·12/τ)·t² = 1).
  TuneSpec spec = lab_spec();
  spec.max_settling_time = 0.02;
  TuneOptions options;
  options.max_evaluations = 400;
  const TuneResult r = tune(lab_plant(), spec, options);
  EXPECT_FALSE(r.satisfied);
  EXPECT_EQ(r.status, TuneStatus::kInfeasible);
  bool found = false;
  for (const Requirement& q : r.requirements) {
    if (q.name != "settling_time") continue;
    found = true;
    EXPECT_FALSE(q.met);
    EXPECT_GT(q.miss, 0.03);  // the physics bound above, minus the limit
    if (!std::isnan(q.achieved)) {
      EXPECT_NEAR(q.miss, q.achieved - q.limit, 1e-12);
    }
  }
  EXPECT_TRUE(found);
}

TEST(Tune, SameSeedGivesTheSameGains) {
  TuneOptions options;
  options.algorithm = "mlsl-lds";  // randomized: the seed matters
  options.max_evaluations = 300;
  options.seed = 42;
  const TuneResult a = tune(lab_plant(), lab_spec(), options);
  const TuneResult b = tune(lab_plant(), lab_spec(), options);
  EXPECT_EQ(a.gains.kp, b.gains.kp);
  EXPECT_EQ(a.gains.ki, b.gains.ki);
  EXPECT_EQ(a.gains.kd, b.gains.kd);
  EXPECT_EQ(a.history, b.history);
  options.algorithm = "crs2";
  const TuneResult c = tune(lab_plant(), lab_spec(), options);
  options.seed = 43;
  const TuneResult d = tune(lab_plant(), lab_spec(), options);
  EXPECT_NE(c.history, d.history);  // the seed is actually used
}

TEST(Tune, HonoursMarginLimitsAndTunesTheFilterWithinItsBounds) {
  TuneSpec spec = lab_spec();
  // The unconstrained optimum has a phase margin of ≈ 71° (Ms ≈ 1.14): a 75° floor binds.
  spec.min_phase_margin = 75.0;
  spec.max_sensitivity = 1.3;
  spec.tune_filter = true;
  spec.unmodelled = false;  // the margins of the model's own loop (with the unmodelled set: below)
  TuneOptions options;
  options.max_evaluations = 400;
  const TuneResult r = tune(lab_plant(), spec, options);
  ASSERT_TRUE(r.satisfied) << r.optimizer_message;
  const LoopMargins m = sampled_margins(lab_plant(), r.gains);  // recomputed independently of the search
  EXPECT_GE(m.phase_margin, 75.0);
  EXPECT_LE(m.ms, 1.3);
  EXPECT_GE(r.gains.Tf, spec.sample_time * (1.0 - 1e-12));  // Tf ∈ [Ts, 2τ]
  EXPECT_LE(r.gains.Tf, 2.0 * 0.085 * (1.0 + 1e-12));
  bool listed = false;
  for (const Requirement& q : r.requirements) listed = listed || q.name == "sensitivity";
  EXPECT_TRUE(listed);
}

TEST(Tune, RejectsUnknownAlgorithmsAndTinyBudgets) {
  TuneOptions options;
  options.algorithm = "genetic";
  EXPECT_THROW(tune(lab_plant(), lab_spec(), options), InvalidArgument);
  options = TuneOptions{};
  options.max_evaluations = 5;
  EXPECT_THROW(tune(lab_plant(), lab_spec(), options), InvalidArgument);
}

TEST(Tune, DisturbanceFiguresMatchTheStoredRun) {
  TuneSpec spec = lab_spec();
  spec.disturbance_time = 1.0;
  spec.disturbance_amplitude = -3.0;  // a 3 V-equivalent load against the motion
  const PlantModel plant = lab_plant();
  const PidGains g = make_controller(spec, plant, 20.0, 40.0, 0.5, 0.0);
  CandidateEvaluator evaluator(plant, spec);
  const TuneMetrics m = evaluator.evaluate(g);
  ASSERT_TRUE(m.disturbance_run);
  SimulationOptions options;
  options.duration = 1.0 + effective_horizon(spec);
  options.disturbance = {1.0, -3.0};
  const Trajectory t = simulate_closed_loop(plant, g, make_step(1.0), options);
  double peak = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t.time[k] >= 1.0 - 1e-12) peak = std::max(peak, std::fabs(t.reference[k] - t.output[k]));
  EXPECT_NEAR(m.disturbance_peak, peak, 1e-12);
  EXPECT_GT(m.disturbance_peak, 0.01);
  EXPECT_GT(m.recovery_time, 0.0);
  EXPECT_LT(m.recovery_time, effective_horizon(spec));
}

TEST(SamplePlants, SeededDrawsFollowTheStddevAndCorrelation) {
  PlantModel nominal = lab_plant();
  PlantUncertainty u;
  u.names = {"K", "tau", "coulomb", "x0"};  // x0 is not a plant field: marginalized out
  u.stddev = {0.2, 0.004, 0.02, 1.0};
  u.correlation = {1.0, 0.6, 0.0, 0.5,  //
                   0.6, 1.0, 0.0, 0.0,  //
                   0.0, 0.0, 1.0, 0.0,  //
                   0.5, 0.0, 0.0, 1.0};
  constexpr int kCount = 4000;
  const std::vector<PlantModel> plants = sample_plants(nominal, u, kCount, 9);
  ASSERT_EQ(plants.size(), static_cast<std::size_t>(kCount));
  double mk = 0, mt = 0;
  for (const PlantModel& p : plants) {
    mk += p.K;
    mt += p.tau;
  }
  mk /= kCount;
  mt /= kCount;
  double skk = 0, stt = 0, skt = 0;
  for (const PlantModel& p : plants) {
    skk += (p.K - mk) * (p.K - mk);
    stt += (p.tau - mt) * (p.tau - mt);
    skt += (p.K - mk) * (p.tau - mt);
    EXPECT_GE(p.static_friction, p.coulomb);
  }
  // Standard errors for n = 4000: mean σ/√n, correlation ≈ (1 − ρ²)/√n ≈ 0.01; 5 standard errors.
  EXPECT_NEAR(mk, 4.9, 5 * 0.2 / std::sqrt(kCount));
  EXPECT_NEAR(std::sqrt(skk / kCount), 0.2, 0.2 * 5 / std::sqrt(2.0 * kCount));
  EXPECT_NEAR(skt / std::sqrt(skk * stt), 0.6, 0.05);
  const std::vector<PlantModel> again = sample_plants(nominal, u, 3, 9);
  EXPECT_EQ(again[2].K, plants[2].K);
  u.correlation[1] = u.correlation[4] = 1.5;  // not a correlation
  EXPECT_THROW(sample_plants(nominal, u, 3, 9), InvalidArgument);
}

TEST(Tune, RobustTuningReportsTheFractionOfSampledPlantsMeetingTheSpec) {
  PlantUncertainty u;
  u.names = {"K", "tau", "coulomb"};
  u.stddev = {0.25, 0.005, 0.03};
  const std::vector<PlantModel> plants = sample_plants(lab_plant(), u, 6, 3);
  TuneOptions options;
  options.robust_plants = plants;
  options.max_evaluations = 600;
  const TuneResult r = tune(lab_plant(), lab_spec(), options);
  EXPECT_EQ(r.robust_plants, 6);
  int met = 0;
  // Sampled plants are simulated with the unmodelled delay and lag too, and judged on the margins.
  EvaluationPath path;
  path.extra_delay = r.spec.extra_delay;
  path.actuator_lag = r.spec.actuator_lag;
  path.noise_figures = false;
  for (const PlantModel& p : plants) {
    CandidateEvaluator e(p, lab_spec(), path);
    if (score(r.spec, e.evaluate(r.gains), &r.margins).satisfied) ++met;
  }
  EXPECT_DOUBLE_EQ(r.robust_fraction, met / 6.0);
  if (r.satisfied) {
    EXPECT_EQ(met, 6);  // satisfied means every sampled plant meets the spec
  }
}

// --- tuning files ---

TEST(TuneJson, SpecFileLayersOnTheBaseAndNamesBadKeys) {
  const TuneSpec s = io::parse_tune_spec_json(
      R"({"max-overshoot": 2, "max_settling_time": 0.3, "tf": "auto", "max_rise_time": null,
          "disturbance": [1.5, -2], "anti_windup": "back-calculation"})",
      "spec.json");
  EXPECT_EQ(s.max_overshoot, 2.0);
  EXPECT_EQ(s.max_settling_time, 0.3);
  EXPECT_TRUE(s.tune_filter);
  EXPECT_TRUE(std::isinf(s.max_rise_time));
  EXPECT_EQ(s.disturbance_time, 1.5);
  EXPECT_EQ(s.disturbance_amplitude, -2.0);
  EXPECT_EQ(s.anti_windup, AntiWindup::kBackCalculation);
  EXPECT_EQ(s.step, TuneSpec{}.step);  // untouched fields keep the base
  const auto message = [](const std::string& text) {
    try {
      io::parse_tune_spec_json(text, "spec.json");
    } catch (const DataError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(R"({"max_overshot": 3})").rfind("spec.json: max_overshot: unknown key", 0), 0u);
  EXPECT_EQ(message(R"({"max_overshoot": "3"})").rfind("spec.json: max_overshoot: must be a number", 0), 0u);
  EXPECT_EQ(message(R"({"max_overshoot": -3})").rfind("spec.json: max_overshoot: must be >= 0", 0), 0u);
  EXPECT_EQ(message("{\n  \"step\": 1,\n  oops\n}").rfind("spec.json:3:", 0), 0u);
}

TEST(TuneJson, GainsDocumentHasTheIssueKeysAndReadsBackAsGains) {
  TuneOptions options;
  options.max_evaluations = 200;
  const TuneResult r = tune(lab_plant(), lab_spec(), options);
  const nlohmann::json j = io::tune_result_to_json(r, r.spec, options);
  for (const char* key : {"controller", "metrics", "margins", "satisfied", "cost", "evaluations", "history",
                          "baselines", "requirements"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key : {"gain_margin", "phase_margin", "crossover", "ms"}) EXPECT_TRUE(j["margins"].contains(key)) << key;
  for (const char* key : {"name", "kp", "ki", "kd", "metrics", "satisfied"})
    EXPECT_TRUE(j["baselines"][0].contains(key)) << key;
  EXPECT_EQ(j["history"].size(), static_cast<std::size_t>(r.evaluations));
  const io::GainsDocument back = io::parse_gains_json(io::dump_json(j), "gains.json");
  EXPECT_EQ(back.controller.kp, r.gains.kp);
  EXPECT_EQ(back.controller.ki, r.gains.ki);
  EXPECT_EQ(back.controller.kd, r.gains.kd);
  EXPECT_EQ(back.controller.u_max, r.gains.u_max);
}

TEST(TuneJson, ExportsUseEachTargetsNames) {
  PidGains g = make_controller(lab_spec(), lab_plant(), 4.5, 7.8, 0.14, 0.002);
  g.anti_windup = AntiWindup::kBackCalculation;
  const std::string header = io::export_gains(g, io::ExportFormat::kCHeader);
  EXPECT_NE(header.find("#define MOTORTUNE_KP 4.5"), std::string::npos) << header;
  EXPECT_NE(header.find("#define MOTORTUNE_U_MAX 12.0"), std::string::npos) << header;
  EXPECT_NE(header.find("#define MOTORTUNE_KI_TS 0.0078"), std::string::npos) << header;  // ki·Ts
  EXPECT_NE(header.find("#define MOTORTUNE_D_GAIN 46.666666"), std::string::npos) << header;  // kd/(Tf+Ts)
  const std::string yaml = io::export_gains(g, io::ExportFormat::kRos2Yaml);
  for (const char* text : {"  p: 4.5", "  i: 7.8", "  d: 0.14", "u_clamp_max: 12.0", "u_clamp_min: -12.0",
                           "antiwindup_strategy: back_calculation", "tracking_time_constant:", "no derivative filter"})
    EXPECT_NE(yaml.find(text), std::string::npos) << text << "\n" << yaml;
  g.anti_windup = AntiWindup::kClamping;
  EXPECT_NE(io::export_gains(g, io::ExportFormat::kRos2Yaml).find("conditional_integration"), std::string::npos);
  const io::GainsDocument json = io::parse_gains_json(io::export_gains(g, io::ExportFormat::kJson), "x.json");
  EXPECT_EQ(json.controller.kd, 0.14);
  io::ExportFormat f;
  EXPECT_FALSE(io::parse_export_format("yaml", f));
}

TEST(TuneJson, UncertaintyIsReadFromTheModelDocument) {
  const auto doc = nlohmann::json::parse(R"({"stddev": {"K": 0.1, "tau": 0.002, "offset": null},
      "correlation": {"names": ["tau", "K", "offset"], "matrix": [[1, 0.4, null], [0.4, 1, 0], [null, 0, 1]]}})");
  PlantUncertainty u;
  bool correlated = false;
  ASSERT_TRUE(io::read_plant_uncertainty(doc, "model.json", u, correlated));
  EXPECT_TRUE(correlated);
  ASSERT_EQ(u.names.size(), 2u);  // offset's σ is unavailable
  EXPECT_EQ(u.names[0], "K");
  EXPECT_EQ(u.correlation[1], 0.4);
  EXPECT_FALSE(io::read_plant_uncertainty(nlohmann::json::parse("{}"), "model.json", u, correlated));
  const auto bad = nlohmann::json::parse(R"({"stddev": {"K": -1}})");
  EXPECT_THROW(io::read_plant_uncertainty(bad, "model.json", u, correlated), DataError);
}

}  // namespace
}  // namespace motortune

// --- the measurement path and what the model lacks (issue #11) ---

namespace motortune {
namespace {

// The lab plant's sensor of the hardware-like check: 1 mrad of noise before a 4096-count ADC.
constexpr double kLabNoise = 1e-3;                              // [rad]
constexpr double kLabCounts = 4096.0 / (2.0 * 3.14159265358979);  // [counts/rad]

TuneSpec noisy_lab_spec() {
  TuneSpec s;
  s.max_overshoot = 3.0;
  s.max_settling_time = 0.3;
  s.noise_stddev = kLabNoise;
  s.counts_per_unit = kLabCounts;
  return s;
}

// σ of u over the second half of a closed-loop step run, root mean square over `seeds` realizations.
double monte_carlo_hold_noise(const PlantModel& plant, const PidGains& g, const TuneSpec& spec, int seeds) {
  double sum_variance = 0.0;
  for (int seed = 1; seed <= seeds; ++seed) {
    SimulationOptions o;
    o.duration = effective_horizon(spec);
    o.measurement.noise_stddev = spec.noise_stddev;
    o.measurement.counts_per_unit = spec.counts_per_unit;
    o.measurement.seed = static_cast<std::uint64_t>(1000 + seed);  // not the tuner's seeds
    const Trajectory t = simulate_closed_loop(plant, g, make_step(spec.step), o);
    const std::size_t half = t.size() / 2;
    double mean = 0.0;
    for (std::size_t k = half; k < t.size(); ++k) mean += t.input[k];
    mean /= static_cast<double>(t.size() - half);
    double variance = 0.0;
    for (std::size_t k = half; k < t.size(); ++k) variance += (t.input[k] - mean) * (t.input[k] - mean);
    sum_variance += variance / static_cast<double>(t.size() - half);
  }
  return std::sqrt(sum_variance / seeds);
}

// The linear sampled-loop prediction σ_e·‖noise → u‖₂ against a Monte Carlo of the nonlinear
// simulation (friction, saturation, quantization after the noise): the issue asks for 10 %.
TEST(MeasurementPath, LinearNoiseGainMatchesAMonteCarloOfTheNonlinearSimulation) {
  constexpr double kAgreement = 0.10;  // the issue's acceptance figure
  constexpr int kSeeds = 30;           // σ of an RMS over 30 × 1500 samples: well under 1 %
  struct Case {
    const char* name;
    PlantModel plant;
    double kp, ki, kd, Tf;
  };
  PlantModel linear = lab_plant();
  linear.coulomb = linear.static_friction = 0.0;
  const std::vector<Case> cases = {
      {"lab plant with Coulomb friction, a tuned PIDF", lab_plant(), 25.0, 6.0, 0.9, 0.005},
      {"frictionless plant, a fast PIDF", linear, 40.0, 10.0, 1.3, 0.002},
      {"lab plant, a slow PD", lab_plant(), 8.0, 0.0, 0.4, 0.01},
  };
  TuneSpec spec = noisy_lab_spec();
  spec.unmodelled = false;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    EvaluationPath path;
    path.realizations = 1;
    CandidateEvaluator evaluator(c.plant, spec, path);
    const PidGains g = make_controller(evaluator.spec(), c.plant, c.kp, c.ki, c.kd, c.Tf);
    const TuneMetrics m = evaluator.evaluate(g);
    ASSERT_TRUE(m.noise_figures);
    ASSERT_TRUE(std::isfinite(m.input_noise));
    const double simulated = monte_carlo_hold_noise(c.plant, g, evaluator.spec(), kSeeds);
    EXPECT_GT(simulated, 0.01);  // the noise reaches u: the comparison is not 0 against 0
    EXPECT_NEAR(m.input_noise / simulated, 1.0, kAgreement)
        << "predicted " << m.input_noise << " V, simulated " << simulated << " V";
    RecordProperty(c.name, std::to_string(m.input_noise / simulated));
  }
}

// The default tune on the lab plant with its sensor: the gains meet the step spec and keep the
// standstill voltage noise under 4 % of u_max, re-simulated with seeds the tuner never saw.
TEST(MeasurementPath, DefaultTuneKeepsTheStandstillNoiseUnderTheLimit) {
  const TuneResult r = tune(lab_plant(), noisy_lab_spec());
  ASSERT_TRUE(r.satisfied) << r.optimizer_message;
  EXPECT_DOUBLE_EQ(r.spec.max_input_noise, 0.04 * 12.0);
  EXPECT_GT(r.gains.Tf, 0.0);  // the filter is tuned by default
  EXPECT_LE(r.metrics.input_noise, r.spec.max_input_noise);
  constexpr double kMonteCarloSlack = 1.10;  // the realizations the tuner saw vs 30 fresh ones
  EXPECT_LE(monte_carlo_hold_noise(lab_plant(), r.gains, r.spec, 30), kMonteCarloSlack * r.spec.max_input_noise);
  // The uncertainty set was judged and met: the model + delay + lag and the four K/τ corners.
  ASSERT_EQ(r.uncertainty_set.size(), 5u);
  for (const SetMember& member : r.uncertainty_set) EXPECT_TRUE(member.satisfied) << member.name;
  // No gain rests on a bound of the search box.
  EXPECT_TRUE(r.bound_notes.empty()) << r.bound_notes.front();
}

TEST(MeasurementPath, NoiseRaisesTheTunedNoiseGainNotJustTheReport) {
  // The issue's finding: raising the noise 46× gave bit-identical gains. Now the limit binds.
  TuneSpec quiet = noisy_lab_spec();
  quiet.noise_stddev = 2e-4;
  TuneSpec loud = noisy_lab_spec();
  loud.noise_stddev = 5e-3;
  TuneOptions options;
  options.max_evaluations = 400;
  const TuneResult a = tune(lab_plant(), quiet, options);
  const TuneResult b = tune(lab_plant(), loud, options);
  EXPECT_GT(a.gains.kp, 1.5 * b.gains.kp) << "quiet kp " << a.gains.kp << ", loud kp " << b.gains.kp;
  EXPECT_LE(b.metrics.input_noise, b.spec.max_input_noise * (1.0 + 1e-9));
}

TEST(Tune, RefusesAnUnlimitedActuator) {
  PlantModel plant = lab_plant();
  plant.u_max = std::numeric_limits<double>::infinity();
  try {
    tune(plant, lab_spec());
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("u_max"), std::string::npos) << e.what();
  }
  TuneSpec given = lab_spec();
  given.u_max = 12.0;  // the spec's limit is enough
  TuneOptions options;
  options.max_evaluations = 40;
  EXPECT_NO_THROW(tune(plant, given, options));
}

TEST(Tune, UncertaintySetIsTheModelPlusDelayAndLagAndItsFourCorners) {
  const TuneSpec spec = resolve_spec(noisy_lab_spec(), lab_plant());
  std::vector<EvaluationPath> paths;
  const std::vector<PlantModel> set = uncertainty_set(lab_plant(), spec, paths);
  ASSERT_EQ(set.size(), 6u);
  ASSERT_EQ(paths.size(), 6u);
  EXPECT_EQ(paths[0].extra_delay, 0.0);
  EXPECT_EQ(paths[1].extra_delay, spec.sample_time);  // one sample by default
  EXPECT_EQ(paths[1].actuator_lag, spec.sample_time);
  EXPECT_TRUE(paths[1].noise_figures);
  int corners = 0;
  for (std::size_t i = 2; i < set.size(); ++i) {
    EXPECT_NEAR(std::fabs(set[i].K / 4.9 - 1.0), 0.2, 1e-12);
    EXPECT_NEAR(std::fabs(set[i].tau / 0.085 - 1.0), 0.2, 1e-12);
    EXPECT_FALSE(paths[i].noise_figures);
    ++corners;
  }
  EXPECT_EQ(corners, 4);
  TuneSpec none = spec;
  none.unmodelled = false;
  EXPECT_EQ(uncertainty_set(lab_plant(), none, paths).size(), 1u);
}

TEST(Tune, UpperBoundsComeFromTheNoiseLimitAndABoundResultIsNoted) {
  const TuneSpec spec = resolve_spec(noisy_lab_spec(), lab_plant());
  const double sigma = std::sqrt(kLabNoise * kLabNoise + 1.0 / (12.0 * kLabCounts * kLabCounts));
  const GainUpperBounds bounds = gain_upper_bounds(lab_plant(), spec);
  EXPECT_NEAR(bounds.kp, 2.0 * 0.48 / sigma, 1e-9 * bounds.kp);  // P alone passes kp·σ_e
  EXPECT_NEAR(bounds.kd, bounds.kp * (2.0 * 0.085 + 0.001), 1e-9 * bounds.kd);
  TuneOptions options;
  options.max_evaluations = 200;
  options.kp = {0.5, 2.0};  // far below what the spec needs: the search ends on the bound
  const TuneResult r = tune(lab_plant(), noisy_lab_spec(), options);
  ASSERT_FALSE(r.bound_notes.empty()) << "kp " << r.gains.kp << ", ki " << r.gains.ki << ", kd " << r.gains.kd;
  EXPECT_NE(r.bound_notes.front().find("kp is at the upper bound"), std::string::npos) << r.bound_notes.front();
}

TEST(Tune, InfeasibleNoiseLimitIsDiagnosedAsTheBindingTradeoff) {
  TuneSpec spec = noisy_lab_spec();
  spec.max_input_noise = 0.02;  // a 0.3 s settling needs about 0.2 V on this sensor
  TuneOptions options;
  options.max_evaluations = 400;
  const TuneResult r = tune(lab_plant(), spec, options);
  ASSERT_FALSE(r.satisfied);
  const InfeasibilityDiagnosis d = diagnose_infeasible(lab_plant(), spec, options, r);
  EXPECT_EQ(d.binding, InfeasibilityDiagnosis::Binding::kNoise) << d.message;
  EXPECT_GT(d.needed_input_noise, 0.02);
  EXPECT_NE(d.message.find("above the limit 0.02"), std::string::npos) << d.message;
  // A satisfied result has nothing to diagnose.
  TuneResult met = r;
  met.satisfied = true;
  EXPECT_EQ(diagnose_infeasible(lab_plant(), spec, options, met).binding, InfeasibilityDiagnosis::Binding::kNone);
}

TEST(Tune, TradeoffFrontSweepsTheNoiseLimitAroundTheChosenPoint) {
  TuneOptions options;
  options.max_evaluations = 200;
  const TuneSpec spec = noisy_lab_spec();
  const TuneResult chosen = tune(lab_plant(), spec, options);
  const std::vector<TradeoffPoint> front = tradeoff_front(lab_plant(), spec, options, 3, chosen);
  ASSERT_EQ(front.size(), 3u);  // ¼×, 4× and the chosen one (the middle point is the chosen limit)
  int chosen_count = 0;
  for (std::size_t i = 0; i < front.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(front[i].max_input_noise, front[i - 1].max_input_noise);
    }
    chosen_count += front[i].chosen ? 1 : 0;
    if (front[i].result.satisfied) {
      EXPECT_LE(front[i].result.metrics.input_noise, front[i].max_input_noise * (1.0 + 1e-9));
    }
  }
  EXPECT_EQ(chosen_count, 1);
  EXPECT_TRUE(front[1].chosen);
  EXPECT_DOUBLE_EQ(front[0].max_input_noise, 0.48 / 4.0);
  EXPECT_THROW(tradeoff_front(lab_plant(), spec, options, 1, chosen), InvalidArgument);
}

TEST(TuneJson, UncertaintyTextTakesPercentsSamplesSecondsAndNone) {
  TuneSpec s;
  s.sample_time = 0.002;
  io::apply_uncertainty_spec("K=10%,tau=0.3,delay=2,lag=0.004", s);
  EXPECT_TRUE(s.unmodelled);
  EXPECT_DOUBLE_EQ(s.gain_uncertainty, 0.1);
  EXPECT_DOUBLE_EQ(s.tau_uncertainty, 0.3);
  EXPECT_DOUBLE_EQ(s.extra_delay, 0.004);  // 2 samples of 2 ms
  EXPECT_DOUBLE_EQ(s.actuator_lag, 0.004);
  io::apply_uncertainty_spec("none", s);
  EXPECT_FALSE(s.unmodelled);
  for (const char* bad : {"K=", "K=abc", "mass=1", "K=95%", "delay=1%", "K=-5%", "lag=1%"})
    EXPECT_THROW(io::apply_uncertainty_spec(bad, s), InvalidArgument) << bad;
  // The spec file takes the same text, or an object in seconds, and writes it back.
  const TuneSpec f = io::parse_tune_spec_json(
      R"({"uncertainty": {"K": 0.15, "delay": 0.003}, "noise_stddev": 0.001, "max_input_noise": 0.3})", "spec.json");
  EXPECT_DOUBLE_EQ(f.gain_uncertainty, 0.15);
  EXPECT_DOUBLE_EQ(f.extra_delay, 0.003);
  EXPECT_DOUBLE_EQ(f.noise_stddev, 0.001);
  EXPECT_DOUBLE_EQ(f.max_input_noise, 0.3);
  const nlohmann::json back = io::spec_to_json(f);
  EXPECT_DOUBLE_EQ(back["uncertainty"]["K"].get<double>(), 0.15);
  EXPECT_THROW(io::parse_tune_spec_json(R"({"uncertainty": {"mass": 1}})", "spec.json"), DataError);
  EXPECT_TRUE(io::spec_to_json(io::parse_tune_spec_json(R"({"uncertainty": null})", "s.json"))["uncertainty"].is_null());
}

}  // namespace
}  // namespace motortune

namespace motortune {
namespace {

// A sensor that holds its value for 4 samples: the controller sees each value 4 times, and the
// margins count half the refresh period as delay, so the tuned loop is slower than with a fresh one.
TEST(MeasurementPath, AHeldSensorIsSimulatedAndCostsBandwidth) {
  TuneSpec fresh = noisy_lab_spec();
  TuneSpec held = fresh;
  held.measurement_refresh = 0.004;
  const PidGains g = make_controller(resolve_spec(fresh, lab_plant()), lab_plant(), 25.0, 6.0, 0.9, 0.005);
  const LoopMargins a = spec_margins(lab_plant(), g, resolve_spec(fresh, lab_plant()));
  const LoopMargins b = spec_margins(lab_plant(), g, resolve_spec(held, lab_plant()));
  EXPECT_LT(b.phase_margin, a.phase_margin - 5.0);  // 2 ms more delay at ≈ 80 rad/s: ≈ 9°
  EvaluationPath path;
  path.realizations = 1;
  CandidateEvaluator with_hold(lab_plant(), held, path);
  CandidateEvaluator without(lab_plant(), fresh, path);
  const TuneMetrics mh = with_hold.evaluate(g), mf = without.evaluate(g);
  EXPECT_NE(mh.iae, mf.iae);  // the hold is simulated
  TuneOptions options;
  options.max_evaluations = 400;
  const TuneResult rf = tune(lab_plant(), fresh, options), rh = tune(lab_plant(), held, options);
  ASSERT_TRUE(rh.satisfied) << rh.optimizer_message;
  EXPECT_LT(rh.margins.crossover, rf.margins.crossover);
}

}  // namespace
}  // namespace motortune

// ---- #13: cascade, SimpleFOC, velocity loop, profile tracking -------------------------------------

#include "motortune/cascade.hpp"
#include "motortune/reference.hpp"
#include "support/simplefoc.hpp"

namespace motortune {
namespace {

// The bundled plant model (datasets/lab_plant.model.json: K 4.9, τ 0.085, Coulomb 0.3, 12 V).
PlantModel bundled_plant() { return io::read_model_file(MOTORTUNE_SOURCE_DIR "/datasets/lab_plant.model.json").plant; }

constexpr double kEncoderCounts = 4096.0 / (2.0 * 3.14159265358979323846);  // a 4096-count encoder [counts/rad]

// Step figures (metrics.hpp, stepinfo) of the true angle under `law(r, y)` with a quantized sensor.
template <typename Law>
StepMetrics step_through(const PlantModel& plant, double Ts, double step, double duration, double counts, Law law) {
  SimulationOptions options;
  options.duration = duration;
  options.measurement.counts_per_unit = counts;
  SampledPlant sampled(plant, Ts, options);
  std::vector<double> time, angle;
  const std::size_t n = static_cast<std::size_t>(duration / Ts) + 1;
  sampled.run(n, [&](std::size_t k, double y, double position) {
    time.push_back(static_cast<double>(k) * Ts);
    angle.push_back(position);
    return law(step, y);
  });
  const std::vector<double> reference(time.size(), step);
  return step_metrics(time, reference, angle);
}

// The issue's hidden check: a cascade tuned in SimpleFOC's recurrence (Tustin integral, velocity
// limit 20 rad/s and ramp 1000 V/s: SimpleFOC's defaults), run through SimpleFOC's own code (re-written
// in support/simplefoc.hpp) on the bundled plant with a 4096-count encoder: ≤ 7 % overshoot, settled
// within 0.35 s, |sse| ≤ 0.01 rad.
TEST(Tune, CascadeInSimpleFocRecurrenceMeetsTheSpecThroughSimpleFocsCode) {
  const PlantModel plant = bundled_plant();
  TuneSpec spec;
  spec.structure = TuneSpec::Structure::kCascade;
  spec.cascade_integral = CascadeIntegral::kTustin;
  spec.velocity_limit = 20.0;
  spec.output_ramp = 1000.0;
  spec.sample_time = 0.001;
  spec.max_overshoot = 5.0;
  spec.max_settling_time = 0.3;
  const TuneResult r = tune(plant, spec);
  ASSERT_TRUE(r.satisfied) << r.optimizer_message;
  // The reported PID is the cascade's equivalent.
  const PidGains equivalent = cascade_to_pid(r.cascade);
  EXPECT_DOUBLE_EQ(r.gains.kp, equivalent.kp);
  EXPECT_DOUBLE_EQ(r.gains.setpoint_weight, equivalent.setpoint_weight);
  EXPECT_EQ(r.cascade.integral, CascadeIntegral::kTustin);
  EXPECT_EQ(r.cascade.velocity_limit, 20.0);
  const CascadeGains& c = r.cascade;
  test_support::SimpleFocAngleMode foc{{c.position_p, 0.0, 0.0, 0.0, c.velocity_limit},
                                       {c.velocity_p, c.velocity_i, c.velocity_d, c.output_ramp, c.output_limit},
                                       {c.velocity_filter_tf},
                                       c.velocity_limit,
                                       c.Ts};
  const StepMetrics m = step_through(plant, c.Ts, 1.0, 3.0, kEncoderCounts,
                                     [&](double target, double y) { return foc.move(target, y); });
  EXPECT_LE(m.overshoot_percent, 7.0);
  EXPECT_LE(m.settling_time, 0.35);
  EXPECT_LE(std::fabs(m.steady_state_error), 0.01);
}

// --loop velocity: a velocity PI(D) tuned against a velocity step, run through SimpleFOC's velocity
// mode on the bundled plant with a 4096-count encoder: the figures on ω meet the spec (the
// simulation averages ω over each sample, as the tuner judges it).
TEST(Tune, VelocityLoopMeetsAVelocityStepSpec) {
  const PlantModel plant = bundled_plant();
  TuneSpec spec;
  spec.loop = TuneSpec::Loop::kVelocity;
  spec.step = 10.0;  // [rad/s]
  spec.max_overshoot = 5.0;
  spec.max_settling_time = 0.2;
  spec.counts_per_unit = kEncoderCounts;
  const TuneResult r = tune(plant, spec);
  ASSERT_TRUE(r.satisfied) << r.optimizer_message;
  EXPECT_EQ(r.cascade.velocity_p, r.gains.kp);
  EXPECT_EQ(r.cascade.velocity_i, r.gains.ki);
  test_support::SimpleFocVelocityMode foc{{r.cascade.velocity_p, r.cascade.velocity_i, r.cascade.velocity_d,
                                           r.cascade.output_ramp, r.cascade.output_limit},
                                          {r.cascade.velocity_filter_tf},
                                          r.cascade.Ts};
  SimulationOptions options;
  options.duration = 2.0;
  options.measurement.counts_per_unit = kEncoderCounts;
  SampledPlant sampled(plant, spec.sample_time, options);
  std::vector<double> time, velocity;
  double previous = 0.0;
  sampled.run(2001, [&](std::size_t k, double y, double position) {
    time.push_back(static_cast<double>(k) * spec.sample_time);
    velocity.push_back(k == 0 ? 0.0 : (position - previous) / spec.sample_time);
    previous = position;
    return foc.move(10.0, y);
  });
  const std::vector<double> reference(time.size(), 10.0);
  const StepMetrics m = step_metrics(time, reference, velocity);
  EXPECT_LE(m.overshoot_percent, 5.0 + 1.0);  // + 1 %: the tuner's worst noise realization vs this one
  EXPECT_LE(m.settling_time, 0.2 * 1.05);
  EXPECT_LE(std::fabs(m.steady_state_error), 0.1 * 1.5);
}

// The issue's hidden check on profile tracking: tuned for a 2 rad trapezoid (20 rad/s, 400 rad/s²)
// with --max-tracking-error 0.02, simulated here with its PID and the feedforward convention
// u = PID + kS·sign(v_ref) + kV·v_ref + kA·a_ref (kS = Coulomb, kV = 1/K, kA = τ/K, before the clamp):
// within 0.025 rad while moving, within 0.01 rad from 0.2 s after the move, and the feedforward at
// least halves the largest tracking error.
TEST(Tune, ProfileTrackingWithFeedforwardMeetsTheTrackingLimit) {
  const PlantModel plant = bundled_plant();
  TuneSpec spec;
  spec.reference.kind = MotionProfile::Kind::kTrapezoid;
  spec.reference.distance = 2.0;
  spec.reference.velocity = 20.0;
  spec.reference.acceleration = 400.0;
  spec.max_tracking_error = 0.02;
  const TuneResult r = tune(plant, spec);
  ASSERT_TRUE(r.satisfied) << r.optimizer_message;
  const MotionPlan plan(spec.reference);
  auto largest_errors = [&](bool feedforward, double& moving, double& after) {
    SimulationOptions options;
    options.duration = 1.5;
    SampledPlant sampled(plant, r.gains.Ts, options);  // the model's own sensor (163 counts/rad)
    PidController pid(r.gains);
    moving = after = 0.0;
    sampled.run(1501, [&](std::size_t k, double y, double position) {
      const double t = static_cast<double>(k) * r.gains.Ts;
      const ProfilePoint q = plan.at(t);
      const double sign = q.velocity > 0.0 ? 1.0 : (q.velocity < 0.0 ? -1.0 : 0.0);
      const double ff = plant.coulomb * sign + q.velocity / plant.K + plant.tau / plant.K * q.acceleration;
      const double e = std::fabs(q.position - position);
      if (t <= plan.duration()) moving = std::max(moving, e);
      if (t >= plan.duration() + 0.2) after = std::max(after, e);
      return feedforward ? pid.update(q.position, y, ff) : pid.update(q.position, y);
    });
  };
  double moving = 0.0, after = 0.0, moving_without = 0.0, after_without = 0.0;
  largest_errors(true, moving, after);
  largest_errors(false, moving_without, after_without);
  EXPECT_LE(moving, 0.025);
  EXPECT_LE(after, 0.01);
  EXPECT_LE(moving, 0.5 * moving_without);
  // The result's own comparison (gains.json "tracking") says the same.
  ASSERT_FALSE(r.tracking_error_feedforward.empty());
  double with = 0.0, without = 0.0;
  for (std::size_t k = 0; k < r.tracking_time.size() && r.tracking_time[k] <= plan.duration(); ++k) {
    with = std::max(with, std::fabs(r.tracking_error_feedforward[k]));
    without = std::max(without, std::fabs(r.tracking_error_feedback_only[k]));
  }
  EXPECT_LE(with, 0.5 * without);
  EXPECT_EQ(r.gains.derivative_on, DerivativeOn::kError);
}

TEST(TuneSpec, StructureLoopAndProfileCombinationsAreChecked) {
  TuneSpec s;
  s.loop = TuneSpec::Loop::kVelocity;
  s.structure = TuneSpec::Structure::kCascade;
  EXPECT_THROW(validate_spec(s), InvalidArgument);
  s = TuneSpec{};
  s.max_tracking_error = 0.01;  // without a profile
  EXPECT_THROW(validate_spec(s), InvalidArgument);
  s.reference.kind = MotionProfile::Kind::kTrapezoid;
  s.reference.distance = 1.0;
  s.reference.velocity = 0.0;  // invalid profile
  s.reference.acceleration = 1.0;
  EXPECT_THROW(validate_spec(s), InvalidArgument);
  s.reference.velocity = 1.0;
  EXPECT_NO_THROW(validate_spec(s));
  const TuneSpec resolved = resolve_spec(s, lab_plant());
  EXPECT_EQ(resolved.step, 1.0);                             // the distance
  EXPECT_NEAR(resolved.ff_velocity, 1.0 / 4.9, 1e-15);       // kV = 1/K
  EXPECT_NEAR(resolved.ff_acceleration, 0.085 / 4.9, 1e-15); // kA = τ/K
  EXPECT_EQ(resolved.ff_static, 0.3);                        // kS = Coulomb
  EXPECT_NEAR(resolved.max_steady_state_error, 0.005, 1e-15);  // min(1 % of D, max_tracking_error/2)
  EXPECT_NEAR(resolved.horizon, MotionPlan(s.reference).duration() + 10.0 * (2.0 * 0.085), 1e-12);
}

}  // namespace
}  // namespace motortune
