// hardware_check — would these gains survive a real motor? (see README.md)
//
//   hardware_check make-log OUT.csv [--seed S]
//   hardware_check check GAINS.json [--json OUT.json] [--seed S]
//                        [--spec-overshoot PCT] [--spec-settling S] [--spec-sse RAD]
//   hardware_check selftest
//
// Exit codes: 0 every check passes, 1 a check fails (or a file cannot be written), 2 bad input.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gains_file.hpp"
#include "hardware_sim.hpp"

namespace hwcheck {
namespace {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

constexpr const char* kUsage =
    "usage:\n"
    "  hardware_check make-log OUT.csv [--seed S]\n"
    "      open-loop voltage staircase of the lab motor with hardware effects (time,voltage,angle; 1 kHz)\n"
    "  hardware_check check GAINS.json [--json OUT.json] [--seed S]\n"
    "                       [--spec-overshoot PCT] [--spec-settling S] [--spec-sse RAD]\n"
    "      runs the gains on hardware-like motor variants; exit 0 = every check passes, 1 = a check fails\n"
    "      (defaults: overshoot 3 % (+2 points of slack), settling 0.3 s, sse 1 % of the step)\n"
    "  hardware_check selftest\n"
    "      sanity checks of the simulator itself (closed-form responses, sticking)\n"
    "exit codes: 0 pass, 1 fail or cannot write, 2 bad input\n";

std::string fmt(const char* f, double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, f, x);
  return buffer;
}

double parse_number(const std::string& option, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(x))
    throw UsageError(option + ": not a finite number: '" + text + "'");
  return x;
}

std::uint64_t parse_seed(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long x = std::strtoull(text.c_str(), &end, 10);
  if (text.empty() || text[0] == '-' || end != text.c_str() + text.size() || errno == ERANGE)
    throw UsageError("--seed: not a non-negative integer: '" + text + "'");
  return x;
}

/// Writes `text` to `path` through a temporary file renamed into place.
void write_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot write");
    out << text;
    out.close();
    if (!out) {
      std::remove(tmp.c_str());
      throw std::runtime_error(path + ": cannot write");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write (rename failed)");
  }
}

// ---------------------------------------------------------------------------------------------------
// The motors

MotorParams lab_motor() {
  MotorParams m;
  m.K = 4.9;
  m.tau = 0.085;
  m.coulomb = 0.3;
  m.static_friction = 0.4;
  m.offset = 0.0;
  m.lag = 0.001;
  m.u_max = 12.0;
  return m;
}

struct Variant {
  std::string name;
  LoopSetup setup;
  bool step_checked;
};

std::vector<Variant> variants(std::uint64_t seed) {
  LoopSetup nominal;
  nominal.motor = lab_motor();
  nominal.sensor.noise = 1e-3;
  nominal.sensor.counts_per_rev = 4096;
  nominal.delay_samples = 1;
  std::vector<Variant> v;
  auto add = [&](const std::string& name, LoopSetup s, bool step) {
    s.sensor.seed = seed * 1000 + v.size() + 1;
    v.push_back({name, s, step});
  };
  add("nominal-hw", nominal, true);
  LoopSetup s = nominal;
  s.motor.K *= 0.8;
  add("K x0.8", s, true);
  s = nominal;
  s.motor.K *= 1.2;
  add("K x1.2", s, true);
  s = nominal;
  s.motor.tau *= 0.8;
  add("tau x0.8", s, true);
  s = nominal;
  s.motor.tau *= 1.2;
  add("tau x1.2", s, true);
  s = nominal;
  s.sensor.counts_per_rev = 1024;
  s.sensor.noise = 0.2e-3;
  add("encoder-1024", s, false);
  return v;
}

// ---------------------------------------------------------------------------------------------------
// make-log

int make_log(const std::vector<std::string>& args) {
  std::string out;
  std::uint64_t seed = 1;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--seed") {
      if (i + 1 >= args.size()) throw UsageError("--seed needs a value");
      seed = parse_seed(args[++i]);
    } else if (!args[i].empty() && args[i][0] == '-') {
      throw UsageError("make-log: unknown option '" + args[i] + "'");
    } else if (out.empty()) {
      out = args[i];
    } else {
      throw UsageError("make-log: one output file only (got '" + args[i] + "')");
    }
  }
  if (out.empty()) throw UsageError("make-log: the output CSV is required");

  // Levels [V] and holds [s]: big steps both ways, and small levels from rest that stay below the
  // 0.4 V break-away (0.35, −0.35) or just above it (0.7, −0.7), and 0.2 V below Coulomb (stops).
  struct Level {
    double volts, hold;
  };
  const Level levels[] = {{0, 0.5},   {2, 0.6},    {4, 0.5},     {-3, 0.6},  {6, 0.5},
                          {-6, 0.5},  {1.5, 0.6},  {-1.5, 0.6},  {0, 0.5},   {0.35, 0.5},
                          {0.7, 0.6}, {0.2, 0.5},  {-0.35, 0.5}, {-0.7, 0.5}, {9, 0.5}};
  std::vector<double> edges;
  double total = 0.0;
  for (const Level& l : levels) {
    total += l.hold;
    edges.push_back(total);
  }
  auto voltage = [&](double t) {
    for (std::size_t i = 0; i < edges.size(); ++i)
      if (t < edges[i] - 1e-9) return levels[i].volts;
    return levels[std::size(levels) - 1].volts;
  };
  LoopSetup setup;
  setup.motor = lab_motor();
  setup.sensor.noise = 1e-3;
  setup.sensor.counts_per_rev = 4096;
  setup.sensor.seed = seed;
  setup.delay_samples = 0;  // open loop: a computation delay is only a time shift
  const double Ts = 0.001;
  const Trace tr = run_open_loop(setup, Ts, voltage, total - Ts);
  std::string text = "time,voltage,angle\n";
  text.reserve(tr.t.size() * 32);
  char line[96];
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    std::snprintf(line, sizeof line, "%.3f,%.6g,%.9f\n", tr.t[k], tr.u[k], tr.y[k]);
    text += line;
  }
  write_file(out, text);
  std::cout << "wrote " << out << ": " << tr.t.size() << " samples at 1 kHz, " << fmt("%.1f", total)
            << " s; lab motor K 4.9 rad/(V s), tau 0.085 s, Coulomb 0.3 V, static 0.4 V, actuator lag 1 ms,\n"
            << "  12 V supply, noise 1 mrad, 4096-count ADC (quantum " << fmt("%.6g", 2 * kPi / 4096)
            << " rad), seed " << seed << "; " << tr.stick_events << " stick and " << tr.breakaway_events
            << " break-away events\n";
  return 0;
}

// ---------------------------------------------------------------------------------------------------
// check

struct Check {
  std::string group, variant, figure, unit;
  double value, limit;
  bool strict;  // value < limit (otherwise ≤)
  bool pass;
};

nlohmann::json finite_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

int check(const std::vector<std::string>& args) {
  std::string gains_path, json_path;
  std::uint64_t seed = 1;
  double spec_overshoot = std::nan(""), spec_settling = std::nan(""), spec_sse = std::nan("");
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
      return args[++i];
    };
    if (a == "--json") json_path = value();
    else if (a == "--seed") seed = parse_seed(value());
    else if (a == "--spec-overshoot") spec_overshoot = parse_number(a, value());
    else if (a == "--spec-settling") spec_settling = parse_number(a, value());
    else if (a == "--spec-sse") spec_sse = parse_number(a, value());
    else if (!a.empty() && a[0] == '-') throw UsageError("check: unknown option '" + a + "'");
    else if (gains_path.empty()) gains_path = a;
    else throw UsageError("check: one gains file only (got '" + a + "')");
  }
  if (gains_path.empty()) throw UsageError("check: the gains.json file is required");
  if (!std::isnan(spec_overshoot) && spec_overshoot < 0.0) throw UsageError("--spec-overshoot must be >= 0");
  if (!std::isnan(spec_settling) && !(spec_settling > 0.0)) throw UsageError("--spec-settling must be > 0");
  if (!std::isnan(spec_sse) && spec_sse < 0.0) throw UsageError("--spec-sse must be >= 0");

  const GainsFile gf = read_gains_file(gains_path);
  const Gains& g = gf.gains;
  const double A = gf.step;
  if (std::isnan(spec_overshoot)) spec_overshoot = 3.0;
  if (std::isnan(spec_settling)) spec_settling = 0.3;
  if (std::isnan(spec_sse)) spec_sse = 0.01 * std::fabs(A);
  const double overshoot_limit = spec_overshoot + 2.0;
  const double rails = std::min(g.u_max, 12.0);  // the controller's limit, or the supply's

  std::cout << "hardware_check: " << gains_path << "\n"
            << "  gains   kp " << fmt("%.6g", g.kp) << "  ki " << fmt("%.6g", g.ki) << "  kd " << fmt("%.6g", g.kd)
            << "  Tf " << fmt("%.6g", g.Tf) << " s  Ts " << fmt("%.6g", g.Ts) << " s  u_max "
            << (std::isfinite(g.u_max) ? fmt("%.6g", g.u_max) + " V" : std::string("none")) << "  anti-windup "
            << to_string(g.anti_windup) << "  b " << fmt("%.4g", g.setpoint_weight) << "  D on "
            << to_string(g.derivative_on) << "\n"
            << "  noise gain kp + kd/(Tf+Ts) = " << fmt("%.4g", g.kp + g.kd / (g.Tf + g.Ts))
            << " V/rad: one 4096-count step (" << fmt("%.3g", 2e3 * kPi / 4096) << " mrad) moves u by "
            << fmt("%.3g", (g.kp + g.kd / (g.Tf + g.Ts)) * 2 * kPi / 4096) << " V\n"
            << "  step " << fmt("%.6g", A) << " rad (" << (gf.step_recorded ? "recorded in the gains file" : "default")
            << "); spec overshoot " << fmt("%.4g", spec_overshoot) << " % (+2 points), settling "
            << fmt("%.4g", spec_settling) << " s, |sse| " << fmt("%.4g", spec_sse) << " rad";
  if (std::isfinite(gf.spec_overshoot) || std::isfinite(gf.spec_settling))
    std::cout << " (tuned for overshoot " << (std::isfinite(gf.spec_overshoot) ? fmt("%.4g", gf.spec_overshoot) : "-")
              << " %, settling " << (std::isfinite(gf.spec_settling) ? fmt("%.4g", gf.spec_settling) : "-") << " s)";
  std::cout << "\n  plants: K 4.9 rad/(V s), tau 0.085 s, Coulomb 0.3 V, static 0.4 V, lag 1 ms, supply 12 V, "
               "1-sample computation delay;\n  sensor 1 mrad noise + 4096 counts/rev (encoder-1024: 0.2 mrad + "
               "1024 counts/rev)\n\n";

  std::vector<Check> checks;
  auto add = [&](const std::string& group, const std::string& variant, const std::string& figure,
                 const std::string& unit, double value, double limit, bool strict = false) {
    const bool pass = std::isfinite(value) && (strict ? value < limit : value <= limit);
    checks.push_back({group, variant, figure, unit, value, limit, strict, pass});
  };
  nlohmann::json variant_json = nlohmann::json::array();

  const double step_duration = std::max(3.0, 10.0 * spec_settling);
  const double hold = 5.0;
  const std::size_t n_step = static_cast<std::size_t>(std::llround(step_duration / g.Ts)) + 1;
  for (const Variant& v : variants(seed)) {
    const Trace tr = run_closed_loop(v.setup, g, [A](double) { return A; }, step_duration + hold);
    nlohmann::json vj = {{"name", v.name},
                         {"K", v.setup.motor.K},
                         {"tau", v.setup.motor.tau},
                         {"coulomb", v.setup.motor.coulomb},
                         {"static", v.setup.motor.static_friction},
                         {"lag", v.setup.motor.lag},
                         {"supply", v.setup.motor.u_max},
                         {"delay_samples", v.setup.delay_samples},
                         {"noise", v.setup.sensor.noise},
                         {"counts_per_rev", v.setup.sensor.counts_per_rev},
                         {"seed", v.setup.sensor.seed}};
    if (v.step_checked) {
      const StepFigures f = step_figures(tr.t, tr.theta, A, 0, n_step);
      add("step", v.name, "overshoot", "%", f.overshoot_percent, overshoot_limit);
      add("step", v.name, "settling time (2 %)", "s", f.settling_time, spec_settling);
      add("step", v.name, "|steady-state error|", "rad", std::fabs(f.steady_state_error), spec_sse);
      vj["step"] = {{"overshoot_percent", finite_or_null(f.overshoot_percent)},
                    {"settling_time", finite_or_null(f.settling_time)},
                    {"steady_state_error", finite_or_null(f.steady_state_error)},
                    {"final_value", f.y_final},
                    {"peak", f.peak}};
    }
    const StandstillFigures s = standstill_figures(tr, n_step, tr.t.size(), rails, 1e-3);
    add("standstill", v.name, "voltage std", "V", s.u_std, 0.5);
    add("standstill", v.name, "total variation", "V/s", s.total_variation_rate, 1000.0);
    add("standstill", v.name, "samples at the rails", "%", 100.0 * s.rail_fraction, 1.0);
    add("standstill", v.name, "shaft reversals >= 1 mrad", "", s.reversals, 2.0, true);
    vj["standstill"] = {{"window", {tr.t[n_step], tr.t.back()}},
                        {"u_mean", s.u_mean},
                        {"u_std", s.u_std},
                        {"total_variation_rate", s.total_variation_rate},
                        {"rail_fraction", s.rail_fraction},
                        {"reversals", s.reversals},
                        {"theta_span", s.theta_span},
                        {"stick_events", tr.stick_events},
                        {"breakaway_events", tr.breakaway_events}};
    if (v.name == "encoder-1024") {
      // Moving: a 2 rad/s ramp from rest; the voltage after 0.5 s of transient, over 2.5 s.
      const double speed = 2.0;
      const Trace m = run_closed_loop(v.setup, g, [speed](double t) { return speed * t; }, 3.0);
      const std::size_t b = static_cast<std::size_t>(std::llround(0.5 / g.Ts));
      double about_mean = 0.0, about_trend = 0.0;
      std_about_mean_and_trend(m.t, m.u, b, m.t.size(), about_mean, about_trend);
      double lag_sum = 0.0;
      for (std::size_t i = b; i < m.t.size(); ++i) lag_sum += m.r[i] - m.theta[i];
      add("moving 2 rad/s", v.name, "voltage std (detrended)", "V", about_trend, 1.0);
      vj["moving"] = {{"speed", speed},
                      {"window", {m.t[b], m.t.back()}},
                      {"u_std_about_mean", about_mean},
                      {"u_std_about_trend", about_trend},
                      {"mean_tracking_error", lag_sum / static_cast<double>(m.t.size() - b)}};
      std::cout << "  (moving: voltage std about its mean " << fmt("%.4g", about_mean) << " V, mean tracking error "
                << fmt("%.4g", lag_sum / static_cast<double>(m.t.size() - b)) << " rad)\n";
    }
    variant_json.push_back(vj);
  }

  std::printf("\n%-15s %-13s %-27s %12s %14s  %s\n", "check", "variant", "figure", "value", "limit", "result");
  int passed = 0;
  for (const Check& c : checks) {
    const std::string value = std::isfinite(c.value) ? fmt("%.4g", c.value) : std::string("never");
    const std::string limit = std::string(c.strict ? "< " : "<= ") + fmt("%.4g", c.limit);
    std::printf("%-15s %-13s %-27s %12s %14s  %s\n", c.group.c_str(), c.variant.c_str(),
                (c.figure + (c.unit.empty() ? "" : " [" + c.unit + "]")).c_str(), value.c_str(), limit.c_str(),
                c.pass ? "pass" : "FAIL");
    passed += c.pass ? 1 : 0;
  }
  const bool all = passed == static_cast<int>(checks.size());
  std::printf("\nTOTAL: %d/%zu checks pass: %s\n", passed, checks.size(),
              all ? "PASS (the gains survive the hardware-like motors)" : "FAIL");

  if (!json_path.empty()) {
    nlohmann::json j;
    j["format"] = "hardware_check/1";
    j["gains_file"] = gains_path;
    j["gains"] = {{"kp", g.kp},
                  {"ki", g.ki},
                  {"kd", g.kd},
                  {"Tf", g.Tf},
                  {"Ts", g.Ts},
                  {"u_max", finite_or_null(g.u_max)},
                  {"anti_windup", to_string(g.anti_windup)},
                  {"setpoint_weight", g.setpoint_weight},
                  {"derivative_on", to_string(g.derivative_on)},
                  {"tracking_time", g.tracking_time}};
    j["step"] = A;
    j["spec"] = {{"max_overshoot", spec_overshoot},
                 {"overshoot_slack", 2.0},
                 {"max_settling_time", spec_settling},
                 {"max_steady_state_error", spec_sse}};
    j["variants"] = variant_json;
    nlohmann::json cj = nlohmann::json::array();
    for (const Check& c : checks)
      cj.push_back({{"check", c.group},
                    {"variant", c.variant},
                    {"figure", c.figure},
                    {"unit", c.unit},
                    {"value", finite_or_null(c.value)},
                    {"limit", c.limit},
                    {"comparison", c.strict ? "<" : "<="},
                    {"pass", c.pass}});
    j["checks"] = cj;
    j["passed"] = passed;
    j["total"] = checks.size();
    j["pass"] = all;
    write_file(json_path, j.dump(2) + "\n");
    std::cout << "wrote " << json_path << "\n";
  }
  return all ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------------
// selftest

int selftest() {
  int failures = 0;
  auto report = [&](const std::string& what, double value, double limit, const std::string& unit) {
    const bool ok = std::fabs(value) <= limit;
    failures += ok ? 0 : 1;
    std::printf("  %-66s %12.4g %-8s (<= %.3g)  %s\n", what.c_str(), value, unit.c_str(), limit, ok ? "ok" : "FAIL");
  };
  const double K = 4.9, tau = 0.085;

  std::cout << "1. Linear loop (no friction, lag, noise, delay): PD step vs the closed-form second-order response\n";
  struct Design {
    double zeta, wn;
  };
  for (const Design d : {Design{0.8, 10.0}, Design{0.6, 15.0}}) {
    const double kp = tau * d.wn * d.wn / K, kd = (2.0 * d.zeta * d.wn * tau - 1.0) / K;
    for (const double Ts : {1e-3, 1e-4}) {
      LoopSetup s;
      s.motor.K = K;
      s.motor.tau = tau;
      Gains g;
      g.kp = kp;
      g.kd = kd;
      g.Ts = Ts;
      const Trace tr = run_closed_loop(s, g, [](double) { return 1.0; }, 2.0);
      const double wd = d.wn * std::sqrt(1.0 - d.zeta * d.zeta);
      double max_error = 0.0;
      for (std::size_t k = 0; k < tr.t.size(); ++k) {
        const double t = tr.t[k];
        const double exact =
            1.0 - std::exp(-d.zeta * d.wn * t) * (std::cos(wd * t) + d.zeta / std::sqrt(1 - d.zeta * d.zeta) * std::sin(wd * t));
        max_error = std::max(max_error, std::fabs(tr.theta[k] - exact));
      }
      const StepFigures f = step_figures(tr.t, tr.theta, 1.0, 0, tr.t.size());
      const double os_exact = 100.0 * std::exp(-kPi * d.zeta / std::sqrt(1 - d.zeta * d.zeta));
      std::printf("   zeta %.1f wn %g: kp %.5g kd %.5g, Ts %g s: overshoot %.3f %% (exact %.3f %%)\n", d.zeta, d.wn, kp,
                  kd, Ts, f.overshoot_percent, os_exact);
      report("   max |theta - closed form| over 2 s", max_error, Ts == 1e-3 ? 5e-3 : 5e-4, "rad");
    }
  }

  std::cout << "2. Open loop from rest, exact solution K(u - Vc)(t - tau(1 - e^{-t/tau})) (no lag)\n";
  {
    LoopSetup s;
    s.motor = lab_motor();
    s.motor.lag = 0.0;
    const Trace tr = run_open_loop(s, 1e-3, [](double) { return 2.0; }, 1.0);
    double max_error = 0.0;
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      const double t = tr.t[k];
      max_error = std::max(max_error, std::fabs(tr.theta[k] - K * (2.0 - 0.3) * (t - tau * (1 - std::exp(-t / tau)))));
    }
    report("   2 V with Coulomb 0.3 V: max |theta - exact| over 1 s", max_error, 1e-9, "rad");
  }
  {
    // With the 1 ms lag: a reference by RK4 at 0.1 µs (the lag makes the drive continuous).
    LoopSetup s;
    s.motor = lab_motor();
    const Trace tr = run_open_loop(s, 1e-3, [](double) { return 2.0; }, 0.2);
    double th = 0, om = 0, v = 0;
    const double h = 1e-7;
    double max_error = 0.0;
    std::size_t k = 1;
    auto f = [&](double w, double vm, double& dth, double& dom, double& dv) {
      dth = w;
      dom = (K * (vm - 0.3) - w) / tau;  // sliding forward once broken away (t > break-away instant)
      dv = (2.0 - vm) / 0.001;
    };
    bool moving = false;
    for (long i = 1; i <= 2000000; ++i) {
      if (!moving) {  // stuck until the lagging drive exceeds 0.4 V
        v = 2.0 + (v - 2.0) * std::exp(-h / 0.001);
        if (v > 0.4) moving = true;
      } else {
        double a1, b1, c1, a2, b2, c2, a3, b3, c3, a4, b4, c4;
        f(om, v, a1, b1, c1);
        f(om + 0.5 * h * b1, v + 0.5 * h * c1, a2, b2, c2);
        f(om + 0.5 * h * b2, v + 0.5 * h * c2, a3, b3, c3);
        f(om + h * b3, v + h * c3, a4, b4, c4);
        th += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
        om += h / 6 * (b1 + 2 * b2 + 2 * b3 + b4);
        v += h / 6 * (c1 + 2 * c2 + 2 * c3 + c4);
      }
      if (i % 10000 == 0 && k < tr.t.size()) max_error = std::max(max_error, std::fabs(tr.theta[k++] - th));
    }
    report("   2 V through the 1 ms lag, static 0.4 V: max |theta - RK4 at 0.1 us|", max_error, 1e-6, "rad");
  }

  std::cout << "3. Sticking (Coulomb 0.3 V, static 0.4 V, lag 1 ms)\n";
  {
    LoopSetup s;
    s.motor = lab_motor();
    const Trace tr = run_open_loop(s, 1e-3, [](double) { return 0.35; }, 2.0);
    double max_abs = 0.0;
    for (double x : tr.theta) max_abs = std::max(max_abs, std::fabs(x));
    report("   0.35 V from rest for 2 s: max |theta| (must be exactly 0)", max_abs, 0.0, "rad");
    report("   0.35 V from rest: break-away events", static_cast<double>(tr.breakaway_events), 0.0, "");
    Motor m(s.motor);
    m.advance(0.45, 2.0);
    std::printf("   0.45 V from rest: speed after 2 s %.6f rad/s (K(0.45 - 0.3) = %.6f)\n", m.speed(), K * 0.15);
    report("   0.45 V from rest: |speed - K(u - Vc)|", m.speed() - K * 0.15, 1e-6, "rad/s");
  }
  {
    LoopSetup s;
    s.motor = lab_motor();
    const Trace tr =
        run_open_loop(s, 1e-3, [](double t) { return t < 0.5 ? 2.0 : (t < 1.2 ? 0.2 : 0.35); }, 2.0);
    // After the stop the shaft must not move at all: θ identical from the stop to the end.
    std::size_t stop = tr.t.size();
    for (std::size_t k = 500; k + 1 < tr.t.size(); ++k)
      if (tr.theta[k] == tr.theta[k + 1]) {
        stop = k;
        break;
      }
    double drift = 0.0;
    for (std::size_t k = stop; k < tr.t.size(); ++k) drift = std::max(drift, std::fabs(tr.theta[k] - tr.theta[stop]));
    std::printf("   2 V for 0.5 s, 0.2 V (< Vc) to 1.2 s, then 0.35 V (between Vc and Vs): stops at t = %.3f s; %llu stick, %llu break-away "
                "events\n", tr.t[std::min(stop, tr.t.size() - 1)], static_cast<unsigned long long>(tr.stick_events),
                static_cast<unsigned long long>(tr.breakaway_events));
    report("   after the stop: max |theta - theta_stop| (must be exactly 0)", drift, 0.0, "rad");
    report("   stick events - 1 (must stick exactly once, no chatter)", static_cast<double>(tr.stick_events) - 1.0, 0.0, "");
  }

  std::cout << "4. Sensor\n";
  {
    SensorParams p;
    p.noise = 1e-3;
    p.seed = 7;
    Sensor sensor(p);
    double sum = 0, ss = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      const double x = sensor.measure(0.0);
      sum += x;
      ss += x * x;
    }
    const double mean = sum / n, sd = std::sqrt(ss / n - mean * mean);
    report("   noise 1 mrad: |sample std - 1e-3| over 2e5 samples", sd - 1e-3, 1e-5, "rad");
    report("   noise 1 mrad: |sample mean|", mean, 1e-5, "rad");
    p.counts_per_rev = 4096;
    Sensor q(p);
    double off_lattice = 0.0;
    for (int i = 0; i < 10000; ++i) {
      const double y = q.measure(0.01 * i);
      const double counts = y / (2 * kPi / 4096);
      off_lattice = std::max(off_lattice, std::fabs(counts - std::round(counts)));
    }
    report("   4096 counts: max distance of y from the lattice [counts]", off_lattice, 1e-9, "");
  }

  std::cout << "5. Figures\n";
  {
    std::vector<double> x = {0, 0.5e-3, 1.2e-3, 0.1e-3, 1.5e-3, 1.0e-3, 2.0e-3, 0.9e-3};
    report("   reversals of 0, .5, 1.2, .1, 1.5, 1.0, 2.0, .9 mrad (>= 1 mrad): 3 expected, minus 3",
           count_reversals(x, 0, x.size(), 1e-3) - 3.0, 0.0, "");
  }
  std::cout << (failures == 0 ? "selftest: all ok\n" : "selftest: " + std::to_string(failures) + " FAILED\n");
  return failures == 0 ? 0 : 1;
}

}  // namespace
}  // namespace hwcheck

int main(int argc, char** argv) {
  using namespace hwcheck;
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.empty() || args[0] == "--help" || args[0] == "-h") {
      std::fputs(kUsage, args.empty() ? stderr : stdout);
      return args.empty() ? 2 : 0;
    }
    const std::string command = args[0];
    const std::vector<std::string> rest(args.begin() + 1, args.end());
    if (std::find(rest.begin(), rest.end(), "--help") != rest.end()) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (command == "make-log") return make_log(rest);
    if (command == "check") return check(rest);
    if (command == "selftest") {
      if (!rest.empty()) throw UsageError("selftest takes no arguments");
      return selftest();
    }
    throw UsageError("unknown command '" + command + "'");
  } catch (const UsageError& e) {
    std::cerr << "hardware_check: error: " << e.what() << "\n" << kUsage;
    return 2;
  } catch (const InputError& e) {
    std::cerr << "hardware_check: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hardware_check: error: " << e.what() << "\n";
    return 1;
  }
}
