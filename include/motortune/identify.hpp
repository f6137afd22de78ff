// motortune — identification of the DC-motor plant (plant.hpp) from logged runs.
//
// Model and contract. Given experiments (time t_k [s], input u_k [in] held over [t_k, t_{k+1}),
// output y_k: position θ [out] or velocity ω [out/s]), identify() finds K, τ, the friction terms of
// the chosen FrictionModel, the offset and an input delay d [s] minimizing the multiple-
// shooting output error ½ Σ_segments Σ_k ρ((ŷ_k − y_k)²), ŷ simulated under u(t − d) from each
// segment's own fitted initial state, ρ the identity or Huber's loss. Friction models:
//   none        f = 0                         K, τ, offset
//   coulomb     f = Vc sign ω                 K, τ, Vc, offset            (IdentifyOptions' default)
//   stiction    Karnopp Vc + static Vs ≥ Vc   K, τ, Vc, Vs, offset
//   asymmetric  f = Vc+ (ω > 0), −Vc− (ω < 0) K, τ, Vc+, Vc− (offset folded in: Vc± = Vc ± offset)
//   auto        none, coulomb and stiction fitted, the one the log supports reported (the CLI's default)
// Time stamps may be non-uniform (the real intervals, the input held row to row; segments split only
// at intervals longer than max(2 τ, 5 median intervals)); a held output (a sensor refreshed slower
// than the rows) is fitted on its fresh samples. IdentifyResult::sampling describes the intervals.
// Results carry linearized standard deviations (σ² (JᵀJ)⁻¹ marginal over the segment states),
// exact-model fit figures and typed warnings (identify_types.hpp). Bad data throws DataError naming
// SOURCE:LINE:COLUMN, options out of domain InvalidArgument; non-convergence is a status plus a
// warning. The method, its stages and its constants: docs/identify.md.
//
// Thread safety: the functions below share no state of their own, but Ceres logs some solver
// failures through glog, whose threshold (FLAGS_minloglevel) is process-global: while one of them
// runs it raises that threshold to FATAL and restores the caller's value afterwards. Do not run them
// concurrently with each other or with code that changes glog's threshold.
//
// Usage:
//   motortune::Experiment run;
//   run.source = "run.csv";
//   run.time = t;  run.input = volts;  run.output = angle;   // [s], [V], [rad]
//   motortune::IdentifyOptions options;                     // coulomb friction, delay search
//   const motortune::IdentifyResult r = motortune::identify({run}, options);
//   if (r.status != motortune::IdentifyStatus::kConverged) { /* r.termination says why */ }
//   for (const motortune::Warning& w : r.warnings) std::cerr << w.message << "\n";
//   const motortune::PlantModel plant = r.plant;            // K, tau, coulomb, offset, delay
//   const double sigma_K = r.stddev[0];                     // r.names[0] == "K"
#pragma once

#include <vector>

#include "motortune/identify_types.hpp"
#include "motortune/plant.hpp"

namespace motortune {

/// Checks one experiment and throws DataError "SOURCE:LINE:COLUMN: …" naming the first problem: sizes,
/// non-finite values, time not strictly increasing, too few samples, an output that never moves.
void check_experiment(const Experiment& experiment, OutputKind kind);

/// Fits the plant to all experiments jointly, with no initial guess from the caller.
/// Throws DataError for unusable data (check_experiment, and an input that never changes under a
/// model with friction or offset), InvalidArgument for options out of their domain. Non-convergence
/// is a status.
/// options.friction = kAuto: none, Coulomb and stiction are fitted, each never worse than the model it
/// contains, and the one with the lowest BIC on the exact-model residuals is returned, with the
/// candidates and the reason in IdentifyResult::model_choice (src/identify/model_choice.hpp).
IdentifyResult identify(const std::vector<Experiment>& experiments, const IdentifyOptions& options);

/// The same, validated on held-out experiments (validate_model, at the result's horizon) into
/// `figures`; with kAuto the candidates are compared by their prediction RMSE there instead of BIC.
IdentifyResult identify(const std::vector<Experiment>& experiments, const IdentifyOptions& options,
                        const std::vector<Experiment>& held_out, const ValidationOptions& validation,
                        ValidationFigures& figures);

/// Fit figures of a given model on (held-out) experiments: only the segment initial states are fitted
/// (same horizon and output kind as `options`); the model's delay applied in seconds.
FitFigures evaluate_fit(const PlantModel& plant, const std::vector<Experiment>& experiments,
                        const IdentifyOptions& options, std::vector<FitTrace>* traces = nullptr);

/// A model validated on held-out experiments with nothing refitted (docs/identify.md "Validation"):
/// the experiments are cut into segments of state window + `validation.horizon`; each segment's
/// initial state (θ0, ω0; ω0 for velocity logs) is fitted with the model on its leading window only —
/// max(5 row intervals, τ) — and the model then runs open loop over the rest, under the logged input
/// delayed by plant.delay, with its friction and offset: the prediction figures. Beside them the fit
/// figures as evaluate_fit (states fitted per shooting segment of `options.horizon`, 0 = ≈ 5 τ) and
/// the whiteness test of those fit residuals (Ljung–Box over `validation.lags`), with its verdict.
/// Throws as evaluate_fit, and InvalidArgument for a negative horizon or lags < 1.
ValidationFigures validate_model(const PlantModel& plant, const std::vector<Experiment>& experiments,
                                 const IdentifyOptions& options, const ValidationOptions& validation = {},
                                 std::vector<FitTrace>* traces = nullptr);

/// Cramér–Rao bound of the fitted parameters at a known `plant`: sqrt(diag(σ² (JᵀJ)⁻¹)), J the
/// Jacobian of the multiple-shooting residuals (of the model the final fit uses: exact, or smooth for
/// options.friction = stiction) at the plant and the segment states that fit the data best for it,
/// marginalized over those states; σ = `noise_stddev` [out]. Same order as IdentifyResult::names for
/// options.friction. For Monte-Carlo checks of the estimator.
std::vector<double> cramer_rao_stddev(const PlantModel& plant, const std::vector<Experiment>& experiments,
                                      const IdentifyOptions& options, double noise_stddev);

}  // namespace motortune
