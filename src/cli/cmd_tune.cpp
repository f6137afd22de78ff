// motortune tune — searches PID gains that meet a step-response spec on the identified nonlinear plant.
//
// Exit codes (cli_common.hpp): 0 the spec is met; 3 it cannot be met — the best compromise is still
// written with "satisfied": false and the summary says which requirement misses and by how much;
// 1/2 data or usage errors.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "motortune/error.hpp"
#include "motortune/io/files.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/io/tune_json.hpp"
#include "motortune/tune.hpp"

namespace motortune::cli {
namespace {

struct NumberFlag {
  CLI::Option* option = nullptr;
  double value = 0.0;
  double TuneSpec::*field = nullptr;
};

struct TuneArgs {
  std::string model_path;
  std::string spec_path;
  std::string output_path;
  std::string tf;
  std::string anti_windup;
  std::vector<double> disturbance;
  std::vector<NumberFlag> numbers;
  TuneOptions options;
  int robust = 0;
  std::string export_format;
  std::string export_path = "-";
  bool quiet = false;
  CLI::Option* tf_option = nullptr;
  CLI::Option* anti_windup_option = nullptr;
  CLI::Option* disturbance_option = nullptr;
};

std::string number(double x, int digits = 4) {
  if (std::isnan(x)) return "-";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, x);
  return buffer;
}

std::string pad(const std::string& s, std::size_t width) {
  return s.size() >= width ? s + " " : s + std::string(width - s.size(), ' ');
}

std::string unit_of(const Requirement& q, const io::Units& units) {
  return q.unit == "out" ? units.output : q.unit;
}

void print_summary(std::ostream& out, const std::string& model_path, const io::ModelDocument& model,
                   const TuneSpec& spec, const TuneResult& r) {
  const PlantModel& p = model.plant;
  out << "model " << model_path << ": K " << number(p.K) << ", tau " << number(p.tau) << " s, coulomb "
      << number(p.coulomb) << ", static " << number(p.static_friction) << ", offset " << number(p.offset)
      << ", delay " << number(p.delay) << " s, u_max " << number(p.u_max) << " " << model.units.input << "\n";
  out << "tuned (" << (r.satisfied ? "spec met" : "spec NOT met: best compromise") << "): kp " << number(r.gains.kp, 6)
      << "  ki " << number(r.gains.ki, 6) << "  kd " << number(r.gains.kd, 6) << "  Tf " << number(r.gains.Tf, 6)
      << " s  Ts " << number(r.gains.Ts) << " s\n";
  out << "cost " << number(r.cost, 6) << " (objective " << number(r.nominal_score.objective, 6) << ") after "
      << r.evaluations << " evaluations; " << r.optimizer_message << "\n";
  if (r.robust_plants > 0)
    out << "robust: worst case over the nominal and " << r.robust_plants << " sampled plants; "
        << number(100.0 * r.robust_fraction, 3) << " % of the sampled plants meet the spec\n";
  out << "\n" << pad("requirement", 27) << pad("limit", 12) << pad("achieved", 12) << "\n";
  for (const Requirement& q : r.requirements) {
    const std::string name = q.name + " [" + unit_of(q, model.units) + "]";
    out << pad(name, 27) << pad((q.name == "phase_margin" ? ">= " : "<= ") + number(q.limit), 12)
        << pad(number(q.achieved), 12) << (q.met ? "ok" : "MISSED by " + number(q.miss)) << "\n";
  }
  out << pad("rise_time [s]", 27) << pad("", 12) << pad(number(r.metrics.rise_time), 12) << "\n";
  out << pad("iae [" + model.units.output + "*s]", 27) << pad("", 12) << pad(number(r.metrics.iae), 12) << "\n";
  out << pad("max |u| [" + model.units.input + "]", 27) << pad("", 12) << pad(number(r.metrics.max_abs_input), 12)
      << "\n";
  out << "margins (linearized, + Ts/2 hold): gain " << number(r.margins.gain_margin) << " ("
      << number(r.margins.gain_margin_db) << " dB), phase " << number(r.margins.phase_margin) << " deg at "
      << number(r.margins.crossover) << " rad/s, Ms " << number(r.margins.ms) << "\n";
  if (!r.baselines.empty()) {
    out << "\n" << pad("baseline", 40) << pad("kp", 9) << pad("ki", 9) << pad("kd", 9) << pad("overshoot", 10)
        << pad("settling", 10) << pad("sse", 10) << pad("cost", 10) << "spec\n";
    for (const Baseline& b : r.baselines) {
      if (!b.applicable) {
        out << pad(b.name, 40) << "not applicable: " << b.note << "\n";
        continue;
      }
      std::string misses;
      for (const Requirement& q : b.requirements)
        if (!q.met) misses += (misses.empty() ? "" : ", ") + q.name;
      out << pad(b.name, 40) << pad(number(b.gains.kp), 9) << pad(number(b.gains.ki), 9) << pad(number(b.gains.kd), 9)
          << pad(number(b.metrics.overshoot_percent), 10) << pad(number(b.metrics.settling_time), 10)
          << pad(number(b.metrics.steady_state_error), 10) << pad(number(b.score.cost), 10)
          << (b.score.satisfied ? "met" : "misses " + misses) << "\n";
    }
    out << pad("tuned", 40) << pad(number(r.gains.kp), 9) << pad(number(r.gains.ki), 9) << pad(number(r.gains.kd), 9)
        << pad(number(r.metrics.overshoot_percent), 10) << pad(number(r.metrics.settling_time), 10)
        << pad(number(r.metrics.steady_state_error), 10) << pad(number(r.cost), 10) << (r.satisfied ? "met" : "missed")
        << "\n";
  }
  (void)spec;
}

void run(TuneArgs& a, Context& context) {
  const io::ModelDocument model = io::read_model_file(a.model_path);
  TuneSpec spec;
  if (!a.spec_path.empty()) spec = io::read_tune_spec_file(a.spec_path, spec);
  for (const NumberFlag& flag : a.numbers)
    if (flag.option->count() > 0) spec.*flag.field = flag.value;
  if (a.tf_option->count() > 0) {
    if (a.tf == "auto") {
      spec.tune_filter = true;
    } else {
      std::size_t used = 0;
      double value = 0.0;
      try {
        value = std::stod(a.tf, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != a.tf.size()) throw InvalidArgument("--tf must be a number >= 0 or 'auto', got '" + a.tf + "'");
      spec.Tf = value;
      spec.tune_filter = false;
    }
  }
  if (a.anti_windup_option->count() > 0 && !parse_anti_windup(a.anti_windup, spec.anti_windup))
    throw InvalidArgument("--anti-windup must be none, clamping or back-calculation, got '" + a.anti_windup + "'");
  if (a.disturbance_option->count() > 0) {
    if (a.disturbance.size() != 2) throw InvalidArgument("--disturbance takes TIME,AMPLITUDE");
    spec.disturbance_time = a.disturbance[0];
    spec.disturbance_amplitude = a.disturbance[1];
  }
  validate_spec(spec);

  io::ExportFormat format = io::ExportFormat::kJson;
  if (!a.export_format.empty() && !io::parse_export_format(a.export_format, format))
    throw InvalidArgument("--export must be c-header, ros2-yaml or json, got '" + a.export_format + "'");

  bool correlated = false;
  std::ostringstream notes;
  if (a.robust < 0) throw InvalidArgument("--robust must be >= 0");
  if (a.robust > 0) {
    PlantUncertainty uncertainty;
    if (!io::read_plant_uncertainty(model.document, a.model_path, uncertainty, correlated))
      throw InvalidArgument("--robust needs the model's uncertainty, but " + a.model_path +
                            " has no \"stddev\" (write the model with motortune identify)");
    if (uncertainty.names.empty())
      throw InvalidArgument("--robust: every stddev in " + a.model_path + " is null (not available)");
    if (!correlated)
      notes << "note: " << a.model_path << " has no \"correlation\": parameters are drawn independently\n";
    a.options.robust_plants = sample_plants(model.plant, uncertainty, a.robust, a.options.seed);
  }

  const TuneResult result = tune(model.plant, spec, a.options);
  const bool export_to_stdout = !a.export_format.empty() && a.export_path == "-";
  std::ostream& out = std::cout;
  if (!a.output_path.empty())
    io::write_file_atomic(a.output_path, io::dump_json(io::tune_result_to_json(result, result.spec, a.options, correlated)));
  if (!a.export_format.empty()) {
    const std::string text = io::export_gains(result.gains, format);
    if (export_to_stdout) out << text;
    else io::write_file_atomic(a.export_path, text);
  }
  // With the export on stdout the summary would corrupt it: it goes to stderr instead.
  std::ostream& summary = export_to_stdout ? std::cerr : std::cout;
  std::cerr << notes.str();  // warnings go to stderr even with --quiet
  if (!a.quiet) {
    print_summary(summary, a.model_path, model, result.spec, result);
    if (!a.output_path.empty()) summary << "\nwrote " << a.output_path << "\n";
    if (!a.export_format.empty() && !export_to_stdout) summary << "wrote " << a.export_path << "\n";
  }
  if (!result.satisfied) {
    std::cerr << "motortune: the spec cannot be met:";
    for (const Requirement& q : result.requirements)
      if (!q.met) std::cerr << " " << q.name << " misses by " << number(q.miss) << " " << unit_of(q, model.units) << ";";
    std::cerr << " best compromise written with \"satisfied\": false\n";
    context.exit_code = kExitInfeasible;
  }
}

}  // namespace

void add_tune_command(CLI::App& app, Context& context) {
  auto args = std::make_shared<TuneArgs>();
  CLI::App* cmd = app.add_subcommand(
      "tune",
      "Search PID gains (NLopt) that meet overshoot, rise-time, settling, steady-state-error, disturbance and "
      "robustness limits on the identified nonlinear plant. Exit code 3: the spec cannot be met (the best "
      "compromise is still written, \"satisfied\": false).");
  cmd->add_option("model", args->model_path, "model.json (motortune.model/1)")->required();
  cmd->add_option("-o,--output", args->output_path, "write gains.json (controller, metrics, margins, baselines)");
  cmd->add_option("--spec", args->spec_path, "spec.json with the flags below as keys; flags override it");
  const TuneSpec defaults;
  struct Def {
    const char* name;
    double TuneSpec::*field;
    const char* help;
  };
  const Def defs[] = {
      {"--max-overshoot", &TuneSpec::max_overshoot, "overshoot limit [%] (default 5)"},
      {"--max-rise-time", &TuneSpec::max_rise_time, "10-90 % rise-time limit [s] (default none)"},
      {"--max-settling-time", &TuneSpec::max_settling_time, "2 % settling-time limit [s] (default 5 tau + 10 delay of the model)"},
      {"--max-steady-state-error", &TuneSpec::max_steady_state_error,
       "steady-state error limit [output units] (default 1 % of the step)"},
      {"--step", &TuneSpec::step, "reference step amplitude [output units] (default 1)"},
      {"--horizon", &TuneSpec::horizon, "simulated time of the step run [s] (default 10 x settling limit)"},
      {"--sample-time", &TuneSpec::sample_time, "controller sample time [s] (default 0.001)"},
      {"--u-max", &TuneSpec::u_max, "controller output limit [input units] (default: the model's u_max)"},
      {"--max-disturbance-peak", &TuneSpec::max_disturbance_peak, "limit on |r - y| after the load step [output units]"},
      {"--max-recovery-time", &TuneSpec::max_recovery_time, "limit on the recovery into the 2 % band [s]"},
      {"--min-phase-margin", &TuneSpec::min_phase_margin, "phase-margin floor of the sampled linear loop [deg]"},
      {"--max-sensitivity", &TuneSpec::max_sensitivity, "peak-sensitivity limit Ms [-]"},
      {"--hunting-threshold", &TuneSpec::hunting_threshold, "smallest swing counted as hunting [output units]"},
      {"--weight-iae", &TuneSpec::weight_iae, "objective weight of IAE/|step| (default 1)"},
      {"--weight-itae", &TuneSpec::weight_itae, "objective weight of ITAE/|step| (default 0)"},
      {"--weight-effort", &TuneSpec::weight_effort, "objective weight of sum(u^2) Ts / u_max^2 (default 0)"},
  };
  args->numbers.reserve(std::size(defs));
  for (const Def& d : defs) {
    args->numbers.push_back({nullptr, defaults.*d.field, d.field});
    args->numbers.back().option = cmd->add_option(d.name, args->numbers.back().value, d.help);
  }
  args->tf_option = cmd->add_option("--tf", args->tf, "derivative filter time constant [s], or 'auto' to tune it");
  args->anti_windup_option =
      cmd->add_option("--anti-windup", args->anti_windup, "none | clamping | back-calculation (default clamping)");
  args->disturbance_option = cmd->add_option("--disturbance", args->disturbance,
                                             "load-disturbance step TIME,AMPLITUDE [s, input units] (second run)")
                                 ->delimiter(',')
                                 ->expected(2);
  cmd->add_option("--algorithm", args->options.algorithm, "global stage: direct-l | direct | mlsl-lds | crs2 | isres | none")
      ->capture_default_str();
  cmd->add_option("--local-algorithm", args->options.local_algorithm, "local polish: sbplx | neldermead | bobyqa | none")
      ->capture_default_str();
  cmd->add_option("--max-evaluations", args->options.max_evaluations, "cost-evaluation budget")->capture_default_str();
  cmd->add_option("--seed", args->options.seed, "seed of NLopt and of --robust sampling")->capture_default_str();
  cmd->add_option("--robust", args->robust,
                  "tune the worst case over N plants drawn from the model's stddev and correlation");
  cmd->add_option("--export", args->export_format, "also write the gains as c-header | ros2-yaml | json");
  cmd->add_option("--export-file", args->export_path, "file for --export ('-' = stdout, summary to stderr)")
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "no summary");
  cmd->callback([args, &context] { run(*args, context); });
}

}  // namespace motortune::cli
