// Identification stage "validation": a model's open-loop prediction of held-out data (no Ceres).
//
// In:  a plant, the fit data cut into validation segments (state window + horizon each), the window.
// Out: the prediction figures of ValidationFigures (identify_types.hpp), the traces; and the residual
//      runs of given segment states (for the whiteness test).
// Method: per segment, the initial state is fitted with the exact model on the samples of its leading
// `window` only: ω0 by Gauss–Newton on a finite-difference sensitivity (from the data's velocity and
// from rest, the better kept), θ0 for a position log by projection (the mean of y − θ̃ on the
// window). The segment is then simulated open loop to its end from that state and compared with the
// samples after the window: nothing else is fitted, so the figures show what the model predicts.
// Why the window is max(kWindowSamples row intervals, τ): the state's error carries over the whole
// prediction — a velocity error δω moves the position by δω·τ — and from a window of N samples over
// W seconds δω ≈ σ √(12/N)/W, so δω·τ ≈ σ √(12/N) τ/W. At W = τ and 100 samples per τ that is 0.35 σ
// (a prediction RMSE 1.06 σ for the right model); at the 0.2 τ first thought of, 4 σ.
#pragma once

#include <vector>

#include "fit_data.hpp"
#include "motortune/plant.hpp"

namespace motortune::identification {

constexpr std::size_t kWindowSamples = 5;  // the state window's floor [row intervals]
constexpr int kStateIterations = 12;       // Gauss–Newton steps of the window's ω0

/// The state window [s]: max(kWindowSamples · sample_time, τ).
double state_window(double tau, double sample_time);

struct Prediction {
  double rmse = 0.0, nrmse_percent = 0.0;  // [out], [%]
  std::size_t samples = 0, segments = 0;
};

/// Open-loop prediction of data.segments (see the header); `traces` (optional) get the predicted
/// samples per series.
Prediction predict_segments(const PlantModel& plant, const FitData& data, double window, OutputKind kind,
                            std::vector<FitTrace>* traces);

/// Residuals y − ŷ of each segment simulated exactly from its ω0 (θ0 projected), one run per segment.
std::vector<std::vector<double>> segment_residuals(const PlantModel& plant, const FitData& data, double delay,
                                                   const std::vector<double>& omega0, OutputKind kind);

}  // namespace motortune::identification
