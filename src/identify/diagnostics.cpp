// Identification stage "diagnostics" (diagnostics.hpp).
#include "diagnostics.hpp"

#include <algorithm>
#include <cmath>

#include "exact_model.hpp"

namespace motortune::identification {
namespace {

// A change of static friction that moves the squared error by less than this × σ² is not seen by
// the log (a 2-σ change of one parameter moves it by 4 σ²); probed in 2 × this many steps.
constexpr double kStaticResolution = 4.0;
constexpr int kStaticProbes = 8;

Warning warning(WarningKind kind, std::vector<std::string> subjects, std::map<std::string, double> parameters,
                std::string message) {
  return Warning{kind, std::move(subjects), std::move(parameters), std::move(message)};
}

std::string list_of(const std::vector<std::string>& items) {
  std::string list;
  for (std::size_t k = 0; k < items.size(); ++k)
    list += (k == 0 ? "" : k + 1 == items.size() ? " and " : ", ") + items[k];
  return list;
}

void bound_warnings(const FinalFit& final, const InputRange& range, double velocity_scale, IdentifyResult& result) {
  const PlantParameters& p = final.fit.p;
  const ShootingProblem& problem = final.problem;
  if (p.K <= problem.gain_lower * 1.001)
    result.warnings.push_back(warning(WarningKind::kParameterAtBound, {"K"}, {{"value", p.K}, {"bound", problem.gain_lower}},
                                      "K is at its lower bound (" + format_number(problem.gain_lower) +
                                          ", a millionth of the initial guess): the output hardly follows the input; "
                                          "check the column choice and the log"));
  if (p.tau <= problem.tau_lower * 1.001)
    result.warnings.push_back(warning(WarningKind::kParameterAtBound, {"tau"}, {{"value", p.tau}, {"bound", problem.tau_lower}},
                                      "tau is at its lower bound (" + format_number(problem.tau_lower) +
                                          " s): the time constant is not resolved at this sampling rate"));
  const FrictionModel friction = problem.friction;
  if (friction == FrictionModel::kNone) return;
  const double u_scale = range.scale();
  const bool asym = friction == FrictionModel::kAsymmetric;
  const double first = asym ? p.coulomb_positive : p.coulomb;
  const double second = asym ? p.coulomb_negative : p.static_excess;
  if (first <= 1e-6 * u_scale) {
    const std::string name = asym ? "coulomb_positive" : "coulomb";
    result.warnings.push_back(warning(WarningKind::kParameterAtBound, {name}, {{"value", first}, {"bound", 0.0}},
                                      name + " is at its bound 0: no such friction is visible in this log"));
  }
  if (friction != FrictionModel::kCoulomb && second <= 1e-6 * u_scale) {
    if (asym)
      result.warnings.push_back(warning(WarningKind::kParameterAtBound, {"coulomb_negative"},
                                        {{"value", second}, {"bound", 0.0}},
                                        "coulomb_negative is at its bound 0: no such friction is visible in this log"));
    else
      result.warnings.push_back(warning(WarningKind::kParameterAtBound, {"static"},
                                        {{"value", p.coulomb + second}, {"bound", p.coulomb}},
                                        "static is at its bound (static = coulomb): no stiction is visible in this log"));
  }
  const double moving = 0.05 * velocity_scale;
  bool positive = false, negative = false;
  for (const Series& s : problem.data->series)
    for (double v : s.omega) positive = positive || v > moving, negative = negative || v < -moving;
  if (!(positive && negative))
    result.warnings.push_back(warning(WarningKind::kNoReversal, {asym ? "coulomb_positive" : "coulomb", "offset"}, {},
                                      "too little excitation for the friction terms: the motor never reverses, so "
                                      "Coulomb friction and offset act alike; record motion in both directions"));
}

// Static friction above every drive |u − offset| the motor moved under: it could not have broken away
// (or kept moving, for Coulomb friction) there; the value is implausible.
void static_above_drive(const FinalFit& final, double velocity_scale, IdentifyResult& result) {
  const PlantModel& plant = result.plant;
  if (final.problem.friction == FrictionModel::kNone || !(plant.static_friction > 0.0)) return;
  const double moving = 0.05 * velocity_scale;
  double drive = 0.0;
  bool moved = false;
  for (const Series& s : final.problem.data->series)
    for (std::size_t k = 0; k < s.omega.size(); ++k)
      if (std::fabs(s.omega[k]) > moving) {
        moved = true;
        drive = std::max(drive, std::fabs(s.input(k, final.problem.delay) - plant.offset));
      }
  if (!moved || !(plant.static_friction > drive)) return;
  const std::string name = final.problem.friction == FrictionModel::kStiction ? "static" : "coulomb";
  result.warnings.push_back(warning(
      WarningKind::kStaticAboveDrive, {name}, {{"static", plant.static_friction}, {"drive", drive}},
      name + " friction (" + format_number(plant.static_friction) + ") is above the largest drive the motor moved "
          "under (" + format_number(drive) + "): the motor could not have broken away; the friction model does not "
          "fit this log (try --friction coulomb or none, or check the input scale)"));
}

}  // namespace

void covariance_warnings(const Uncertainty& u, IdentifyResult& result) {
  if (!u.available) {
    result.warnings.push_back(warning(
        WarningKind::kCovarianceUnavailable, {}, {},
        "the covariance could not be computed (the Jacobian is rank deficient): some parameters are "
        "not identifiable from this log; excite the motor with steps of both polarities and several amplitudes"));
  } else if (!u.unresolved.empty()) {
    std::vector<std::string> names;
    for (std::size_t i : u.unresolved) names.push_back(result.names[i]);
    result.warnings.push_back(warning(
        WarningKind::kUnresolvedParameters, names, {},
        list_of(names) + " cannot be told apart in this log (the Jacobian is rank deficient along a combination of "
                         "them): their values are one of many that fit equally well, their stddev and correlations "
                         "are null; excite the motor with steps of both polarities and several amplitudes"));
  }
}

void fit_warnings(const FinalFit& final, const std::vector<HalfDisagreement>& halves, const InputRange& range,
                  const DelayRange& delays, double velocity_scale, IdentifyResult& result) {
  if (!halves.empty()) {
    std::string list;
    std::vector<std::string> subjects;
    std::map<std::string, double> figures;
    for (const HalfDisagreement& d : halves) {
      const std::string& name = result.names[d.index];
      list += (list.empty() ? "" : ", ") + name + " " + format_number(d.first) + " vs " + format_number(d.second);
      subjects.push_back(name);
      figures[name + "_first"] = d.first;
      figures[name + "_second"] = d.second;
    }
    result.warnings.push_back(warning(
        WarningKind::kHalvesDisagree, subjects, figures,
        "the two halves of the log disagree (" + list +
            "; first vs second half): the model does not explain the whole log (an unlogged load or "
            "disturbance, a plant that changes, or friction the model lacks); the fitted values are "
            "unreliable (the stddev of K and tau is widened to reach both halves' values, the others "
            "cover noise only); fit a window where the model holds"));
  }
  const double tau = final.fit.p.tau, horizon = final.problem.data->horizon;
  if (tau > horizon)
    result.warnings.push_back(warning(WarningKind::kTauBeyondHorizon, {"K", "tau"}, {{"tau", tau}, {"horizon", horizon}},
                                      "tau (" + format_number(tau) + " s) is longer than the shooting horizon (" +
                                          format_number(horizon) +
                                          " s): within a segment only K/tau is seen, so K and tau are not resolved "
                                          "separately; check the log (or give a longer --horizon)"));
  const std::size_t np = result.names.size();
  for (std::size_t i = 0; i < np; ++i)
    for (std::size_t j = i + 1; j < np; ++j) {
      // (What the log separates, σ²(JᵀJ)⁻¹'s, not the colour of its noise.)
      const double c = result.correlation_linearized.size() == np ? result.correlation_linearized[i][j]
                                                                   : result.correlation[i][j];
      if (std::isfinite(c) && std::fabs(c) > kCorrelationWarning)
        result.warnings.push_back(warning(WarningKind::kHighCorrelation, {result.names[i], result.names[j]},
                                          {{"correlation", c}, {"limit", kCorrelationWarning}},
                                          "|correlation(" + result.names[i] + ", " + result.names[j] + ")| = " +
                                              format_number(std::fabs(c)) + " > " + format_number(kCorrelationWarning) +
                                              ": this log hardly separates them; their individual values are unreliable"));
    }
  bound_warnings(final, range, velocity_scale, result);
  const int delay = result.delay_samples;  // (whole steps of the median row interval; set before)
  if (delays.max > delays.min && delay >= delays.max)
    result.warnings.push_back(warning(
        WarningKind::kDelayAtBound, {"delay"}, {{"delay_samples", delay}, {"bound", delays.max}},
        "the delay (" + std::to_string(delay) + " row intervals) is at the end of the search range (--max-delay " +
            std::to_string(delays.max) + "): the true delay may be longer, and K and tau absorb the rest; "
            "raise --max-delay"));
  static_above_drive(final, velocity_scale, result);
  if (final.failed)
    result.warnings.push_back(warning(
        WarningKind::kFinalFitFailed, {}, {},
        "the final fit (exact model, all segments) failed (" + final.failure +
            "): the values are the coarse fit's (smooth model at 3 epsilon), not a converged result; check the "
            "log for non-physical stretches, or fit a window"));
  else if (result.status != IdentifyStatus::kConverged)
    result.warnings.push_back(warning(WarningKind::kNoConvergence, {}, {}, "the optimizer did not converge: " + final.fit.message));
}

void check_static_friction(IdentifyResult& result, const PlantModel& plant, const FitData& data, double delay,
                           const std::vector<double>& omega0, OutputKind kind, double sigma2) {
  std::size_t index = result.names.size();
  for (std::size_t i = 0; i < result.names.size(); ++i)
    if (result.names[i] == "static") index = i;
  const double excess = plant.static_friction - plant.coulomb;
  // (Also at excess 0: a Coulomb fit in the stiction model's terms, model_choice.hpp.)
  if (index == result.names.size() || !(excess >= 0.0) || !(plant.coulomb > 0.0) || result.fit.samples == 0 ||
      !(sigma2 > 0.0))
    return;
  const double n = static_cast<double>(result.fit.samples);
  const double sse = result.fit.rmse * result.fit.rmse * n;
  auto seen = [&](double vs) {
    PlantModel probe = plant;
    probe.static_friction = vs;
    const double r = exact_figures(probe, data, delay, omega0, kind, nullptr).rmse;
    return std::fabs(r * r * n - sse) > kStaticResolution * sigma2;
  };
  // Probes at Vc + span·k/(2 kStaticProbes), k = 0 … 2 kStaticProbes, span = the larger of twice the
  // fitted excess and Vc itself (a fit just above Vc would otherwise probe a sliver); the run starts at
  // the probe nearest the fit.
  // (At excess 0 — a Coulomb fit in stiction terms — up to 3 Vc: nothing above Vc was fitted there, and
  // a range that reaches the last probe is open-ended.)
  const double span = std::max(2.0 * excess, excess > 0.0 ? plant.coulomb : 2.0 * plant.coulomb);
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
  result.warnings.push_back(warning(
      WarningKind::kStaticUndetermined, {"static"}, {{"from", from}, {"to", to}},
      "static (" + format_number(plant.static_friction) + ") is determined by this log only to within " +
          format_number(from) + (low == 0 ? " (= coulomb)" : "") + " to " + format_number(to) +
          (high == 2 * kStaticProbes ? " or more" : "") +
          ": the exact model fits it as well anywhere there (the drive jumps past the break-away level "
          "instead of crossing it slowly); its stddev is widened to a quarter of that range; record a slow "
          "ramp of the input from rest in both directions"));
}

}  // namespace motortune::identification
