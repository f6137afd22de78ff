// motortune — plant identification (identify.hpp), as its stages:
//
//   1. fit data        prepare, check the input, provisional segments          fit_data.hpp
//   2. initial guess   least squares on filtered differences, span and delay    initial_guess.hpp
//   3. problem         final segments, ε, sub-step, bounds, state prior         delay_search.hpp
//                      (once more on the fitted τ's horizon where it is far off: refit_on_fitted_horizon)
//   4. delay search    coarse smooth fit at 3ε, hill climb, Occam               delay_search.hpp
//   5. final fit       exact integrator (smooth for stiction), all segments     final_fit.hpp
//   6. covariance      linearized and empirical (time-block sandwich), the      covariance.hpp
//                      larger per parameter                                     empirical_covariance.hpp
//   7. consistency     split-half refits                                        consistency.hpp
//   8. diagnostics     typed warnings, exact-model figures, static probe        diagnostics.hpp
//   9. model choice    stiction never worse than Coulomb; auto: none, Coulomb,  model_choice.hpp
//                      stiction compared by BIC or validation
//
// Ceres appears only behind shooting_fit.hpp (shooting_fit.cpp, generated/). The method and its
// constants: docs/identify.md.
#include "motortune/identify.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "diagnostics.hpp"
#include "empirical_covariance.hpp"
#include "exact_model.hpp"
#include "initial_guess.hpp"
#include "model_choice.hpp"
#include "sampling.hpp"
#include "validation.hpp"
#include "motortune/whiteness.hpp"
#include "motortune/error.hpp"

namespace motortune {
namespace identification {
namespace {

IdentifyOptions normalized(const IdentifyOptions& options_in) {
  validate_options(options_in);
  IdentifyOptions options = options_in;
  if (options.friction == FrictionModel::kAsymmetric) options.fit_offset = false;
  return options;
}

void check_plant(const PlantModel& plant) {
  const std::string problem = plant_model_problem(plant);
  if (!problem.empty()) throw InvalidArgument("plant model: " + problem);
}

// The problem of a known plant (validation, Cramér–Rao): velocity estimate, segments, regularization
// from the plant; `exact`: the states are fitted with the exact integrator (see exact_fit).
ShootingProblem known_plant_problem(FitData& data, const PlantModel& plant, const IdentifyOptions& options,
                                    bool exact) {
  const double Ts = data.sample_time;
  const auto m = static_cast<std::size_t>(std::clamp(std::round(0.25 * plant.tau / Ts), 1.0, 50.0));
  InitialGuess known;
  known.derivatives = differences(data, options.output_kind, m);
  for (std::size_t i = 0; i < data.series.size(); ++i) data.series[i].omega = known.derivatives.omega[i];
  set_segments(data, std::max(fit_horizon(options, plant.tau, Ts), 3.0 * Ts), plant.tau);
  known.p.tau = plant.tau;
  known.delay = plant.delay;  // (seconds: a fractional delay is applied as such)
  IdentifyOptions position_free = options;
  position_free.output_kind = OutputKind::kVelocity;  // (no state prior: the plant is not fitted)
  ShootingProblem problem = shooting_problem(data, position_free, known);
  problem.kind = options.output_kind;
  problem.gain_lower = 0.0;
  problem.exact = exact;
  return problem;
}

}  // namespace
}  // namespace identification

namespace identification {
namespace {

// A fit's starting point taken from another model's solution (model choice), instead of the guess's.
struct Start {
  PlantParameters p;
  int delay_index = 0;  // [steps of delay_step]
};

// Stages 1–5 of one friction model: the data, the problem, the delay and the final fit, with its
// exact-model figures (what the model choice compares before the rest is computed for the winner).
struct ModelFit {
  IdentifyOptions options;
  std::unique_ptr<FitData> data;  // (the problems point into it: held by pointer, stable when moved)
  InputRange range;
  DelayRange delays;              // the searched range, as the warnings name it
  double velocity_scale = 0.0;
  CoarseFit coarse;
  FinalFit final;
  FitFigures figures;             // exact model, final fit
};

// Stages 3–5 are repeated once on the fitted τ's horizon where it differs from the guess's by more
// than this factor (issue 12: the default horizon came from the guess's τ, and the tool then warned
// τ > horizon itself). Within it the horizon is left alone: always re-segmenting on the fitted τ moved
// the bundled pid_p0_2.csv from τ −0.1 % to −2.8 % (a horizon of 0.43 against 0.387 s; docs/identify.md).
constexpr double kHorizonRefit = 1.5;
constexpr std::size_t kRefitSegments = 2 * kMinGroups;  // the refit's horizon leaves at least this many

// The default horizon from the fitted τ: where it differs from the segments' by more than
// kHorizonRefit, stages 3–5 once more on it (at most the horizon that leaves kRefitSegments segments),
// started from the fit at its delay. The refit is kept only where its τ asks for that horizon again
// (within kHorizonRefit) and its exact-model residual on the new segments is not above the first
// fit's there (its parameters, the states refitted): a longer horizon can pull the fit into a worse
// minimum. Else the segments are restored and the first fit stands, with its warnings.
void refit_on_fitted_horizon(FitData& data, const IdentifyOptions& options, const InitialGuess& guess,
                             CoarseFit& coarse, FinalFit& final) {
  const double Ts = data.sample_time;
  const double first = data.horizon;
  // (At most the horizon that leaves kRefitSegments segments: fewer and the empirical σ and the
  // halves check lose their blocks — the bundled disturbance_pid.csv, 6 s with an unlogged load step,
  // refitted on 6 segments of 1 s lost its true halves_disagree and came out K 8.87 ± 0.7, truth 4.9.)
  double duration = 0.0;
  for (const Series& s : data.series) duration += s.t.back() - s.t.front();
  const double fitted = std::min(std::max(fit_horizon(options, final.fit.p.tau, Ts), 3.0 * Ts),
                                 std::max(first, duration / static_cast<double>(kRefitSegments)));
  if (options.horizon > 0.0 || final.failed || !(final.fit.p.tau > 0.0) ||
      (fitted <= kHorizonRefit * first && fitted * kHorizonRefit >= first))
    return;
  InitialGuess from_fit = guess;
  from_fit.p = final.fit.p;
  from_fit.delay = coarse.delay;
  from_fit.delay_index = coarse.delay_index;
  set_segments(data, fitted, from_fit.p.tau);
  const ShootingProblem problem = shooting_problem(data, options, from_fit);
  ShootingProblem states = problem;  // the first fit's parameters on the new segments
  states.delay = coarse.delay;
  states.exact = exact_fit(options.friction);
  const std::vector<double> omega0 = fit_states(states, final.fit.p);
  const double before =
      exact_figures(exact_plant(final.fit.p, options.friction), data, coarse.delay, omega0, options.output_kind,
                    nullptr).rmse;
  const DelayRange kept{coarse.delay_index, coarse.delay_index};  // (the delay was searched)
  CoarseFit coarse_refit = search_delay(problem, from_fit, kept, options.max_iterations);
  coarse_refit.delay = coarse.delay;  // (a fractional delay as found)
  FinalFit refit = final_fit(problem, coarse_refit, options.max_iterations);
  const double after = exact_figures(exact_plant(refit.fit.p, options.friction), data, coarse_refit.delay,
                                     refit.fit.omega0, options.output_kind, nullptr).rmse;
  // A fixed point: the refit's own τ asks for about the horizon it was fitted on. Where τ runs on with
  // the horizon (both bundled disturbance logs: an unlogged load step; τ 0.86 -> 0.44 s at 0.5 s,
  // asking for 2.2 s) the model does not explain the log, and the first fit stands with its warnings.
  const double asked = std::max(fit_horizon(options, refit.fit.p.tau, Ts), 3.0 * Ts);
  const bool fixed_point = asked <= kHorizonRefit * fitted && asked * kHorizonRefit >= fitted;
  if (refit.failed || !fixed_point || !(after <= before)) {
    set_segments(data, first, guess.p.tau);
    return;
  }
  refit.iterations += final.iterations;
  coarse = std::move(coarse_refit);
  final = std::move(refit);
}

// `fixed_delay` ≥ 0: no delay search, that delay (steps of the median row interval; the model choice
// keeps the simpler model's delay).
ModelFit fit_model(const std::vector<Experiment>& experiments, const IdentifyOptions& options, const Start* start,
                   int fixed_delay = -1) {
  ModelFit m;
  m.options = options;
  // 1. Fit data: checked and windowed experiments, the input's range, provisional segments.
  m.data = std::make_unique<FitData>(prepare(experiments, options));
  FitData& data = *m.data;
  m.range = input_range(data);
  check_input_varies(data, m.range, options);
  // (Before the guess τ is unknown: a fifth of the provisional horizon, as the final horizon is 5 τ.)
  const double provisional = guess_horizon(options, data.sample_time);
  set_segments(data, provisional, 0.2 * provisional);

  // 2. Initial guess (or the given start); its velocity estimate is the data's from here on.
  m.delays = delay_range(options);
  IdentifyOptions searched = options;
  if (fixed_delay >= 0) searched.delay_samples = std::clamp(fixed_delay, m.delays.min, m.delays.max);
  const DelayRange delays = delay_range(searched);
  InitialGuess guess = initial_guess(data, searched, delays);
  if (start) {
    guess.p = start->p;
    guess.delay_index = std::clamp(start->delay_index, delays.min, delays.max);
    guess.delay = guess.delay_index * delay_step(data);
    guess.cost = shooting_cost(data, guess.derivatives, guess.delay, guess.p, options.friction, options.output_kind);
  }
  for (std::size_t i = 0; i < data.series.size(); ++i) data.series[i].omega = guess.derivatives.omega[i];
  m.velocity_scale = guess.derivatives.velocity_scale;

  // 3. The problem on the final segments, 4. the delay on the coarse fit, 5. the final fit.
  set_segments(data, std::max(fit_horizon(options, guess.p.tau, data.sample_time), 3.0 * data.sample_time),
               guess.p.tau);
  const ShootingProblem problem = shooting_problem(data, options, guess);
  m.coarse = search_delay(problem, guess, delays, options.max_iterations);
  m.final = final_fit(problem, m.coarse, options.max_iterations);
  refit_on_fitted_horizon(data, options, guess, m.coarse, m.final);
  const PlantModel plant = exact_plant(m.final.fit.p, options.friction);
  m.figures = exact_figures(plant, data, m.coarse.delay, m.final.fit.omega0, options.output_kind, nullptr);
  return m;
}

// Stages 6–8 on a fitted model: the result with its covariance, consistency check and diagnostics.
// `as_stiction`: a Coulomb fit reported in the stiction model's terms (static = coulomb), its static
// friction probed as a stiction fit's is (model choice).
IdentifyResult finish_model(const ModelFit& m, bool as_stiction = false) {
  const IdentifyOptions& options = m.options;
  const FitData& data = *m.data;
  const CoarseFit& coarse = m.coarse;
  const FinalFit& final = m.final;
  const Fit& best = final.fit;

  IdentifyResult result;
  result.friction = options.friction;
  result.output_kind = options.output_kind;
  result.sample_time = data.sample_time;
  result.epsilon = final.problem.reg.epsilon;
  result.iterations = final.iterations;
  result.termination = final.failed ? "final fit failed: " + final.failure : best.message;
  result.status = fit_status(final);
  result.delay_samples = coarse.delay_index;
  result.delay_step = delay_step(data);
  result.plant = exact_plant(best.p, options.friction);
  result.plant.delay = coarse.delay;
  result.plant.u_max = options.u_max;
  result.window_start = options.window_start;
  result.window_end = options.window_end;
  if (std::isfinite(options.u_max)) result.given.push_back("u_max");
  if (options.delay_samples >= 0) result.given.push_back("delay");
  if (!options.fit_offset && options.friction != FrictionModel::kAsymmetric) result.given.push_back("offset");
  if (options.friction == FrictionModel::kAsymmetric) {
    result.coulomb_positive = best.p.coulomb_positive;
    result.coulomb_negative = best.p.coulomb_negative;
  }

  // 6. Covariance of the reported parameters, marginal over the segment states.
  const std::vector<ReportedParameter> names = reported_parameters(options.friction, options.fit_offset);
  for (const ReportedParameter& r : names) {
    result.names.push_back(r.name);
    result.values.push_back(reported_value(best.p, r));
  }
  const Uncertainty u = uncertainty(final.problem, best, names);
  result.residual_stddev = std::sqrt(u.sigma2);
  result.stddev = u.stddev;
  result.stddev_source = u.source;
  result.stddev_linearized = u.stddev_linearized;
  result.stddev_empirical = u.stddev_empirical;
  result.stddev_groups = u.groups;
  result.correlation = u.correlation;
  result.correlation_linearized = u.correlation_linearized;
  covariance_warnings(u, result);

  // 7. Split-half consistency (widens the stddev of K and τ where the halves disagree: an empirical σ).
  const std::vector<HalfDisagreement> halves = check_halves(final.problem, best, names, result.values, u, m.range,
                                                            m.velocity_scale, options.max_iterations, result.stddev);
  for (std::size_t i = 0; i < names.size(); ++i)
    if (result.stddev[i] > u.stddev[i]) result.stddev_source[i] = StddevSource::kEmpirical;

  // 8. Diagnostics and the exact-model figures.
  fit_warnings(final, halves, m.range, m.delays, m.velocity_scale, result);
  result.sampling = sampling_summary(data);
  sampling_warnings(data, result);
  result.fit = exact_figures(result.plant, data, coarse.delay, best.omega0, options.output_kind, &result.traces);
  if (as_stiction && options.friction == FrictionModel::kCoulomb) result = coulomb_as_stiction(result);
  if (result.friction == FrictionModel::kStiction)
    check_static_friction(result, result.plant, data, coarse.delay, best.omega0, options.output_kind, u.sigma2);
  return result;
}

IdentifyResult identify_model(const std::vector<Experiment>& experiments, const IdentifyOptions& options,
                              const Start* start, bool as_stiction = false) {
  return finish_model(fit_model(experiments, options, start), as_stiction);
}

// 9. Model choice: stiction never fits worse than the Coulomb model it contains (model_choice.hpp).
IdentifyResult not_worse_than_coulomb(const std::vector<Experiment>& experiments, const IdentifyOptions& options,
                                      IdentifyResult stiction) {
  IdentifyOptions coulomb_options = options;
  coulomb_options.friction = FrictionModel::kCoulomb;
  IdentifyResult coulomb = identify_model(experiments, coulomb_options, nullptr, true);
  if (!fits_worse(stiction, coulomb)) return stiction;
  const Start start{parameters_of(coulomb.plant, FrictionModel::kStiction), coulomb.delay_samples};  // (Vs = Vc)
  IdentifyResult refit = identify_model(experiments, options, &start);
  if (!fits_worse(refit, coulomb)) return refit;
  IdentifyResult& r = coulomb;
  r.warnings.push_back(Warning{
      WarningKind::kSubsetFitsBetter, {"static"}, {{"rmse_stiction", std::min(stiction.fit.rmse, refit.fit.rmse)},
                                                   {"rmse_coulomb", coulomb.fit.rmse}},
      "the stiction model fitted worse than the Coulomb model it contains (rmse " +
          format_number(std::min(stiction.fit.rmse, refit.fit.rmse)) + " vs " + format_number(coulomb.fit.rmse) +
          ", also when started from the Coulomb solution): the Coulomb fit is reported (static = coulomb); this "
          "log shows no static friction beyond Coulomb that the fit can use"});
  return std::move(r);
}

IdentifyOptions with_friction(const IdentifyOptions& options, FrictionModel friction) {
  IdentifyOptions o = options;
  o.friction = friction;
  return o;
}

// A fitted model's plant (with its delay and u_max), as finish_model reports it.
PlantModel plant_of(const ModelFit& m) {
  PlantModel plant = exact_plant(m.final.fit.p, m.options.friction);
  plant.delay = m.coarse.delay;
  plant.u_max = m.options.u_max;
  return plant;
}

// A model's fit on a held-out log (the fit figures at the model's own horizon).
ValidationFigures validated(const PlantModel& plant, double horizon, const std::vector<Experiment>& held_out,
                            const IdentifyOptions& options, const ValidationOptions& validation) {
  IdentifyOptions o = options;
  o.horizon = horizon;
  return validate_model(plant, held_out, o, validation);
}

// 9. Model choice for --friction auto (model_choice.hpp): none, Coulomb (from none's solution where its
// own fit is worse), stiction from Coulomb's solution at its delay; compared on their final fits by
// BIC, or by the prediction on `held_out` when given; only the chosen one gets stages 6–8.
IdentifyResult auto_friction(const std::vector<Experiment>& experiments, const IdentifyOptions& options,
                             const std::vector<Experiment>* held_out, const ValidationOptions& validation,
                             ValidationFigures* figures) {
  std::vector<ModelFit> fits;
  fits.push_back(fit_model(experiments, with_friction(options, FrictionModel::kNone), nullptr));
  ModelFit coulomb = fit_model(experiments, with_friction(options, FrictionModel::kCoulomb), nullptr);
  if (fits_worse(coulomb.figures.rmse, fits[0].figures.rmse)) {
    const Start start{parameters_of(plant_of(fits[0]), FrictionModel::kCoulomb), fits[0].coarse.delay_index};  // (Vc = 0)
    ModelFit refit = fit_model(experiments, with_friction(options, FrictionModel::kCoulomb), &start);
    if (!fits_worse(refit.figures.rmse, coulomb.figures.rmse)) coulomb = std::move(refit);
  }
  fits.push_back(std::move(coulomb));
  const Start from_coulomb{parameters_of(plant_of(fits[1]), FrictionModel::kStiction), fits[1].coarse.delay_index};  // (Vs = Vc)
  fits.push_back(fit_model(experiments, with_friction(options, FrictionModel::kStiction), &from_coulomb,
                           fits[1].coarse.delay_index));
  // Which fit's figures count for each: a superset that fits worse takes its subset's (never worse).
  std::vector<std::size_t> stand = {0, 1, 2};
  if (fits_worse(fits[1].figures.rmse, fits[0].figures.rmse)) stand[1] = 0;
  if (fits_worse(fits[2].figures.rmse, fits[stand[1]].figures.rmse)) stand[2] = stand[1];
  ModelChoice choice;
  std::vector<ValidationFigures> checks;
  for (std::size_t i = 0; i < fits.size(); ++i) {
    const ModelFit& f = fits[stand[i]];
    const int parameters = static_cast<int>(reported_parameters(fits[i].options.friction, options.fit_offset).size());
    choice.candidates.push_back(candidate_of(fits[i].options.friction, parameters, f.figures, plant_of(f), stand[i] != i));
    if (held_out) {
      checks.push_back(validated(plant_of(f), f.data->horizon, *held_out, options, validation));
      choice.candidates.back().prediction_rmse = checks.back().prediction_rmse;
    }
  }
  // The chosen one, finished; one with friction above every drive it moved under is implausible, and
  // the next is taken while another remains.
  std::vector<bool> implausible(fits.size(), false);
  for (;;) {
    const std::size_t chosen = choose_model(choice, implausible);
    IdentifyResult result = finish_model(fits[stand[chosen]]);
    bool others = false;
    for (std::size_t i = 0; i < fits.size(); ++i) others = others || (i != chosen && !implausible[i]);
    if (result.has_warning(WarningKind::kStaticAboveDrive) && others) {
      implausible[chosen] = true;
      continue;
    }
    if (figures && held_out) *figures = checks[chosen];
    result.model_choice = std::move(choice);
    return result;
  }
}

IdentifyResult identify_checked(const std::vector<Experiment>& experiments, const IdentifyOptions& options_in,
                                const std::vector<Experiment>* held_out, const ValidationOptions& validation,
                                ValidationFigures* figures) {
  const QuietSolverLog quiet;
  const IdentifyOptions options = normalized(options_in);
  if (experiments.empty()) throw InvalidArgument("identify needs at least one experiment");
  if (options.friction == FrictionModel::kAuto)
    return auto_friction(experiments, options, held_out, validation, figures);
  IdentifyResult result = identify_model(experiments, options, nullptr);
  if (options.friction == FrictionModel::kStiction)
    result = not_worse_than_coulomb(experiments, options, std::move(result));
  if (held_out && figures) *figures = validated(result.plant, result.fit.horizon, *held_out, options, validation);
  return result;
}

}  // namespace
}  // namespace identification

IdentifyResult identify(const std::vector<Experiment>& experiments, const IdentifyOptions& options) {
  return identification::identify_checked(experiments, options, nullptr, {}, nullptr);
}

IdentifyResult identify(const std::vector<Experiment>& experiments, const IdentifyOptions& options,
                        const std::vector<Experiment>& held_out, const ValidationOptions& validation,
                        ValidationFigures& figures) {
  if (held_out.empty()) throw InvalidArgument("validation needs at least one experiment");
  return identification::identify_checked(experiments, options, &held_out, validation, &figures);
}

FitFigures evaluate_fit(const PlantModel& plant, const std::vector<Experiment>& experiments,
                        const IdentifyOptions& options_in, std::vector<FitTrace>* traces) {
  using namespace identification;
  const QuietSolverLog quiet;
  validate_options(options_in);
  check_plant(plant);
  if (experiments.empty()) throw InvalidArgument("validation needs at least one experiment");
  IdentifyOptions options = options_in;
  options.friction = FrictionModel::kStiction;  // the general layout: Vc, Vs − Vc
  options.fit_offset = true;
  FitData data = prepare(experiments, options);
  // (Without stiction the states that fit the exact model best; the smooth model's would carry its
  // creep at rest into the figures.)
  const ShootingProblem problem = known_plant_problem(data, plant, options, !(plant.static_friction > plant.coulomb));
  const std::vector<double> omega0 = fit_states(problem, parameters_of(plant, options.friction));
  return exact_figures(plant, data, problem.delay, omega0, options.output_kind, traces);
}

ValidationFigures validate_model(const PlantModel& plant, const std::vector<Experiment>& experiments,
                                 const IdentifyOptions& options_in, const ValidationOptions& validation,
                                 std::vector<FitTrace>* traces) {
  using namespace identification;
  const QuietSolverLog quiet;
  validate_options(options_in);
  check_plant(plant);
  if (!std::isfinite(validation.horizon) || validation.horizon < 0.0)
    throw InvalidArgument("validation horizon must be finite and >= 0");
  if (validation.lags < 1) throw InvalidArgument("validation lags must be >= 1");
  if (experiments.empty()) throw InvalidArgument("validation needs at least one experiment");
  IdentifyOptions options = options_in;
  options.friction = FrictionModel::kStiction;  // the general layout: Vc, Vs − Vc
  options.fit_offset = true;
  FitData data = prepare(experiments, options);
  ValidationFigures v;
  // The fit figures and their residuals' whiteness: states fitted per shooting segment (evaluate_fit).
  const ShootingProblem problem = known_plant_problem(data, plant, options, !(plant.static_friction > plant.coulomb));
  const std::vector<double> omega0 = fit_states(problem, parameters_of(plant, options.friction));
  v.fit = exact_figures(plant, data, problem.delay, omega0, options.output_kind, nullptr);
  const WhitenessTest w =
      whiteness_test(segment_residuals(plant, data, problem.delay, omega0, options.output_kind), validation.lags);
  v.lags = w.lags;
  v.outside_fraction = w.outside_fraction;
  v.ljung_box_q = w.ljung_box_q;
  v.p_value = w.p_value;
  v.white = w.white;
  v.verdict = w.white ? "residuals white" : "residuals coloured: the model misses dynamics";
  // The prediction: segments of window + horizon (a whole stretch at horizon 0), nothing refitted.
  v.horizon = validation.horizon;
  v.state_window = state_window(plant.tau, data.sample_time);
  const double length = validation.horizon > 0.0 ? v.state_window + validation.horizon
                                                 : std::numeric_limits<double>::infinity();
  set_segments(data, length, plant.tau);
  const Prediction p = predict_segments(plant, data, v.state_window, options.output_kind, traces);
  v.prediction_rmse = p.rmse;
  v.prediction_nrmse_percent = p.nrmse_percent;
  v.prediction_samples = p.samples;
  v.prediction_segments = p.segments;
  return v;
}

std::vector<double> cramer_rao_stddev(const PlantModel& plant, const std::vector<Experiment>& experiments,
                                      const IdentifyOptions& options_in, double noise_stddev) {
  using namespace identification;
  const QuietSolverLog quiet;
  validate_options(options_in);
  check_plant(plant);
  if (experiments.empty()) throw InvalidArgument("the bound needs at least one experiment");
  if (options_in.friction == FrictionModel::kAuto)
    throw InvalidArgument("the bound needs an explicit friction model (not auto)");
  const IdentifyOptions options = normalized(options_in);
  FitData data = prepare(experiments, options);
  const ShootingProblem problem = known_plant_problem(data, plant, options, exact_fit(options.friction));
  const PlantParameters p = parameters_of(plant, options.friction);
  const std::vector<double> omega0 = fit_states(problem, p);
  const auto names = reported_parameters(options.friction, options.fit_offset);
  std::vector<double> stddev;
  std::vector<std::vector<double>> correlation;
  if (!parameter_covariance(problem, p, omega0, names, noise_stddev * noise_stddev, stddev, correlation))
    stddev.assign(names.size(), std::numeric_limits<double>::quiet_NaN());
  return stddev;
}

}  // namespace motortune
