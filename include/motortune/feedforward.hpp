// motortune — the feedforward a target adds to its PID, from the identified plant.
//
// Convention (WPILib SimpleMotorFeedforward, Phoenix 6 kS/kV/kA/kG): the controller's output is
//
//     u = PID(r, y) + kS·sign(v_ref) + kV·v_ref + kA·a_ref + kG,   then clamped to ±u_max,
//
// v_ref, a_ref the reference's velocity and acceleration [out/s, out/s²] (a motion profile's; zero
// for a held set point, where only kG acts and kS·sign(0) = 0). Inverting the plant of plant.hpp,
// τω' + ω = K(u − offset − Vc·sign ω) while sliding, along ω = v_ref, ω' = a_ref gives
//
//     u = offset + Vc·sign(v_ref) + v_ref/K + (τ/K)·a_ref,
//
// so kS = Vc [in], kV = 1/K [in·s/out], kA = τ/K [in·s²/out], kG = offset [in]. kG is a constant
// drive the motor needs to hold still: it is the gravity term of a gravity-loaded elevator (Phoenix
// 6's Elevator_Static, WPILib's ElevatorFeedforward kG) when the identified offset is that load, and
// an amplifier's or sensor's bias otherwise (then it cancels the bias the same way). It is not an
// arm's kG, whose gravity torque varies as cos θ (the plant has no such term). Per rotation of a
// model in radians: kV_rot = 2π·kV, kA_rot = 2π·kA (kS, kG unchanged).
//
// Uncertainty: first-order propagation of the identified covariance Σ of (K, τ, Vc, offset) through
// the Jacobian J of the map above, σ² = J Σ Jᵀ:
//     σ(kS) = σ(Vc),  σ(kG) = σ(offset),  σ(kV) = σ(K)/K²,
//     σ(kA)² = (τ/K²)²σ(K)² + σ(τ)²/K² − 2(τ/K³)ρ(K,τ)σ(K)σ(τ)
// (K and τ are usually positively correlated in a fit, which makes τ/K better determined than
// either). A parameter without a σ gives its gain a σ of NaN (unknown). Thread-safe (pure functions).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "motortune/plant.hpp"

namespace motortune {

/// One feedforward gain with its standard deviation.
struct FeedforwardGain {
  double value = 0.0;                                        ///< the gain [its unit]
  double stddev = std::numeric_limits<double>::quiet_NaN();  ///< σ [its unit]; NaN = unknown
};

/// The four gains of the convention above, in the model's units.
struct Feedforward {
  FeedforwardGain kS;  ///< static (Coulomb) friction Vc [in]
  FeedforwardGain kV;  ///< velocity gain 1/K [in·s/out]
  FeedforwardGain kA;  ///< acceleration gain τ/K [in·s²/out]
  FeedforwardGain kG;  ///< constant (gravity of an elevator) = offset [in]
};

/// The feedforward of `plant` without uncertainty (every σ NaN).
Feedforward plant_feedforward(const PlantModel& plant);

/// The feedforward of `plant` with σ from the identified uncertainty: `names` as in model.json
/// ("K", "tau", "coulomb", "offset", …; others ignored), `stddev` the σ of each, `correlation` the
/// row-major names.size()² correlation matrix, or empty when the parameters are independent.
/// Throws InvalidArgument when the sizes disagree or a σ is negative or non-finite.
Feedforward plant_feedforward(const PlantModel& plant, const std::vector<std::string>& names,
                              const std::vector<double>& stddev, const std::vector<double>& correlation);

/// The velocity feedforward ff(v_ref, a_ref) = kS·sign(v_ref) + kV·v_ref + kA·a_ref + kG [in].
double feedforward_output(const Feedforward& ff, double v_ref, double a_ref);

}  // namespace motortune
