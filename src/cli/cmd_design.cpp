// motortune design — the lab report's analytic designs (PD/PID pole placement, standard form) with
// their linear analysis: closed-loop poles and zeros, stability, margins with and without the hold.
#include <cmath>
#include <complex>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "motortune/design.hpp"
#include "motortune/error.hpp"
#include "motortune/format.hpp"
#include "motortune/io/files.hpp"
#include "motortune/io/json_files.hpp"

namespace motortune::cli {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

enum class Method { kPd, kPid, kStandard };

struct DesignArgs {
  Method method = Method::kPd;
  std::string model_path;
  double K = PlantModel{}.K;
  double tau = PlantModel{}.tau;
  double delay = 0.0;
  double zeta = kNaN, wn = kNaN, p0 = kNaN;   // pole placement
  double kp = kNaN, Ti = kInf, Td = 0.0;      // standard form
  double Ts = 0.001, u_max = kInf, Tf = 0.0;
  double setpoint_weight = 1.0;
  std::string anti_windup = "clamping";
  std::string derivative_on = "measurement";
  bool json = false;
  std::string output_path;
  // Options given explicitly on the command line override the model file.
  const CLI::Option* K_option = nullptr;
  const CLI::Option* tau_option = nullptr;
  const CLI::Option* delay_option = nullptr;
};

// %.4g: the lab report's four significant digits; the JSON carries full precision.
constexpr NonFiniteText kNotAvailable{"n/a"};
std::string fmt(double value, int significant = 4) { return format_number(value, significant, kNotAvailable); }

std::string complex_text(std::complex<double> z) {
  if (z.imag() == 0.0) return fmt(z.real());
  return fmt(z.real()) + (z.imag() < 0 ? " - " : " + ") + fmt(std::fabs(z.imag())) + "j";
}

nlohmann::json roots_to_json(const std::vector<std::complex<double>>& roots) {
  nlohmann::json array = nlohmann::json::array();
  for (const auto& z : roots) array.push_back({z.real(), z.imag()});
  return array;
}

// A margin that does not exist (no crossing: infinite) is null, as in tune's gains.json.
nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); }

nlohmann::json margins_to_json(const LoopMargins& m) {
  return {{"gain_margin", number_or_null(m.gain_margin)},
          {"gain_margin_db", number_or_null(m.gain_margin_db)},
          {"phase_crossover", number_or_null(m.phase_crossover)},
          {"phase_margin", number_or_null(m.phase_margin)},
          {"crossover", number_or_null(m.crossover)},
          {"ms", number_or_null(m.ms)},
          {"ms_frequency", number_or_null(m.ms_frequency)}};
}

// `parse_only`: the model file is not read; its place is taken by the PlantModel defaults.
PlantModel plant_of(const DesignArgs& a, bool parse_only) {
  PlantModel plant;
  if (!a.model_path.empty() && !parse_only) plant = io::read_model_file(a.model_path).plant;
  if (a.model_path.empty() || a.K_option->count() > 0) plant.K = a.K;
  if (a.model_path.empty() || a.tau_option->count() > 0) plant.tau = a.tau;
  if (a.model_path.empty() || a.delay_option->count() > 0) plant.delay = a.delay;
  if (!(std::isfinite(plant.K) && plant.K > 0.0))
    throw InvalidArgument("--K must be finite and > 0 (here " + fmt(plant.K, 6) + ")");
  if (!(std::isfinite(plant.tau) && plant.tau > 0.0))
    throw InvalidArgument("--tau must be finite and > 0 (here " + fmt(plant.tau, 6) + ")");
  if (!(std::isfinite(plant.delay) && plant.delay >= 0.0))
    throw InvalidArgument("--delay must be finite and >= 0 (here " + fmt(plant.delay, 6) + ")");
  // The ranges where the arithmetic means something (a model file's values were checked when read,
  // so what is left came from --K, --tau or --delay).
  if (const std::string problem = plant_model_problem(plant); !problem.empty())
    throw InvalidArgument("--" + problem + " (here K " + fmt(plant.K, 6) + ", tau " + fmt(plant.tau, 6) + ", delay " +
                          fmt(plant.delay, 6) + ")");
  return plant;
}

PidGains design(const DesignArgs& a, const PlantModel& plant) {
  PidGains gains;
  switch (a.method) {
    case Method::kPd: gains = design_pd(plant.K, plant.tau, a.zeta, a.wn); break;
    case Method::kPid: gains = design_pid(plant.K, plant.tau, a.zeta, a.wn, a.p0); break;
    case Method::kStandard: gains = design_standard(a.kp, a.Ti, a.Td); break;
  }
  gains.Ts = a.Ts;
  gains.u_max = a.u_max;
  gains.Tf = a.Tf;
  gains.setpoint_weight = a.setpoint_weight;
  if (!parse_anti_windup(a.anti_windup, gains.anti_windup))
    throw InvalidArgument("--anti-windup must be none, clamping or back-calculation (here '" + a.anti_windup +
                          "')");
  if (!parse_derivative_on(a.derivative_on, gains.derivative_on))
    throw InvalidArgument("--derivative-on must be measurement or error (here '" + a.derivative_on + "')");
  const std::string problem = pid_gains_problem(gains);
  if (!problem.empty()) {
    // A field the user gave is named by its option; kp, ki and kd come out of the design.
    const std::string field = problem.substr(0, problem.find(' '));
    const char* const options[][2] = {{"Ts", "--Ts"}, {"Tf", "--Tf"}, {"u_max", "--u-max"},
                                      {"setpoint_weight", "--setpoint-weight"}};
    for (const auto& [name, option] : options)
      if (field == name) throw InvalidArgument(std::string(option) + ": " + problem);
    throw InvalidArgument("controller: the design gives " + problem + " (kp " + fmt(gains.kp, 6) + ", ki " +
                          fmt(gains.ki, 6) + ", kd " + fmt(gains.kd, 6) + ")");
  }
  return gains;
}

nlohmann::json design_description(const DesignArgs& a, const PlantModel& plant) {
  nlohmann::json d = {{"K", plant.K}, {"tau", plant.tau}, {"delay", plant.delay}};
  switch (a.method) {
    case Method::kPd:
      d["method"] = "pd";
      d["zeta"] = a.zeta;
      d["wn"] = a.wn;
      break;
    case Method::kPid:
      d["method"] = "pid";
      d["zeta"] = a.zeta;
      d["wn"] = a.wn;
      d["p0"] = a.p0;
      break;
    case Method::kStandard:
      d["method"] = "standard";
      d["kp"] = a.kp;
      d["Ti"] = number_or_null(a.Ti);  // inf: no integral action
      d["Td"] = a.Td;
      break;
  }
  return d;
}

std::string title(const DesignArgs& a) {
  switch (a.method) {
    case Method::kPd:
      return "PD by pole placement (zeta " + fmt(a.zeta, 6) + ", wn " + fmt(a.wn, 6) + " rad/s)";
    case Method::kPid:
      return "PID by pole placement (zeta " + fmt(a.zeta, 6) + ", wn " + fmt(a.wn, 6) + " rad/s, p0 " + fmt(a.p0, 6) +
             " rad/s)";
    case Method::kStandard:
      return "PID from standard form (kp " + fmt(a.kp, 6) + ", Ti " + fmt(a.Ti, 6) + " s, Td " + fmt(a.Td, 6) + " s)";
  }
  return "";
}

void print_margin_row(std::ostream& out, const char* label, const std::string& continuous,
                      const std::string& sampled) {
  char line[160];
  std::snprintf(line, sizeof line, "  %-20s %-28s %s\n", label, continuous.c_str(), sampled.c_str());
  out << line;
}

std::string gain_margin_text(const LoopMargins& m) {
  if (std::isinf(m.gain_margin)) return "inf (no -180 deg crossing)";
  return fmt(m.gain_margin) + " (" + format_fixed(m.gain_margin_db, 1, kNotAvailable) + " dB) at " +
         fmt(m.phase_crossover) + " rad/s";
}

std::string phase_margin_text(const LoopMargins& m) {
  if (std::isinf(m.phase_margin)) return "inf (no 0 dB crossing)";
  return format_fixed(m.phase_margin, 1, kNotAvailable) + " deg at " + fmt(m.crossover) + " rad/s";
}

std::string ms_text(const LoopMargins& m) { return fmt(m.ms) + " at " + fmt(m.ms_frequency) + " rad/s"; }

void print_table(std::ostream& out, const DesignArgs& a, const PlantModel& plant, const PidGains& g,
                 const LinearAnalysis& analysis) {
  out << title(a) << "\n";
  out << "plant: K " << fmt(plant.K, 6) << " rad/(V*s), tau " << fmt(plant.tau, 6) << " s, delay "
      << fmt(plant.delay, 6) << " s\n\n";
  out << "gains (parallel)   kp " << fmt(g.kp) << "   ki " << fmt(g.ki) << "   kd " << fmt(g.kd) << "   Tf "
      << fmt(g.Tf, 6) << " s\n";
  const double Ti = g.ki != 0.0 ? g.kp / g.ki : kInf;
  const double Td = g.kp != 0.0 ? g.kd / g.kp : kNaN;
  out << "gains (standard)   kp " << fmt(g.kp) << "   Ti " << fmt(Ti) << " s   Td " << fmt(Td) << " s\n";
  out << "controller         Ts " << fmt(g.Ts, 6) << " s   u_max "
      << (std::isinf(g.u_max) ? std::string("none") : fmt(g.u_max, 6)) << "   anti-windup " << to_string(g.anti_windup)
      << "   derivative on " << to_string(g.derivative_on) << "\n\n";

  out << "closed-loop poles [rad/s]\n";
  for (const auto& p : analysis.poles) {
    if (p.imag() < 0.0) continue;  // printed with its conjugate
    const double magnitude = std::abs(p);
    if (p.imag() > 0.0) {
      out << "  " << fmt(p.real()) << " +/- " << fmt(p.imag()) << "j   (zeta " << fmt(-p.real() / magnitude)
          << ", wn " << fmt(magnitude) << " rad/s)\n";
    } else {
      out << "  " << complex_text(p) << "\n";
    }
  }
  out << "zeros, reference to output [rad/s]\n";
  if (analysis.zeros.empty()) out << "  none\n";
  for (const auto& z : analysis.zeros) out << "  " << complex_text(z) << "\n";
  out << "stable: " << (analysis.stable ? "yes" : "NO") << "\n\n";

  const std::string hold = "with Ts/2 = " + fmt(0.5 * g.Ts, 6) + " s";
  print_margin_row(out, "loop margins", "continuous", hold);
  print_margin_row(out, "gain margin", gain_margin_text(analysis.continuous), gain_margin_text(analysis.sampled));
  print_margin_row(out, "phase margin", phase_margin_text(analysis.continuous),
                   phase_margin_text(analysis.sampled));
  print_margin_row(out, "peak sensitivity Ms", ms_text(analysis.continuous), ms_text(analysis.sampled));
}

void run(const DesignArgs& a, const Context& context) {
  const PlantModel plant = plant_of(a, context.parse_only);
  const PidGains gains = design(a, plant);
  if (context.parse_only) return;
  io::check_distinct_paths({{"--model", a.model_path}}, {{"--output", a.output_path}});
  if (!a.output_path.empty()) io::check_output_path(a.output_path);
  const LinearAnalysis analysis = analyze_linear(plant, gains);

  nlohmann::json document = io::gains_to_json(gains);
  document["design"] = design_description(a, plant);
  document["analysis"] = {{"poles", roots_to_json(analysis.poles)},
                          {"zeros", roots_to_json(analysis.zeros)},
                          {"stable", analysis.stable},
                          {"margins", margins_to_json(analysis.continuous)},
                          {"margins_sampled", margins_to_json(analysis.sampled)}};
  const std::string text = io::dump_json_checked(document, a.output_path.empty() ? "gains.json" : a.output_path);
  // The result on stdout first, checked: if it cannot be written, neither is the file.
  if (a.json) context.out() << text;
  else print_table(context.out(), a, plant, gains, analysis);
  flush_stdout(context);
  if (!a.output_path.empty()) {
    io::write_file_atomic(a.output_path, text);
    if (!a.json) context.out() << "\nwrote " << a.output_path << "\n";
  }
}

void add_common_options(CLI::App* cmd, DesignArgs& a) {
  a.K_option = cmd->add_option("--K", a.K, "plant velocity gain [rad/(V*s)] (default: the lab motor)")
                   ->capture_default_str();
  a.tau_option = cmd->add_option("--tau", a.tau, "plant time constant [s]")->capture_default_str();
  a.delay_option =
      cmd->add_option("--delay", a.delay, "plant input delay [s] (analysis only)")->capture_default_str();
  cmd->add_option("--model", a.model_path,
                  "take K, tau and delay from model.json (explicit --K/--tau/--delay override it)");
  cmd->add_option("--Ts", a.Ts, "controller sample time [s]")->capture_default_str();
  cmd->add_option("--u-max", a.u_max, "controller output limit [V] (default: none)");
  cmd->add_option("--Tf", a.Tf, "derivative filter time constant [s]")->capture_default_str();
  cmd->add_option("--setpoint-weight", a.setpoint_weight, "b in P = kp(b r - y)")->capture_default_str();
  cmd->add_option("--anti-windup", a.anti_windup, "none | clamping | back-calculation")->capture_default_str();
  cmd->add_option("--derivative-on", a.derivative_on, "measurement | error")->capture_default_str();
  cmd->add_flag("--json", a.json, "print the gains.json document (with the analysis) instead of the table");
  cmd->add_option("-o,--output", a.output_path, "also write the gains.json document to FILE");
}

}  // namespace

void add_design_command(CLI::App& app, Context& context) {
  CLI::App* design_cmd = app.add_subcommand(
      "design", "Analytic controller designs for P(s) = K/(s(tau s + 1)) with their linear analysis.");
  // At most one method; none (or an unknown word) is reported by name below, where CLI11's
  // require_subcommand(1) would only say "A subcommand is required".
  design_cmd->require_subcommand(0, 1);
  design_cmd->callback([design_cmd] {
    if (!design_cmd->get_subcommands().empty()) return;
    const std::vector<std::string> rest = design_cmd->remaining();
    if (rest.empty()) throw InvalidArgument("design needs a method: pd, pid or standard");
    throw InvalidArgument("design: unknown method '" + rest.front() + "'; expected pd, pid or standard");
  });

  auto pd = std::make_shared<DesignArgs>();
  pd->method = Method::kPd;
  CLI::App* pd_cmd = design_cmd->add_subcommand(
      "pd", "PD by pole placement: closed loop s^2 + 2 zeta wn s + wn^2 (needs 2 zeta wn tau > 1).");
  pd_cmd->add_option("--zeta", pd->zeta, "closed-loop damping ratio")->required();
  pd_cmd->add_option("--wn", pd->wn, "closed-loop natural frequency [rad/s]")->required();
  add_common_options(pd_cmd, *pd);
  pd_cmd->callback([pd, &context] { run(*pd, context); });

  auto pid = std::make_shared<DesignArgs>();
  pid->method = Method::kPid;
  CLI::App* pid_cmd = design_cmd->add_subcommand(
      "pid", "PID by pole placement: closed loop (s^2 + 2 zeta wn s + wn^2)(s + p0).");
  pid_cmd->add_option("--zeta", pid->zeta, "closed-loop damping ratio")->required();
  pid_cmd->add_option("--wn", pid->wn, "closed-loop natural frequency [rad/s]")->required();
  pid_cmd->add_option("--p0", pid->p0, "third closed-loop pole [rad/s]")->required();
  add_common_options(pid_cmd, *pid);
  pid_cmd->callback([pid, &context] { run(*pid, context); });

  auto standard = std::make_shared<DesignArgs>();
  standard->method = Method::kStandard;
  CLI::App* standard_cmd = design_cmd->add_subcommand(
      "standard", "Standard form kp (1 + 1/(Ti s) + Td s) converted to parallel gains.");
  standard_cmd->add_option("--kp", standard->kp, "proportional gain [V/rad]")->required();
  standard_cmd->add_option("--Ti", standard->Ti, "integral time [s] (default: inf, no integral)");
  standard_cmd->add_option("--Td", standard->Td, "derivative time [s]")->capture_default_str();
  add_common_options(standard_cmd, *standard);
  standard_cmd->callback([standard, &context] { run(*standard, context); });
}

}  // namespace motortune::cli
