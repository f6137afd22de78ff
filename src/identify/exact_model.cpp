// The exact model on the fit data (exact_model.hpp).
#include "exact_model.hpp"

#include <algorithm>
#include <cmath>

#include "integrators.hpp"

namespace motortune::identification {

void simulate_exact(const PlantModel& m, const Series& s, const Segment& seg, double delay, double omega0,
                    OutputKind kind, double* out) {
  const KarnoppMotor motor(m);
  detail::RecentCache<KarnoppMotor::Hold> holds;  // (the exponential once per distinct length)
  MotorState x;
  x.velocity = omega0;
  const std::size_t n = seg.size();
  DelayedInput input(s, delay, s.t[seg.begin]);
  for (std::size_t k = seg.begin; k < seg.end; ++k) {
    out[k - seg.begin] = kind == OutputKind::kPosition ? x.position : x.velocity;
    if (k + 1 < seg.end)
      input.over(s.t[k], s.t[k + 1], [&](double u, double h) {
        x = motor.advance(x, u - m.offset, holds.get(h, [&](double length) { return motor.hold(length); }));
      });
  }
  if (kind != OutputKind::kPosition) return;
  double theta0 = 0.0;
  for (std::size_t k = 0; k < n; ++k) theta0 += s.y[seg.begin + k] - out[k];
  theta0 /= static_cast<double>(n);
  for (std::size_t k = 0; k < n; ++k) out[k] += theta0;
}

double segment_sse(const PlantModel& m, const Series& s, const Segment& seg, double delay, double omega0,
                   OutputKind kind, std::vector<double>& yhat) {
  yhat.resize(seg.size());
  simulate_exact(m, s, seg, delay, omega0, kind, yhat.data());
  double sse = 0.0;
  for (std::size_t k = seg.begin; k < seg.end; ++k)
    sse += (yhat[k - seg.begin] - s.y[k]) * (yhat[k - seg.begin] - s.y[k]);
  return sse;
}

bool starts_held(const Series& s, const Segment& seg, double delay, double rest_velocity, double offset,
                 double static_friction) {
  return std::fabs(s.omega[seg.begin]) < rest_velocity &&
         std::fabs(s.input(seg.begin, delay) - offset) <= static_friction;
}

FitFigures exact_figures(const PlantModel& m, const FitData& data, double delay, const std::vector<double>& omega0,
                         OutputKind kind, std::vector<FitTrace>* traces) {
  FitFigures f;
  f.segments = data.segments.size();
  f.horizon = data.horizon;
  std::vector<double> mean(data.series.size(), 0.0);
  std::vector<std::size_t> count(data.series.size(), 0);
  for (const Segment& seg : data.segments) {
    const Series& s = data.series[seg.series];
    for (std::size_t k = seg.begin; k < seg.end; ++k) mean[seg.series] += s.y[k];
    count[seg.series] += seg.size();
  }
  for (std::size_t i = 0; i < mean.size(); ++i) mean[i] /= static_cast<double>(std::max<std::size_t>(1, count[i]));
  if (traces) {
    traces->assign(data.series.size(), FitTrace{});
    for (std::size_t i = 0; i < data.series.size(); ++i) (*traces)[i].source = data.series[i].source->source;
  }
  double sse = 0.0, sst = 0.0;
  std::vector<double> yhat;
  for (std::size_t j = 0; j < data.segments.size(); ++j) {
    const Segment& seg = data.segments[j];
    const Series& s = data.series[seg.series];
    yhat.resize(seg.size());
    simulate_exact(m, s, seg, delay, omega0[j], kind, yhat.data());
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
    f.samples += seg.size();
  }
  f.rmse = std::sqrt(sse / static_cast<double>(std::max<std::size_t>(1, f.samples)));
  f.nrmse_fit_percent = sst > 0.0 ? 100.0 * (1.0 - std::sqrt(sse / sst)) : 0.0;
  return f;
}

}  // namespace motortune::identification
