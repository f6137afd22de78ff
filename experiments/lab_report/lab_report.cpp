// lab_report — re-runs every experiment of the lab report on the lab's plant with friction and writes
// one self-contained HTML page (inline SVG, nothing fetched). See README.md.
//
//   lab_report [--model datasets/lab_plant.model.json] [--output out/lab_report/index.html]
//
// Every figure on the page is computed by this run: the experiments are lab_experiments.hpp, the
// auto-tuned controllers come from motortune::tune with the spec printed on the page.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "lab_experiments.hpp"
#include "motortune/design.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/report/svg_plot.hpp"
#include "motortune/tune.hpp"

namespace {

using lab::StepRun;
using motortune::PidGains;
using motortune::PlantModel;
using motortune::report::HLine;
using motortune::report::Marker;
using motortune::report::Plot;
using motortune::report::Series;
using motortune::report::VLine;

// The lab report's figures (its gains and the one hardware measurement it states).
constexpr double kLabPdSlowKp = 1.735, kLabPdSlowKd = 0.0735;
constexpr double kLabPdFastKp = 3.903, kLabPdFastKd = 0.108;
constexpr double kLabPid1Kp = 4.215, kLabPid1Ki = 3.903, kLabPid1Kd = 0.1255;
constexpr double kLabPid2Kp = 4.528, kLabPid2Ki = 7.806, kLabPid2Kd = 0.1429;
constexpr double kLabRootLocusKi = 9.355, kLabRootLocusKd = 0.232;
constexpr double kHardwareOvershoot = 31.8;  // PD ζ 0.6 / ωn 15 on the lab's motor [%]
constexpr double kHardwareRiseTime = 0.10;   // [s]

constexpr const char* kTunedColor = "#000000";

std::string num(double v, int decimals) {
  if (std::isnan(v)) return "—";
  if (std::isinf(v)) return v > 0 ? "∞" : "−∞";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  std::string s = buffer;
  if (s == "-0" || s.find_first_not_of("-0.") == std::string::npos) s.erase(0, s[0] == '-' ? 1 : 0);
  if (!s.empty() && s[0] == '-') s = "−" + s.substr(1);
  return s;
}
std::string ms(double seconds) { return num(1000.0 * seconds, 1); }  // [ms] with 0.1 ms resolution

std::string escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      default: out += c;
    }
  }
  return out;
}

/// A table: header cells, then rows; cells are HTML already.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string caption;
};

std::string render_table(const Table& table) {
  std::ostringstream html;
  html << "<table>";
  if (!table.caption.empty()) html << "<caption>" << table.caption << "</caption>";
  html << "<thead><tr>";
  for (const auto& h : table.header) html << "<th>" << h << "</th>";
  html << "</tr></thead><tbody>";
  for (const auto& row : table.rows) {
    html << "<tr>";
    for (const auto& cell : row) html << "<td>" << cell << "</td>";
    html << "</tr>";
  }
  html << "</tbody></table>\n";
  return html.str();
}

std::string figure(const Plot& plot, const std::string& caption) {
  return "<figure>" + motortune::report::render_svg(plot) + "<figcaption>" + caption +
         "</figcaption></figure>\n";
}

Series angle_series(const StepRun& run, const std::string& label, double t_end, const std::string& color = "",
                    bool dashed = false) {
  Series s;
  s.label = label;
  s.color = color;
  s.dashed = dashed;
  for (std::size_t k = 0; k < run.trajectory.size() && run.trajectory.time[k] <= t_end; ++k) {
    s.x.push_back(run.trajectory.time[k]);
    s.y.push_back(run.trajectory.output[k]);
  }
  return s;
}

Plot step_plot(const std::string& title, double t_end) {
  Plot plot;
  plot.title = title;
  plot.x_label = "time [s]";
  plot.y_label = "angle θ [rad]";
  plot.x_min = 0.0;
  plot.x_max = t_end;
  return plot;
}

std::string gains_text(const PidGains& g) {
  std::string s = "kp " + num(g.kp, 3);
  if (g.ki != 0.0) s += ", ki " + num(g.ki, 3);
  if (g.kd != 0.0) s += ", kd " + num(g.kd, 4);
  return s;
}

/// The standard stepinfo cells: overshoot, rise, settling, steady-state error.
std::vector<std::string> metric_cells(const motortune::StepMetrics& m) {
  return {num(m.overshoot_percent, 1), ms(m.rise_time), ms(m.settling_time), num(m.steady_state_error, 4)};
}

struct Tuned {
  motortune::TuneSpec spec;
  motortune::TuneResult result;
  std::string spec_text;
};

std::string spec_text(const motortune::TuneSpec& spec) {
  std::string s = num(spec.step, 2) + " rad step; overshoot ≤ " + num(spec.max_overshoot, 0) +
                  " %, 2 % settling ≤ " + num(spec.max_settling_time, 2) + " s, |steady-state error| ≤ " +
                  num(spec.max_steady_state_error, 3) + " rad";
  if (std::isfinite(spec.disturbance_time))
    s += "; load step " + num(spec.disturbance_amplitude, 1) + " V at " + num(spec.disturbance_time, 1) +
         " s, recovery (back within 2 % of the step) ≤ " + num(spec.max_recovery_time, 2) + " s";
  return s + "; objective IAE, Ts 1 ms, 12 V limit, clamping anti-windup, Tf 0, default search (seed 1)";
}

Tuned run_tune(const PlantModel& plant, const motortune::TuneSpec& spec) {
  Tuned tuned;
  tuned.spec = spec;
  tuned.result = motortune::tune(plant, spec);
  tuned.spec_text = spec_text(spec);
  return tuned;
}

std::string tuned_label(const Tuned& t) {
  return std::string("auto-tuned") + (t.result.satisfied ? "" : " (spec NOT met)");
}

struct Page {
  std::ostringstream body;
  int section = 0;
  void heading(const std::string& title) { body << "<h2>" << ++section << ". " << title << "</h2>\n"; }
  void para(const std::string& html) { body << "<p>" << html << "</p>\n"; }
};

// ---------------------------------------------------------------------------------------------------

void section_kp_alone(Page& page, const PlantModel& plant, const Tuned& tuned, const StepRun& tuned_run) {
  const std::vector<double> kps{1.0, 1.5, 2.0, 2.5};
  const auto rows = lab::kp_alone(plant, kps);
  const double count = 1.0 / plant.counts_per_unit;
  page.heading("Proportional control alone: the friction dead band");
  page.para("kp ∈ {1, 1.5, 2, 2.5} V/rad, ki = kd = 0, 1 rad step. With Coulomb/static friction Vs = " +
            num(plant.static_friction, 2) +
            " V the motor stops for good as soon as |kp·e| ≤ Vs, so the final error lies within the dead band "
            "|e| ≤ Vs/kp (plus one encoder count, " + num(count * 1000.0, 2) +
            " mrad, because the controller sees the quantized angle). Where it stops inside the band depends "
            "on how it arrives: an overdamped approach stops near the edge, an underdamped one can coast past "
            "the target.");
  Plot plot = step_plot("kp alone: 1 rad step on the plant with friction", 1.5);
  for (const auto& row : rows) plot.series.push_back(angle_series(row.run, "kp " + num(row.kp, 1), 1.5));
  plot.series.push_back(angle_series(tuned_run, tuned_label(tuned), 1.5, kTunedColor, true));
  plot.hlines.push_back({1.0, "reference 1 rad", "", true});
  page.body << figure(plot, "Angle (measured, 1024-count encoder) for each kp; black dashed: the auto-tuned PID.");

  Plot error_plot;
  error_plot.title = "steady-state error vs kp";
  error_plot.x_label = "kp [V/rad]";
  error_plot.y_label = "steady-state error [rad]";
  Series prediction{"dead band ±Vs/kp", {}, {}, "#555555", true};
  Series lower{"", {}, {}, "#555555", true};
  for (double kp = 0.9; kp <= 2.6001; kp += 0.02) {
    prediction.x.push_back(kp);
    prediction.y.push_back(plant.static_friction / kp);
    lower.x.push_back(kp);
    lower.y.push_back(-plant.static_friction / kp);
  }
  error_plot.series = {prediction, lower};
  for (const auto& row : rows)
    error_plot.markers.push_back({row.kp, row.steady_state_error, row.kp == rows.front().kp ? "simulated" : "",
                                  "#D55E00"});
  error_plot.hlines.push_back({0.0, "", "#999999", false});
  page.body << figure(error_plot, "Simulated r − y_final (markers) inside the predicted dead band ±Vs/kp.");

  Table table;
  table.header = {"kp [V/rad]", "e<sub>ss</sub> simulated [rad]", "dead band Vs/kp [rad]", "|e<sub>ss</sub>|/(Vs/kp)",
                  "overshoot [%]", "rise 10–90 % [ms]", "settling 2 % [ms]"};
  for (const auto& row : rows) {
    const auto& m = row.run.metrics;
    table.rows.push_back({num(row.kp, 1), num(row.steady_state_error, 4), num(row.dead_band, 4),
                          num(std::fabs(row.steady_state_error) / row.dead_band, 2), num(m.overshoot_percent, 1),
                          ms(m.rise_time), ms(m.settling_time)});
  }
  const auto& tm = tuned_run.metrics;
  table.rows.push_back({"auto-tuned (" + gains_text(tuned.result.gains) + ")", num(tm.steady_state_error, 4),
                        num(plant.static_friction / tuned.result.gains.kp, 4), "—", num(tm.overshoot_percent, 1),
                        ms(tm.rise_time), ms(tm.settling_time)});
  page.body << render_table(table);
  std::string note;
  for (const auto& row : rows)
    if (row.steady_state_error < 0.0)
      note += " At kp " + num(row.kp, 1) + " the loop is underdamped enough that the motor coasts past the "
              "target and sticks " + num(-row.steady_state_error * 1000.0, 1) +
              " mrad beyond it (negative error), still inside the band.";
  page.para("The error shrinks as kp grows, as Vs/kp predicts; the magnitude is always inside the band." + note +
            " The auto-tuned controller's kp of " + num(tuned.result.gains.kp, 0) + " V/rad shrinks the band to " +
            num(1000.0 * plant.static_friction / tuned.result.gains.kp, 1) + " mrad, less than one encoder count.");
}

void section_kd(Page& page, const PlantModel& plant, const Tuned& tuned, const StepRun& tuned_run) {
  const double kp = 2.0;
  const std::vector<double> kds{0.0, 0.1, 0.2, 0.3, 0.5, 1.0};
  // 5 s records: the most damped loop needs about 2.5 s to settle, and y_final is the last 5 %.
  const auto runs = lab::kd_sweep(plant, kp, kds, 1.0, 5.0);
  const auto linear_runs = lab::kd_sweep(lab::linear_plant(plant), kp, kds, 1.0, 5.0);
  page.heading("Effect of kd at kp = 2 V/rad");
  page.para("kd ∈ {0, 0.1, 0.2, 0.3, 0.5, 1} V·s/rad (derivative on the measured angle), 1 rad step. Linear "
            "theory: ζ = (1 + K·kd)/(2·√(τ·K·kp)), so kd adds damping (less overshoot) and slows the rise. The "
            "table shows the simulation with friction and, for contrast, the same loop on the linear plant.");
  Plot plot = step_plot("kp 2 with increasing kd (plant with friction)", 2.0);
  for (std::size_t i = 0; i < kds.size(); ++i) plot.series.push_back(angle_series(runs[i], "kd " + num(kds[i], 1), 2.0));
  plot.series.push_back(angle_series(tuned_run, tuned_label(tuned), 2.0, kTunedColor, true));
  plot.hlines.push_back({1.0, "reference 1 rad", "", true});
  page.body << figure(plot, "Angle for each kd; black dashed: the auto-tuned PID.");
  Table table;
  table.header = {"kd [V·s/rad]", "ζ linear", "overshoot [%]", "rise [ms]", "settling [ms]", "e<sub>ss</sub> [rad]",
                  "linear overshoot [%]", "linear rise [ms]"};
  for (std::size_t i = 0; i < kds.size(); ++i) {
    const double zeta = (1.0 + plant.K * kds[i]) / (2.0 * std::sqrt(plant.tau * plant.K * kp));
    auto cells = metric_cells(runs[i].metrics);
    std::vector<std::string> row{num(kds[i], 2), num(zeta, 2)};
    row.insert(row.end(), cells.begin(), cells.end());
    row.push_back(num(linear_runs[i].metrics.overshoot_percent, 1));
    row.push_back(ms(linear_runs[i].metrics.rise_time));
    table.rows.push_back(row);
  }
  auto cells = metric_cells(tuned_run.metrics);
  std::vector<std::string> row{"auto-tuned (" + gains_text(tuned.result.gains) + ")", "—"};
  row.insert(row.end(), cells.begin(), cells.end());
  row.push_back("—");
  row.push_back("—");
  table.rows.push_back(row);
  page.body << render_table(table);
  page.para("On the linear plant kd trades overshoot for rise time as the theory says. With friction the kd = 0 loop "
            "already does not overshoot (Coulomb friction brakes the approach), so kd only slows the rise; and a "
            "slow approach stops earlier in the dead band, so the steady-state error grows towards Vs/kp = " +
            num(plant.static_friction / kp, 3) + " rad.");
}

void section_pd(Page& page, const PlantModel& plant, const Tuned& tuned, const StepRun& tuned_run,
                lab::PoleDesignRow& fast_out, StepRun& derivative_on_error_out) {
  const auto slow = lab::pd_design(plant, 0.8, 10.0);
  const auto fast = lab::pd_design(plant, 0.6, 15.0);
  PidGains on_error = fast.nonlinear.gains;
  on_error.derivative_on = motortune::DerivativeOn::kError;
  // The step comes one sample after the start, so the derivative on the error sees it (one-sample kick).
  const StepRun error_run = lab::run_step(plant, on_error, "derivative on error", 1.0, 3.0, {}, lab::kSampleTime);
  page.heading("PD by pole placement: ζ 0.8/ωn 10 and ζ 0.6/ωn 15");
  page.para("kp = τωn²/K, kd = (2ζωnτ − 1)/K. The lab judged the designs by the linear second-order theory: "
            "overshoot 100·exp(−πζ/√(1−ζ²)) and the rise time of the second-order system (both the textbook "
            "0→100 % time (π − arccos ζ)/ωd and the exact 10→90 % time are given). The simulated figures follow "
            "MATLAB stepinfo (10→90 % rise, overshoot relative to the final value, 2 % settling).");
  Plot plot = step_plot("PD pole placement: linear plant (dashed) vs plant with friction (solid)", 1.0);
  plot.series.push_back(angle_series(slow.linear, "ζ0.8/ωn10 linear", 1.0, "#E69F00", true));
  plot.series.push_back(angle_series(slow.nonlinear, "ζ0.8/ωn10 friction", 1.0, "#E69F00"));
  plot.series.push_back(angle_series(fast.linear, "ζ0.6/ωn15 linear", 1.0, "#0072B2", true));
  plot.series.push_back(angle_series(fast.nonlinear, "ζ0.6/ωn15 friction", 1.0, "#0072B2"));
  plot.series.push_back(angle_series(tuned_run, tuned_label(tuned), 1.0, kTunedColor, true));
  plot.hlines.push_back({1.0, "reference 1 rad", "", true});
  page.body << figure(plot, "Both PD designs on the linear plant and on the plant with friction; black dashed: the "
                            "auto-tuned PID.");
  Table table;
  table.header = {"design", "gains", "theory overshoot [%]", "theory rise 0→100 % [ms]", "theory rise 10→90 % [ms]",
                  "linear sim overshoot [%] / rise [ms]", "friction sim overshoot [%]", "rise [ms]", "settling [ms]",
                  "e<sub>ss</sub> [rad]", "hardware (lab)"};
  for (const auto* row : {&slow, &fast}) {
    const auto& m = row->nonlinear.metrics;
    table.rows.push_back({"PD ζ " + num(row->zeta, 1) + " / ωn " + num(row->wn, 0), gains_text(row->nonlinear.gains),
                          num(row->theory.overshoot_percent, 2), ms(row->theory.rise_time_0_100),
                          ms(row->theory.rise_time_10_90),
                          num(row->linear.metrics.overshoot_percent, 2) + " / " + ms(row->linear.metrics.rise_time),
                          num(m.overshoot_percent, 2), ms(m.rise_time), ms(m.settling_time),
                          num(m.steady_state_error, 4),
                          row == &fast ? num(kHardwareOvershoot, 1) + " % / " + ms(kHardwareRiseTime) + " ms" : "—"});
  }
  const auto& em = error_run.metrics;
  table.rows.push_back({"PD ζ 0.6 / ωn 15, D on error", gains_text(on_error), "—", "—", "—", "—",
                        num(em.overshoot_percent, 2), ms(em.rise_time), ms(em.settling_time),
                        num(em.steady_state_error, 4), "—"});
  const auto& tm = tuned_run.metrics;
  table.rows.push_back({"auto-tuned", gains_text(tuned.result.gains), "—", "—", "—", "—", num(tm.overshoot_percent, 2),
                        ms(tm.rise_time), ms(tm.settling_time), num(tm.steady_state_error, 4), "—"});
  page.body << render_table(table);
  page.para("The discrete loop on the linear plant reproduces the theory (overshoot and 10→90 % rise within a few "
            "percent; the 0→100 % formula is a different definition and is not comparable with stepinfo). With "
            "friction both designs lose their overshoot and stop in the dead band (ζ 0.8/ωn 10: e<sub>ss</sub> "
            "close to Vs/kp = " + num(plant.static_friction / slow.nonlinear.gains.kp, 3) + " rad; ζ 0.6/ωn 15 coasts " +
            num(-1000.0 * fast.nonlinear.metrics.steady_state_error, 1) + " mrad past the target and sticks there, and "
            "stepinfo measures overshoot from that final value). The row “D on error” runs the same gains with the "
            "derivative on the error and the step one sample after the start, so the derivative sees the step: "
            "the kick saturates at 12 V for one sample and changes almost nothing.");
  fast_out = fast;
  derivative_on_error_out = error_run;
}

void section_disturbance(Page& page, const PlantModel& plant, const Tuned& tuned_disturbance,
                         lab::DisturbanceResult& out) {
  const auto pd = motortune::design_pd(plant.K, plant.tau, 0.6, 15.0);
  const auto pid = motortune::design_pid(plant.K, plant.tau, 0.6, 15.0, 2.0);
  const auto result = lab::disturbance(plant, lab::lab_controller(plant, pd.kp, 0.0, pd.kd),
                                       lab::lab_controller(plant, pid.kp, pid.ki, pid.kd));
  const StepRun tuned_run = lab::run_step(plant, tuned_disturbance.result.gains, "tuned", 1.0, 6.0,
                                          {result.time, result.amplitude});
  const double tuned_error = lab::mean_error(tuned_run.trajectory, 6.0 - result.window, 7.0);
  page.heading("Load disturbance: PD keeps an error, PID removes it");
  page.para("1 rad step, then a load step of " + num(result.amplitude, 1) + " V (input-equivalent) at t = " +
            num(result.time, 0) + " s. PD ζ 0.6/ωn 15 against PID ζ 0.6/ωn 15, p0 = 2. At rest the PD must hold "
            "the load with kp·e alone: kp·e = |d| ± Vs, i.e. e ∈ [" +
            num((std::fabs(result.amplitude) - plant.static_friction) / pd.kp, 3) + ", " +
            num((std::fabs(result.amplitude) + plant.static_friction) / pd.kp, 3) +
            "] rad; the PID's integral takes the load over.");
  Plot plot = step_plot("load step " + num(result.amplitude, 1) + " V at " + num(result.time, 0) + " s", 6.0);
  plot.series.push_back(angle_series(result.pd, "PD ζ0.6/ωn15", 6.0));
  plot.series.push_back(angle_series(result.pid, "PID p0 = 2", 6.0));
  plot.series.push_back(angle_series(tuned_run, tuned_label(tuned_disturbance), 6.0, kTunedColor, true));
  plot.hlines.push_back({1.0, "reference 1 rad", "", true});
  plot.vlines.push_back({result.time, "load step", "#999999", true});
  page.body << figure(plot, "Angle; the load step pushes the motor back. Black dashed: the PID auto-tuned with the "
                            "disturbance in its spec.");
  Table table;
  table.header = {"controller", "gains", "mean error before the load (2.5–3 s) [rad]", "mean error at the end (5.5–6 s) [rad]"};
  table.rows.push_back({"PD ζ 0.6 / ωn 15", gains_text(result.pd.gains), num(result.pd_error_before, 4), num(result.pd_error, 4)});
  table.rows.push_back({"PID ζ 0.6 / ωn 15, p0 = 2", gains_text(result.pid.gains), num(result.pid_error_before, 4),
                        num(result.pid_error, 4)});
  table.rows.push_back({"auto-tuned (with disturbance)", gains_text(tuned_disturbance.result.gains),
                        num(lab::mean_error(tuned_run.trajectory, result.time - result.window, result.time), 4),
                        num(tuned_error, 4)});
  page.body << render_table(table);
  page.para("The auto-tuned controller here was tuned with the load step in its spec: " +
            escape(tuned_disturbance.spec_text) + " (" + (tuned_disturbance.result.satisfied ? "met" : "NOT met") + ").");
  out = result;
}

void section_p0(Page& page, const PlantModel& plant, const Tuned& tuned, const StepRun& tuned_run,
                std::vector<lab::P0Row>& out) {
  const std::vector<double> p0s{1, 2, 5, 10, 20, 50, 100, 200};
  const auto rows = lab::p0_sweep(plant, 0.6, 15.0, p0s);
  page.heading("PID with a third pole p0 (ζ 0.6, ωn 15): p0 = 1, 2 and beyond");
  page.para("kp = τ(ωn² + 2ζωn·p0)/K, ki = τωn²p0/K, kd = (τ(2ζωn + p0) − 1)/K. A larger p0 raises all gains: "
            "the loop gets faster until the command hits the 12 V limit.");
  Plot plot = step_plot("PID ζ 0.6 / ωn 15, p0 = 1 and 2 (plant with friction)", 2.0);
  plot.series.push_back(angle_series(rows[0].nonlinear, "p0 = 1", 2.0));
  plot.series.push_back(angle_series(rows[1].nonlinear, "p0 = 2", 2.0));
  plot.series.push_back(angle_series(tuned_run, tuned_label(tuned), 2.0, kTunedColor, true));
  plot.hlines.push_back({1.0, "reference 1 rad", "", true});
  page.body << figure(plot, "The lab's two PID designs; black dashed: the auto-tuned PID.");

  Plot rise;
  rise.title = "rise time vs p0";
  rise.log_x = true;
  rise.x_label = "third pole p0 [rad/s]";
  rise.y_label = "rise time 10–90 % [ms]";
  Series nonlinear{"12 V limit + friction", {}, {}, "#D55E00", false};
  Series linear{"linear (no limit)", {}, {}, "#0072B2", true};
  for (const auto& row : rows) {
    nonlinear.x.push_back(row.p0);
    nonlinear.y.push_back(1000.0 * row.nonlinear.metrics.rise_time);
    linear.x.push_back(row.p0);
    linear.y.push_back(1000.0 * row.linear.rise_time);
  }
  rise.series = {nonlinear, linear};
  rise.x_min = p0s.front();
  rise.x_max = p0s.back();
  for (const auto& row : rows)
    if (row.nonlinear.metrics.saturated_fraction > 0.0)
      rise.markers.push_back({row.p0, 1000.0 * row.nonlinear.metrics.rise_time,
                              row.p0 == rows.back().p0 ? "saturates" : "", "#D55E00"});
  page.body << figure(rise, "Rise time on the plant with the 12 V limit and friction vs the linear loop; markers: runs "
                            "whose command saturates.");
  Plot sat;
  sat.title = "command saturation vs p0";
  sat.log_x = true;
  sat.x_label = "third pole p0 [rad/s]";
  sat.y_label = "saturated samples [%], max |u| [V]";
  sat.x_min = p0s.front();
  sat.x_max = p0s.back();
  sat.y_min = 0.0;
  sat.y_max = 13.0;
  Series fraction{"saturated samples [%]", {}, {}, "#D55E00", false};
  Series peak{"max |u| [V]", {}, {}, "#009E73", false};
  for (const auto& row : rows) {
    fraction.x.push_back(row.p0);
    fraction.y.push_back(100.0 * row.nonlinear.metrics.saturated_fraction);
    peak.x.push_back(row.p0);
    peak.y.push_back(row.nonlinear.metrics.max_abs_input);
  }
  sat.series = {fraction, peak};
  sat.hlines.push_back({plant.u_max, "12 V limit", "#999999", true});
  page.body << figure(sat, "Fraction of the 3 s record with |u| at 12 V, and the largest command.");
  Table table;
  table.header = {"p0 [rad/s]", "kp", "ki", "kd", "overshoot [%]", "rise [ms]", "settling [ms]", "e<sub>ss</sub> [rad]",
                  "max |u| [V]", "saturated [%]", "linear rise [ms]", "linear overshoot [%]"};
  for (const auto& row : rows) {
    auto cells = metric_cells(row.nonlinear.metrics);
    std::vector<std::string> r{num(row.p0, 0), num(row.gains.kp, 3), num(row.gains.ki, 3), num(row.gains.kd, 4)};
    r.insert(r.end(), cells.begin(), cells.end());
    r.push_back(num(row.nonlinear.metrics.max_abs_input, 2));
    r.push_back(num(100.0 * row.nonlinear.metrics.saturated_fraction, 2));
    r.push_back(ms(row.linear.rise_time));
    r.push_back(num(row.linear.overshoot_percent, 1));
    table.rows.push_back(r);
  }
  auto cells = metric_cells(tuned_run.metrics);
  std::vector<std::string> r{"auto-tuned", num(tuned.result.gains.kp, 3), num(tuned.result.gains.ki, 3),
                             num(tuned.result.gains.kd, 4)};
  r.insert(r.end(), cells.begin(), cells.end());
  r.push_back(num(tuned_run.metrics.max_abs_input, 2));
  r.push_back(num(100.0 * tuned_run.metrics.saturated_fraction, 2));
  r.push_back("—");
  r.push_back("—");
  table.rows.push_back(r);
  page.body << render_table(table);
  page.para("Up to the p0 where the command first reaches 12 V the rise time follows the linear loop; beyond it the "
            "command saturates and the rise time stops improving while the linear loop keeps getting faster (the "
            "linear loop itself levels off too, because the PID zero −ki/kp tends to −ωn/(2ζ) = −12.5 rad/s). "
            "Settling is slow for small p0: the integral zero −ki/kp ≈ −p0 leaves a long tail.");
  out = rows;
}

void section_root_locus(Page& page, const PlantModel& plant, const Tuned& tuned, const StepRun& tuned_run,
                        StepRun& out) {
  const auto design = motortune::design_standard(2.9, 0.31, 0.08);
  const PidGains gains = lab::lab_controller(plant, design.kp, design.ki, design.kd);
  const StepRun run = lab::run_step(plant, gains, "root locus");
  const StepRun linear = lab::run_step(lab::linear_plant(plant),
                                       lab::lab_controller(lab::linear_plant(plant), design.kp, design.ki, design.kd),
                                       "linear");
  const auto analysis = motortune::analyze_linear(plant, gains);
  page.heading("Root-locus design kp 2.9, Ti 0.31 s, Td 0.08 s");
  std::string poles;
  for (const auto& p : analysis.poles) {
    if (!poles.empty()) poles += ", ";
    poles += num(p.real(), 2);
    if (std::fabs(p.imag()) > 1e-9) poles += (p.imag() > 0 ? " + " : " − ") + num(std::fabs(p.imag()), 2) + "j";
  }
  page.para("Standard form kp(1 + 1/(Ti·s) + Td·s) → ki = kp/Ti = " + num(design.ki, 3) + ", kd = kp·Td = " +
            num(design.kd, 3) + ". Linear closed-loop poles: " + poles + " rad/s; sampled-loop phase margin " +
            num(analysis.sampled.phase_margin, 1) + "°.");
  Plot plot = step_plot("root-locus PID", 2.0);
  plot.series.push_back(angle_series(linear, "linear plant", 2.0, "#0072B2", true));
  plot.series.push_back(angle_series(run, "plant with friction", 2.0, "#D55E00"));
  plot.series.push_back(angle_series(tuned_run, tuned_label(tuned), 2.0, kTunedColor, true));
  plot.hlines.push_back({1.0, "reference 1 rad", "", true});
  page.body << figure(plot, "Root-locus PID on the linear plant and on the plant with friction; black dashed: the auto-tuned PID.");
  Table table;
  table.header = {"controller", "gains", "overshoot [%]", "rise [ms]", "settling [ms]", "e<sub>ss</sub> [rad]"};
  for (const auto* r : {&linear, &run, &tuned_run}) {
    auto cells = metric_cells(r->metrics);
    std::vector<std::string> row{r == &linear ? "root locus, linear plant"
                                              : (r == &run ? "root locus, with friction" : "auto-tuned"),
                                 gains_text(r->gains)};
    row.insert(row.end(), cells.begin(), cells.end());
    table.rows.push_back(row);
  }
  page.body << render_table(table);
  out = run;
}

void section_windup(Page& page, const PlantModel& plant, const PidGains& pid, lab::WindupResult& out) {
  PlantModel sticky = plant;
  sticky.static_friction = 0.6;
  const double step = 0.1;
  const double duration = 10.0;  // long enough for the second break-away of the stick–slip cycle
  const auto w = lab::windup(sticky, lab::lab_controller(sticky, pid.kp, pid.ki, pid.kd), step, duration);
  const auto w_lab = lab::windup(plant, lab::lab_controller(plant, pid.kp, pid.ki, pid.kd), 0.05, 2.0);
  const Tuned tuned = run_tune(sticky, lab::report_spec(step));
  const StepRun tuned_run = lab::run_step(sticky, tuned.result.gains, "tuned", step, duration);
  page.heading("Integral wind-up until the motor breaks free");
  page.para("PID ζ 0.6/ωn 15, p0 = 1 (" + gains_text(w.gains) + ") on a plant whose static friction exceeds the "
            "proportional drive: the lab plant with break-away friction raised to Vs = " +
            num(sticky.static_friction, 1) + " V (sliding friction still " + num(sticky.coulomb, 1) + " V) and a " +
            num(step, 2) + " rad step, so kp·e = " + num(w.gains.kp * step, 3) +
            " V &lt; Vs. Stuck, the error stays e = r and the derivative (on the measurement) is zero, so the command "
            "ramps as u(t) = kp·e + ki·e·t and the motor breaks free at t = (Vs − kp·e)/(ki·e).");
  Plot angle;
  angle.title = "angle: stuck, then break-away";
  angle.x_label = "time [s]";
  angle.y_label = "angle θ [rad]";
  angle.x_min = 0.0;
  angle.x_max = duration;
  angle.y_min = 0.0;
  angle.series.push_back({"PID p0 = 1", w.time, w.angle, "#0072B2", false});
  angle.series.push_back(angle_series(tuned_run, tuned_label(tuned), duration, kTunedColor, true));
  angle.hlines.push_back({step, "reference", "", true});
  angle.vlines.push_back({w.predicted_breakaway, "predicted break-away", "#CC79A7", true});
  page.body << figure(angle, "Measured angle (quantized: one count = " + num(1000.0 / sticky.counts_per_unit, 2) +
                                 " mrad); black dashed: the PID auto-tuned on this plant.");
  Plot voltage;
  voltage.title = "controller output and its integral term";
  voltage.x_label = "time [s]";
  voltage.y_label = "voltage [V]";
  voltage.x_min = 0.0;
  voltage.x_max = duration;
  voltage.series.push_back({"u (command)", w.time, w.input, "#0072B2", false, 1.6, true});
  voltage.series.push_back({"integral term I", w.time, w.integral, "#009E73", false, 1.6, true});
  voltage.series.push_back({"kp·e", w.time, w.proportional, "#E69F00", false, 1.6, true});
  voltage.hlines.push_back({sticky.static_friction, "Vs (break-away)", "#D55E00", true});
  voltage.hlines.push_back({-sticky.static_friction, "", "#D55E00", true});
  voltage.vlines.push_back({w.predicted_breakaway, "predicted break-away", "#CC79A7", true});
  voltage.vlines.push_back({w.measured_breakaway, "simulated break-away", "#000000", false});
  page.body << figure(voltage, "u = kp·e + I (+ the derivative term once it moves): the integral winds up until u "
                               "crosses Vs.");
  Table table;
  table.header = {"plant", "step [rad]", "kp·e [V]", "Vs [V]", "predicted t<sub>break</sub> [ms]",
                  "simulated t<sub>break</sub> [ms]", "u at break-away [V]"};
  for (const auto* r : {&w, &w_lab}) {
    table.rows.push_back({r == &w ? "Vs raised to 0.6 V" : "lab plant (Vs = 0.3 V)", num(r->step, 2),
                          num(r->gains.kp * r->step, 3), num(r->plant.static_friction, 2), ms(r->predicted_breakaway),
                          ms(r->measured_breakaway), num(r->command_at_breakaway, 4)});
  }
  page.body << render_table(table);
  std::string instants;
  for (const double t : w.breakaways) instants += (instants.empty() ? "" : ", ") + num(t, 3);
  page.para("Break-aways of the first row within the " + num(duration, 0) + " s record (a motor at rest starting "
            "to move): " + instants + " s.");
  page.para("The simulated break-away is the first sample instant whose held command exceeds Vs; it agrees with the "
            "prediction to within one sample (the discrete integral adds ki·Ts·e per sample from the first sample "
            "on). The lab plant itself shows the same wind-up for small steps (second row). After breaking free "
            "the sliding friction (" + num(sticky.coulomb, 1) +
            " V) is lower than the break-away level, so the motor lurches and can stick again — the stick–slip "
            "that makes integral action hunt on hardware: stuck again with a small error, the integral has to wind "
            "up (or down) once more, far more slowly, before the next lurch. The auto-tuned PID on this plant (" +
            escape(gains_text(tuned.result.gains)) + "; spec " + escape(tuned.spec_text) + ", " +
            (tuned.result.satisfied ? "met" : "NOT met") + ") avoids the wait with a proportional drive far above Vs.");
  out = w;
}

std::string compare_row(const std::string& what, const std::string& lab_value, const std::string& ours,
                        const std::string& note) {
  return "<tr><td>" + what + "</td><td>" + lab_value + "</td><td>" + ours + "</td><td>" + note + "</td></tr>";
}

void section_comparison(Page& page, const PlantModel& plant, const lab::PoleDesignRow& fast,
                        const StepRun& on_error, const Tuned& tuned) {
  page.heading("Comparison with the lab report");
  const auto slow_pd = motortune::design_pd(plant.K, plant.tau, 0.8, 10.0);
  const auto fast_pd = motortune::design_pd(plant.K, plant.tau, 0.6, 15.0);
  const auto pid1 = motortune::design_pid(plant.K, plant.tau, 0.6, 15.0, 1.0);
  const auto pid2 = motortune::design_pid(plant.K, plant.tau, 0.6, 15.0, 2.0);
  const auto rl = motortune::design_standard(2.9, 0.31, 0.08);
  std::ostringstream t;
  t << "<table class=\"text\"><thead><tr><th>quantity</th><th>lab report</th><th>this simulation (computed)</th><th>note</th></tr></thead><tbody>";
  t << compare_row("PD ζ 0.8/ωn 10: kp, kd", num(kLabPdSlowKp, 3) + ", " + num(kLabPdSlowKd, 4),
                   num(slow_pd.kp, 4) + ", " + num(slow_pd.kd, 4), "design_pd, same K, τ");
  t << compare_row("PD ζ 0.6/ωn 15: kp, kd", num(kLabPdFastKp, 3) + ", " + num(kLabPdFastKd, 3),
                   num(fast_pd.kp, 4) + ", " + num(fast_pd.kd, 4), "");
  t << compare_row("PID p0 = 1: kp, ki, kd", num(kLabPid1Kp, 3) + ", " + num(kLabPid1Ki, 3) + ", " + num(kLabPid1Kd, 4),
                   num(pid1.kp, 4) + ", " + num(pid1.ki, 4) + ", " + num(pid1.kd, 4), "design_pid");
  t << compare_row("PID p0 = 2: kp, ki, kd", num(kLabPid2Kp, 3) + ", " + num(kLabPid2Ki, 3) + ", " + num(kLabPid2Kd, 4),
                   num(pid2.kp, 4) + ", " + num(pid2.ki, 4) + ", " + num(pid2.kd, 4), "");
  t << compare_row("root locus: ki, kd", num(kLabRootLocusKi, 3) + ", " + num(kLabRootLocusKd, 3),
                   num(rl.ki, 4) + ", " + num(rl.kd, 4), "design_standard(2.9, 0.31, 0.08)");
  t << compare_row("PD ζ 0.6/ωn 15: overshoot", num(kHardwareOvershoot, 1) + " % (hardware)",
                   num(fast.nonlinear.metrics.overshoot_percent, 1) + " % with friction; " +
                       num(fast.linear.metrics.overshoot_percent, 1) + " % linear; theory " +
                       num(fast.theory.overshoot_percent, 1) + " %; D on error " +
                       num(on_error.metrics.overshoot_percent, 1) + " %",
                   "see the sensitivity table below");
  t << compare_row("PD ζ 0.6/ωn 15: rise time", ms(kHardwareRiseTime) + " ms (hardware)",
                   ms(fast.nonlinear.metrics.rise_time) + " ms with friction; " + ms(fast.linear.metrics.rise_time) +
                       " ms linear; theory " + ms(fast.theory.rise_time_10_90) + " ms (10→90 %), " +
                       ms(fast.theory.rise_time_0_100) + " ms (0→100 %); D on error " +
                       ms(on_error.metrics.rise_time) + " ms",
                   "stepinfo 10→90 %");
  t << compare_row("auto-tuned on the lab plant", "—",
                   gains_text(tuned.result.gains) + ": overshoot " + num(tuned.result.metrics.overshoot_percent, 1) +
                       " %, rise " + ms(tuned.result.metrics.rise_time) + " ms, settling " +
                       ms(tuned.result.metrics.settling_time) + " ms",
                   escape(tuned.spec_text));
  t << "</tbody></table>\n";
  page.body << t.str();

  // What the simulation would need to approach the hardware figure: a few unmodelled effects, one at a time.
  page.para("Sensitivity of PD ζ 0.6/ωn 15 to effects the plant model leaves out (each row is a simulation of this "
            "run; none is fitted to the hardware figure):");
  struct Variant {
    std::string name;
    double delay;         // input delay [s]
    double tau_factor;    // τ of the "true" plant relative to the lab's estimate [-]
    double friction;      // Vc = Vs [V]; NaN = the model's
    bool on_error;        // derivative on the error (reference stepped one sample after the start)
    bool combined = false;  // several effects at once
  };
  const double keep = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Variant> variants{{"plant with friction (as above)", 0.0, 1.0, keep, false},
                                      {"+ derivative on the error (one-sample kick)", 0.0, 1.0, keep, true},
                                      {"+ 5 ms input delay", 0.005, 1.0, keep, false},
                                      {"+ 20 ms input delay", 0.020, 1.0, keep, false},
                                      {"true τ 2× the estimate", 0.0, 2.0, keep, false},
                                      {"friction 0.1 V instead of 0.3 V", 0.0, 1.0, 0.1, false},
                                      {"no friction", 0.0, 1.0, 0.0, false},
                                      {"no friction + 10 ms delay", 0.010, 1.0, 0.0, false, true},
                                      {"no friction + 20 ms delay + τ 1.5×", 0.020, 1.5, 0.0, false, true}};
  Table table;
  table.header = {"variant", "overshoot [%]", "rise [ms]", "settling [ms]", "e<sub>ss</sub> [rad]"};
  double largest_single = 0.0, largest_combined = 0.0;
  for (const auto& v : variants) {
    PlantModel p = plant;
    p.delay = v.delay;
    p.tau *= v.tau_factor;
    if (!std::isnan(v.friction)) p.coulomb = p.static_friction = v.friction;
    PidGains g = lab::lab_controller(p, fast_pd.kp, 0.0, fast_pd.kd);
    if (v.on_error) g.derivative_on = motortune::DerivativeOn::kError;
    const StepRun run = lab::run_step(p, g, v.name, 1.0, 3.0, {}, v.on_error ? lab::kSampleTime : 0.0);
    double& largest = v.combined ? largest_combined : largest_single;
    largest = std::max(largest, run.metrics.overshoot_percent);
    auto cells = metric_cells(run.metrics);
    std::vector<std::string> row{v.name};
    row.insert(row.end(), cells.begin(), cells.end());
    table.rows.push_back(row);
  }
  PlantModel delayed = plant;
  delayed.delay = 0.005;
  const StepRun tuned_delayed = lab::run_step(delayed, tuned.result.gains, "tuned + 5 ms");
  auto cells = metric_cells(tuned_delayed.metrics);
  std::vector<std::string> row{"auto-tuned PID, + 5 ms input delay"};
  row.insert(row.end(), cells.begin(), cells.end());
  table.rows.push_back(row);
  page.body << render_table(table);
  page.body << "<p>Why simulation and hardware differ. The simulated figures are those of the model in "
               "<code>datasets/lab_plant.model.json</code> driven by the exact discrete controller; the hardware "
               "differs from that model in ways it does not contain:</p><ul>"
               "<li>unmodelled delay and dynamics — motor inductance (electrical time constant), the driver's dead "
               "time and PWM, the sample-and-compute latency — add phase lag at the crossover and raise overshoot "
               "(the delay rows above);</li>"
               "<li>how the firmware differentiates: derivative on the error (u = kp·e + kd·ė) kicks at the step; in "
               "continuous time that is the zero at −kp/kd which the pole-placement formulas (derived for the loop "
               "τs² + (1 + K·kd)s + K·kp) leave out, but at 1 ms sampling and 12 V it lasts one sample and hardly "
               "matters (second row);</li>"
               "<li>quantization — a 1024-count encoder resolves 6.1 mrad; differentiated every 1 ms one count is "
               "6.1 rad/s, which makes the derivative term noisy on hardware;</li>"
               "<li>friction that is not pure Coulomb — static/break-away friction above the sliding level, "
               "Stribeck and viscous effects, position-dependent cogging. In this model 0.3 V of Coulomb friction "
               "brakes the approach so much that the designed 9.5 % overshoot disappears; the overshoot returns as "
               "the friction shrinks;</li>"
               "<li>gear backlash — the encoder on the motor shaft or the load sees a dead zone the model has not;</li>"
               "<li>the lab's estimate of K and τ — the gains were placed with the identified values; an error in "
               "them moves the real poles away from the designed ζ and ωn.</li></ul>"
               "<p>Our simulated overshoot with friction is " +
                   num(fast.nonlinear.metrics.overshoot_percent, 1) +
                   " % against 31.8 % measured. One effect at a time, the variants above reach at most " +
                   num(largest_single, 1) + " %; only several together (no friction, long delay, a slower τ) come "
                   "near the measurement (" + num(largest_combined, 1) + " %). The model as identified does not "
                   "reproduce the hardware overshoot, and the rows show directions, not a fit. One more candidate is the "
                   "definition: stepinfo measures overshoot from the final value, and a response that stops short "
                   "in the dead band has a smaller final value, which inflates the percentage; whether the lab "
                   "measured from the final value or from the reference is not stated.</p>\n";
}

int run(int argc, char** argv) {
  std::string model_path = std::string(MOTORTUNE_SOURCE_DIR) + "/datasets/lab_plant.model.json";
  std::string output_path = "out/lab_report/index.html";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "--model" || arg == "--output") && i + 1 < argc) {
      (arg == "--model" ? model_path : output_path) = argv[++i];
    } else if (arg == "-h" || arg == "--help") {
      std::cout << "usage: lab_report [--model MODEL.json] [--output index.html]\n";
      return 0;
    } else {
      std::cerr << "lab_report: unknown argument '" << arg << "' (try --help)\n";
      return 2;
    }
  }
  const PlantModel plant = motortune::io::read_model_file(model_path).plant;

  const Tuned tuned = run_tune(plant, lab::report_spec(1.0));
  const StepRun tuned_run = lab::run_step(plant, tuned.result.gains, "auto-tuned");
  motortune::TuneSpec disturbance_spec = lab::report_spec(1.0);
  disturbance_spec.disturbance_time = 3.0;
  disturbance_spec.disturbance_amplitude = -1.5;
  disturbance_spec.max_recovery_time = 0.3;
  const Tuned tuned_disturbance = run_tune(plant, disturbance_spec);

  Page page;
  section_kp_alone(page, plant, tuned, tuned_run);
  section_kd(page, plant, tuned, tuned_run);
  lab::PoleDesignRow fast;
  StepRun on_error;
  section_pd(page, plant, tuned, tuned_run, fast, on_error);
  lab::DisturbanceResult disturbance;
  section_disturbance(page, plant, tuned_disturbance, disturbance);
  std::vector<lab::P0Row> p0_rows;
  section_p0(page, plant, tuned, tuned_run, p0_rows);
  StepRun root_locus;
  section_root_locus(page, plant, tuned, tuned_run, root_locus);
  lab::WindupResult windup;
  const auto pid1 = motortune::design_pid(plant.K, plant.tau, 0.6, 15.0, 1.0);
  section_windup(page, plant, pid1, windup);
  section_comparison(page, plant, fast, on_error, tuned);

  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
          "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
          "<title>Lab report experiments, re-run in simulation</title><style>"
          "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}"
          "h1{font-size:1.6em}h2{font-size:1.25em;margin-top:2.2em;border-bottom:1px solid #ccc}"
          "table{border-collapse:collapse;margin:0.8em 0;font-size:0.88em}"
          "th,td{border:1px solid #ccc;padding:3px 7px;text-align:right;vertical-align:top}"
          "th{background:#f2f2f2}table.text td,table.text th{text-align:left}td:first-child,th:first-child{text-align:left}"
          "caption{text-align:left;font-weight:bold;padding:4px 0}"
          "figure{margin:1em 0}figcaption{font-size:0.88em;color:#555}code{font-size:0.95em}"
          "</style></head><body>\n";
  html << "<h1>Lab report experiments, re-run in simulation</h1>\n";
  html << "<p>Every experiment of the lab report, on the lab's plant <em>with friction</em>, computed by "
          "<code>experiments/lab_report/run.sh</code> (program <code>lab_report</code>). Nothing on this page is "
          "copied from the lab report except where a column says “lab report”.</p>\n";
  Table plant_table;
  plant_table.caption = "Plant (" + escape(model_path.substr(model_path.find_last_of('/') + 1)) + ") and controller";
  plant_table.header = {"K [rad/(V·s)]", "τ [s]", "Coulomb Vc [V]", "static Vs [V]", "u<sub>max</sub> [V]",
                        "encoder [counts/rev]", "delay [s]", "Ts [ms]"};
  plant_table.rows.push_back({num(plant.K, 3), num(plant.tau, 3), num(plant.coulomb, 2), num(plant.static_friction, 2),
                              num(plant.u_max, 1), num(plant.counts_per_unit * 2.0 * 3.14159265358979, 0),
                              num(plant.delay, 3), num(lab::kSampleTime * 1000.0, 0)});
  html << render_table(plant_table);
  html << "<p>Controller: the discrete PID of <code>pid.hpp</code> as it runs on the microcontroller — parallel gains, "
          "1 ms sampling, derivative on the measured angle (no kick) unless stated, no derivative filter, output "
          "clamped to 12 V with clamping anti-windup. Step figures follow MATLAB <code>stepinfo</code>: 10→90 % "
          "rise time, overshoot relative to the final value, 2 % settling time, e<sub>ss</sub> = r − y<sub>final</sub> "
          "(mean of the last 5 % of a 3 s record). “Linear plant”: the same K, τ and controller without friction, "
          "saturation or quantization — the plant of the lab's theory.</p>\n";
  html << "<p><strong>Auto-tuned controller</strong> (black dashed in every plot): <code>motortune::tune</code> on the "
          "same plant with the spec <em>" << escape(tuned.spec_text) << "</em> → " << gains_text(tuned.result.gains)
       << " (" << (tuned.result.satisfied ? "spec met" : "spec NOT met") << ", " << tuned.result.evaluations
       << " evaluations). It exploits the model fully: a very large kp and kd are harmless on this model, which has "
          "no delay, no inductance and no encoder noise beyond quantization (see the last table for the same "
          "controller with 5 ms of delay).</p>\n";
  html << page.body.str();
  html << "</body></html>\n";

  const std::filesystem::path out_path(output_path);
  if (out_path.has_parent_path()) std::filesystem::create_directories(out_path.parent_path());
  std::ofstream file(out_path);
  file << html.str();
  if (!file) {
    std::cerr << "lab_report: cannot write " << output_path << "\n";
    return 1;
  }
  std::cout << "wrote " << output_path << "\n"
            << "tuned: " << gains_text(tuned.result.gains) << (tuned.result.satisfied ? " (spec met)" : " (spec NOT met)")
            << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "lab_report: " << e.what() << "\n";
    return 1;
  }
}
