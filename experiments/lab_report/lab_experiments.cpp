#include "lab_experiments.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace lab {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

PlantModel linear_plant(const PlantModel& plant) {
  PlantModel linear = plant;
  linear.coulomb = 0.0;
  linear.static_friction = 0.0;
  linear.offset = 0.0;
  linear.u_max = std::numeric_limits<double>::infinity();
  linear.counts_per_unit = 0.0;
  return linear;
}

PidGains lab_controller(const PlantModel& plant, double kp, double ki, double kd) {
  PidGains gains;
  gains.kp = kp;
  gains.ki = ki;
  gains.kd = kd;
  gains.Ts = kSampleTime;
  gains.u_max = plant.u_max;
  return gains;
}

StepRun run_step(const PlantModel& plant, const PidGains& gains, const std::string& label, double step,
                 double duration, const motortune::LoadStep& disturbance, double step_time) {
  motortune::SimulationOptions options;
  options.duration = duration;
  options.disturbance = disturbance;
  StepRun run;
  run.label = label;
  run.gains = gains;
  run.trajectory = motortune::simulate_closed_loop(plant, gains, motortune::make_step(step, step_time), options);
  motortune::StepMetricsOptions metric_options;
  metric_options.u_max = gains.u_max;
  const Trajectory& t = run.trajectory;
  run.metrics = motortune::step_metrics(t.time, t.reference, t.output, t.input, metric_options);
  return run;
}

SecondOrderTheory second_order_theory(double zeta, double wn) {
  SecondOrderTheory theory;
  const double root = std::sqrt(1.0 - zeta * zeta);
  const double wd = wn * root;
  theory.overshoot_percent = 100.0 * std::exp(-std::numbers::pi * zeta / root);
  theory.rise_time_0_100 = (std::numbers::pi - std::acos(zeta)) / wd;
  // The exact response rises monotonically until its first peak at π/ωd, so the first crossing of a
  // level is found by bisection on [0, π/ωd].
  const auto response = [&](double t) {
    return 1.0 - std::exp(-zeta * wn * t) * (std::cos(wd * t) + zeta / root * std::sin(wd * t));
  };
  const auto crossing = [&](double level) {
    double lo = 0.0, hi = std::numbers::pi / wd;
    for (int i = 0; i < 80; ++i) {
      const double mid = 0.5 * (lo + hi);
      (response(mid) < level ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  theory.rise_time_10_90 = crossing(0.9) - crossing(0.1);
  return theory;
}

std::vector<KpAloneRow> kp_alone(const PlantModel& plant, const std::vector<double>& kps, double step,
                                 double duration) {
  std::vector<KpAloneRow> rows;
  for (const double kp : kps) {
    KpAloneRow row;
    row.kp = kp;
    row.dead_band = std::max(plant.static_friction, plant.coulomb) / kp;
    row.run = run_step(plant, lab_controller(plant, kp, 0.0, 0.0), "", step,
                       duration);
    row.steady_state_error = row.run.metrics.steady_state_error;
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<StepRun> kd_sweep(const PlantModel& plant, double kp, const std::vector<double>& kds,
                              double step, double duration) {
  std::vector<StepRun> runs;
  for (const double kd : kds) runs.push_back(run_step(plant, lab_controller(plant, kp, 0.0, kd), "", step, duration));
  return runs;
}

PoleDesignRow pd_design(const PlantModel& plant, double zeta, double wn, double step, double duration) {
  PoleDesignRow row;
  row.zeta = zeta;
  row.wn = wn;
  row.theory = second_order_theory(zeta, wn);
  const PidGains design = motortune::design_pd(plant.K, plant.tau, zeta, wn);
  const PidGains gains = lab_controller(plant, design.kp, 0.0, design.kd);
  row.linear = run_step(linear_plant(plant), lab_controller(linear_plant(plant), design.kp, 0.0, design.kd),
                        "linear", step, duration);
  row.nonlinear = run_step(plant, gains, "with friction", step, duration);
  return row;
}

double mean_error(const Trajectory& trajectory, double t0, double t1) {
  double sum = 0.0;
  int count = 0;
  for (std::size_t k = 0; k < trajectory.size(); ++k) {
    if (trajectory.time[k] >= t0 && trajectory.time[k] < t1) {
      sum += trajectory.reference[k] - trajectory.output[k];
      ++count;
    }
  }
  return count > 0 ? sum / count : kNaN;
}

DisturbanceResult disturbance(const PlantModel& plant, const PidGains& pd, const PidGains& pid, double time,
                              double amplitude, double duration) {
  DisturbanceResult result;
  result.time = time;
  result.amplitude = amplitude;
  const motortune::LoadStep load{time, amplitude};
  result.pd = run_step(plant, pd, "PD", 1.0, duration, load);
  result.pid = run_step(plant, pid, "PID", 1.0, duration, load);
  result.pd_error = mean_error(result.pd.trajectory, duration - result.window, duration + 1.0);
  result.pid_error = mean_error(result.pid.trajectory, duration - result.window, duration + 1.0);
  result.pd_error_before = mean_error(result.pd.trajectory, time - result.window, time);
  result.pid_error_before = mean_error(result.pid.trajectory, time - result.window, time);
  return result;
}

std::vector<P0Row> p0_sweep(const PlantModel& plant, double zeta, double wn, const std::vector<double>& p0s,
                            double step, double duration) {
  std::vector<P0Row> rows;
  const PlantModel linear = linear_plant(plant);
  for (const double p0 : p0s) {
    P0Row row;
    row.p0 = p0;
    const PidGains design = motortune::design_pid(plant.K, plant.tau, zeta, wn, p0);
    row.gains = lab_controller(plant, design.kp, design.ki, design.kd);
    row.nonlinear = run_step(plant, row.gains, "", step, duration);
    row.linear = run_step(linear, lab_controller(linear, design.kp, design.ki, design.kd), "", step, duration)
                     .metrics;
    rows.push_back(std::move(row));
  }
  return rows;
}

WindupResult windup(const PlantModel& plant, const PidGains& gains, double step, double duration) {
  WindupResult result;
  result.plant = plant;
  result.gains = gains;
  result.step = step;
  const double vs = std::max(plant.static_friction, plant.coulomb);
  result.predicted_breakaway = (vs - gains.kp * step) / (gains.ki * step);
  result.moved_before_integral = gains.kp * step > vs;
  result.measured_breakaway = kNaN;
  result.command_at_breakaway = kNaN;
  motortune::SimulationOptions options;
  options.duration = duration;
  motortune::SampledPlant motor(plant, gains.Ts, options);
  motortune::PidController controller(gains);
  const auto n = static_cast<std::size_t>(std::floor(duration / gains.Ts)) + 1;
  for (auto* v : {&result.time, &result.angle, &result.input, &result.integral, &result.proportional}) v->reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = motor.time();
    const double y = motor.measure();
    const double u = controller.update(step, y);
    result.time.push_back(t);
    result.angle.push_back(y);
    result.input.push_back(u);
    result.integral.push_back(controller.integral());
    result.proportional.push_back(gains.kp * (step - y));
    const bool at_rest = motor.state().velocity == 0.0;
    motor.apply(u);
    // u_k is held from t_k: a motor at rest that moves by t_{k+1} broke away at t_k.
    if (at_rest && motor.state().velocity != 0.0) {
      result.breakaways.push_back(t);
      if (std::isnan(result.measured_breakaway)) {
        result.measured_breakaway = t;
        result.command_at_breakaway = u;
      }
    }
  }
  return result;
}

motortune::TuneSpec report_spec(double step) {
  motortune::TuneSpec spec;
  spec.step = step;
  spec.max_overshoot = 5.0;
  spec.max_settling_time = 0.3;
  spec.max_steady_state_error = 0.01;
  spec.sample_time = kSampleTime;
  return spec;
}

}  // namespace lab
