// The exact model on the fit data (no Ceres): segments simulated with KarnoppMotor from given initial
// velocities, their squared errors, and the fit figures every stage reports. θ starts at 0 and is
// shifted by the optimal θ0 = mean(y − θ̃) for position logs, as in the fit (variable projection).
#pragma once

#include <vector>

#include "fit_data.hpp"
#include "motortune/plant.hpp"

namespace motortune::identification {

/// ŷ of one segment simulated exactly from ω0 under the input delayed by `delay` seconds, into `out`
/// (seg.size() values).
void simulate_exact(const PlantModel& m, const Series& s, const Segment& seg, double delay, double omega0,
                    OutputKind kind, double* out);

/// Σ (ŷ − y)² of one segment simulated exactly from ω0 (`yhat` is scratch).
double segment_sse(const PlantModel& m, const Series& s, const Segment& seg, double delay, double omega0,
                   OutputKind kind, std::vector<double>& yhat);

/// Whether a segment starts held at rest: the data's velocity below `rest_velocity` and a drive
/// |u − offset| its static friction holds.
bool starts_held(const Series& s, const Segment& seg, double delay, double rest_velocity, double offset,
                 double static_friction);

/// Exact-model fit figures (rmse, nrmse, samples, segments, horizon) of `m` on data.segments from the
/// segment initial velocities `omega0`; the traces per series when `traces` is not null.
FitFigures exact_figures(const PlantModel& m, const FitData& data, double delay, const std::vector<double>& omega0,
                         OutputKind kind, std::vector<FitTrace>* traces);

}  // namespace motortune::identification
