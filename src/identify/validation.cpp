// Identification stage "validation" (validation.hpp).
#include "validation.hpp"

#include <algorithm>
#include <cmath>

#include "exact_model.hpp"

namespace motortune::identification {
namespace {

// ŷ of `seg` from ω0 with the position offset θ0 taken on its first `nw` samples only.
void predict(const PlantModel& plant, const Series& s, const Segment& seg, std::size_t nw, double omega0,
             OutputKind kind, std::vector<double>& out) {
  out.resize(seg.size());
  simulate_exact(plant, s, seg, plant.delay, omega0, kind, out.data());
  if (kind != OutputKind::kPosition) return;
  double shift = 0.0;
  for (std::size_t k = 0; k < nw; ++k) shift += s.y[seg.begin + k] - out[k];
  shift /= static_cast<double>(nw);
  for (double& v : out) v += shift;
}

// Σ (ŷ − y)² over the window (the first nw samples) from ω0.
double window_sse(const PlantModel& plant, const Series& s, const Segment& seg, std::size_t nw, double omega0,
                  OutputKind kind, std::vector<double>& out) {
  const Segment window{seg.series, seg.begin, seg.begin + nw};
  out.resize(nw);
  simulate_exact(plant, s, window, plant.delay, omega0, kind, out.data());  // (θ0 projected on the window)
  double sse = 0.0;
  for (std::size_t k = 0; k < nw; ++k) sse += (out[k] - s.y[seg.begin + k]) * (out[k] - s.y[seg.begin + k]);
  return sse;
}

// ω0 of the window by Gauss–Newton (a step is kept only when it lowers the window's SSE).
double window_state(const PlantModel& plant, const Series& s, const Segment& seg, std::size_t nw, OutputKind kind) {
  std::vector<double> a, b;
  double best = 0.0;
  double best_sse = window_sse(plant, s, seg, nw, 0.0, kind, a);
  const double start = kind == OutputKind::kVelocity ? s.y[seg.begin] : s.omega[seg.begin];
  double omega = start;
  double sse = window_sse(plant, s, seg, nw, omega, kind, a);
  double scale = std::fabs(start);
  for (std::size_t k = 0; k < nw; ++k) scale = std::max(scale, std::fabs(s.omega[seg.begin + k]));
  const double h = 1e-6 * std::max(scale, 1e-9);
  for (int it = 0; it < kStateIterations && std::isfinite(sse); ++it) {
    window_sse(plant, s, seg, nw, omega, kind, a);
    window_sse(plant, s, seg, nw, omega + h, kind, b);
    double jj = 0.0, jr = 0.0;
    for (std::size_t k = 0; k < nw; ++k) {
      const double j = (b[k] - a[k]) / h;
      jj += j * j;
      jr += j * (s.y[seg.begin + k] - a[k]);
    }
    if (!(jj > 0.0)) break;
    double step = jr / jj, next = sse;
    for (int halving = 0; halving < 8; ++halving, step *= 0.5) {
      next = window_sse(plant, s, seg, nw, omega + step, kind, b);
      if (next < sse) break;
    }
    if (!(next < sse)) break;
    const bool small = std::fabs(step) <= 1e-10 * std::max(std::fabs(omega), h);
    omega += step;
    sse = next;
    if (small) break;
  }
  return sse < best_sse ? omega : best;
}

}  // namespace

double state_window(double tau, double sample_time) {
  return std::max(static_cast<double>(kWindowSamples) * sample_time, tau);
}

Prediction predict_segments(const PlantModel& plant, const FitData& data, double window, OutputKind kind,
                            std::vector<FitTrace>* traces) {
  if (traces) {
    traces->assign(data.series.size(), FitTrace{});
    for (std::size_t i = 0; i < data.series.size(); ++i) (*traces)[i].source = data.series[i].source->source;
  }
  Prediction p;
  std::vector<double> out;
  std::vector<double> sum(data.series.size(), 0.0), sum2(data.series.size(), 0.0);
  std::vector<std::size_t> count(data.series.size(), 0);
  double sse = 0.0;
  for (const Segment& seg : data.segments) {
    const Series& s = data.series[seg.series];
    // The window: the samples up to `window` after the start, at least kWindowSamples.
    std::size_t nw = kWindowSamples;
    while (seg.begin + nw < seg.end && s.t[seg.begin + nw] - s.t[seg.begin] <= window) ++nw;
    if (seg.begin + nw >= seg.end) continue;  // (nothing left to predict)
    const double omega0 = window_state(plant, s, seg, nw, kind);
    predict(plant, s, seg, nw, omega0, kind, out);
    for (std::size_t k = nw; k < seg.size(); ++k) {
      const double y = s.y[seg.begin + k], r = out[k] - y;
      sse += r * r;
      const double d = y - s.y.front();  // (shifted: no cancellation on a long position log)
      sum[seg.series] += d;
      sum2[seg.series] += d * d;
      ++count[seg.series];
      if (traces) {
        FitTrace& tr = (*traces)[seg.series];
        tr.time.push_back(s.t[seg.begin + k]);
        tr.measured.push_back(y);
        tr.simulated.push_back(out[k]);
      }
    }
    p.samples += seg.size() - nw;
    ++p.segments;
  }
  double sst = 0.0;  // Σ (y − ȳ)², ȳ per series (shift-invariant)
  for (std::size_t i = 0; i < count.size(); ++i)
    if (count[i] > 0) sst += sum2[i] - sum[i] * sum[i] / static_cast<double>(count[i]);
  p.rmse = std::sqrt(sse / static_cast<double>(std::max<std::size_t>(1, p.samples)));
  p.nrmse_percent = sst > 0.0 ? 100.0 * (1.0 - std::sqrt(sse / sst)) : 0.0;
  return p;
}

std::vector<std::vector<double>> segment_residuals(const PlantModel& plant, const FitData& data, double delay,
                                                   const std::vector<double>& omega0, OutputKind kind) {
  std::vector<std::vector<double>> runs;
  std::vector<double> out;
  for (std::size_t j = 0; j < data.segments.size(); ++j) {
    const Segment& seg = data.segments[j];
    const Series& s = data.series[seg.series];
    out.resize(seg.size());
    simulate_exact(plant, s, seg, delay, omega0[j], kind, out.data());
    std::vector<double> r(seg.size());
    for (std::size_t k = 0; k < seg.size(); ++k) r[k] = s.y[seg.begin + k] - out[k];
    runs.push_back(std::move(r));
  }
  return runs;
}

}  // namespace motortune::identification
