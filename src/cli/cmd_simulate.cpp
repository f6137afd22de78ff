// motortune simulate — closed-loop (model + gains) or open-loop (model + input profile) runs to CSV.
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli_common.hpp"
#include "motortune/error.hpp"
#include "motortune/io/csv.hpp"
#include "motortune/io/files.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/io/signal_spec.hpp"
#include "motortune/simulation.hpp"

namespace motortune::cli {
namespace {

struct SimulateArgs {
  std::string model_path;
  std::string gains_path;
  std::string input_spec;      // open loop when set
  std::string reference_spec;  // closed loop: overrides --step
  double step = 1.0;
  double step_time = 0.0;
  double duration = 2.0;
  std::vector<double> disturbance;  // T,A
  double noise = 0.0;
  std::uint64_t seed = 1;
  double counts_per_unit = 0.0;
  double sample_time = std::numeric_limits<double>::quiet_NaN();
  const CLI::Option* sample_time_option = nullptr;  // given explicitly: it must be valid (even "nan")
  double initial_position = 0.0;
  std::string output_path;
};

/// "output is inf at t = 0.088 s (row 90)" for the first non-finite sample; "" when every one is finite.
std::string first_non_finite(const Trajectory& t) {
  const std::pair<const char*, const std::vector<double>*> columns[] = {
      {"reference", &t.reference}, {"input", &t.input}, {"output", &t.output}, {"velocity", &t.velocity}};
  for (std::size_t k = 0; k < t.size(); ++k) {
    for (const auto& [name, values] : columns) {
      const double x = (*values)[k];
      if (std::isfinite(x)) continue;
      std::ostringstream text;
      text << name << " is " << (std::isnan(x) ? "nan" : x > 0 ? "inf" : "-inf") << " at t = " << t.time[k]
           << " s (row " << k + 2 << ")";
      return text.str();
    }
  }
  return "";
}

/// The most samples simulate writes: a 5e6-row CSV is about 0.5 GB (83 min at 1 kHz).
constexpr double kMaxCsvSamples = 5e6;

/// Refuses, before the run, a duration the CSV could not reasonably hold (the library's own cap is
/// for runs that are not written out).
void check_run_length(const SimulateArgs& a, double Ts, const char* sample_time_source) {
  if (!(std::isfinite(a.duration) && a.duration > 0.0 && std::isfinite(Ts) && Ts > 0.0)) return;  // the library says why
  const double samples = std::floor(a.duration / Ts) + 1.0;
  if (samples <= kMaxCsvSamples) return;
  std::ostringstream text;
  text << "--duration " << a.duration << " s at the sample time " << Ts << " s (" << sample_time_source << ") gives "
       << samples << " samples; simulate writes at most " << kMaxCsvSamples
       << " (shorten --duration or raise --sample-time)";
  throw InvalidArgument(text.str());
}

/// The output, before the run: not one of the inputs, and writable ("-": stdout, checked at exit).
void check_output(const SimulateArgs& a) {
  io::check_distinct_paths({{"--model", a.model_path}, {"--gains", a.gains_path}}, {{"--output", a.output_path}});
  if (a.output_path != "-") io::check_output_path(a.output_path);
}

// `context.parse_only`: the model and gains files are not read (defaults stand in) and nothing is
// simulated; every option check runs in the same order as a real run.
void run(const SimulateArgs& a, const Context& context) {
  const io::ModelDocument model = context.parse_only ? io::ModelDocument{} : io::read_model_file(a.model_path);
  SimulationOptions options;
  options.duration = a.duration;
  options.measurement.noise_stddev = a.noise;
  options.measurement.seed = a.seed;
  options.measurement.counts_per_unit = a.counts_per_unit;
  options.initial.position = a.initial_position;
  if (!a.disturbance.empty()) {
    if (a.disturbance.size() != 2) throw InvalidArgument("--disturbance takes TIME,AMPLITUDE");
    options.disturbance.time = a.disturbance[0];
    options.disturbance.amplitude = a.disturbance[1];
    if (!std::isfinite(options.disturbance.time) || options.disturbance.time < 0.0)
      throw InvalidArgument("--disturbance: time must be finite and >= 0");
  }
  const bool sample_time_given = a.sample_time_option != nullptr && a.sample_time_option->count() > 0;
  if (sample_time_given && !(std::isfinite(a.sample_time) && a.sample_time > 0.0))
    throw InvalidArgument("--sample-time must be finite and > 0 [s]");
  if (!std::isfinite(a.initial_position)) throw InvalidArgument("--initial-position must be finite");

  Trajectory trajectory;
  if (!a.input_spec.empty()) {
    if (!a.gains_path.empty()) throw InvalidArgument("--input (open loop) and --gains (closed loop) exclude each other");
    if (!(a.sample_time > 0.0) || !std::isfinite(a.sample_time))
      throw InvalidArgument("--sample-time must be given and > 0 for an open-loop --input run");
    const Signal input = io::parse_signal_spec(a.input_spec);
    check_run_length(a, a.sample_time, "--sample-time");
    if (context.parse_only) return;
    check_output(a);
    trajectory = simulate_open_loop(model.plant, input, a.sample_time, options);
  } else {
    if (a.gains_path.empty()) throw InvalidArgument("give --gains G.json (closed loop) or --input SPEC (open loop)");
    PidGains gains = context.parse_only ? PidGains{} : io::read_gains_file(a.gains_path).controller;
    if (sample_time_given) gains.Ts = a.sample_time;
    const Signal reference = a.reference_spec.empty() ? make_step(a.step, a.step_time)
                                                      : io::parse_signal_spec(a.reference_spec);
    check_run_length(a, gains.Ts, sample_time_given ? "--sample-time" : "the gains' Ts");
    if (context.parse_only) return;
    check_output(a);
    trajectory = simulate_closed_loop(model.plant, gains, reference, options);
  }
  // An unstable loop or a reference near the double range blows up: that is not a log to write.
  if (const std::string where = first_non_finite(trajectory); !where.empty())
    throw Error("the simulation diverged: " + where + " (nothing written)");

  const std::string csv = io::format_csv({"time", "reference", "input", "output", "velocity"},
                                         {&trajectory.time, &trajectory.reference, &trajectory.input,
                                          &trajectory.output, &trajectory.velocity});
  if (a.output_path == "-") {
    context.out() << csv;
    flush_stdout(context);  // a full disk or a closed stdout is an error, not a lost log with exit 0
  } else {
    io::write_file_atomic(a.output_path, csv);
    context.out() << "wrote " << trajectory.size() << " samples (" << a.duration << " s) to " << a.output_path
              << "\n";
  }
}

}  // namespace

void add_simulate_command(CLI::App& app, Context& context) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Simulate the model in closed loop with a controller (--gains) or open loop (--input) and write a CSV "
      "log with columns time,reference,input,output,velocity.");
  cmd->add_option("--model", args->model_path, "model.json (motortune.model/1)")->required();
  cmd->add_option("--gains", args->gains_path, "gains.json (motortune.gains/1): closed loop");
  cmd->add_option("--input", args->input_spec,
                  "open-loop input: step:amplitude=A[,time=T] | staircase:levels=L1/L2/..,hold=H[,start=T] | "
                  "prbs:amplitude=A,period=P[,order=N,seed=S,start=T,bias=B] | "
                  "chirp:amplitude=A,f0=F,f1=F,duration=D[,start=T,bias=B]");
  cmd->add_option("--reference", args->reference_spec, "closed-loop reference in the same language (overrides --step)");
  cmd->add_option("--step", args->step, "reference step amplitude [output units]")->capture_default_str();
  cmd->add_option("--step-time", args->step_time, "instant of the reference step [s]")->capture_default_str();
  cmd->add_option("--duration", args->duration, "simulated time [s]")->capture_default_str();
  cmd->add_option("--disturbance", args->disturbance, "load-disturbance step TIME,AMPLITUDE [s, input units]")
      ->delimiter(',')
      ->expected(2);
  cmd->add_option("--noise", args->noise, "measurement noise standard deviation [output units]")->capture_default_str();
  // CLI11 would take "-1" as 2^64 - 1 for an unsigned seed: a sign is refused by name.
  cmd->add_option("--seed", args->seed, "noise seed (0 … 2^64 - 1)")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& text) {
            return text.find('-') == std::string::npos ? std::string()
                                                       : std::string("--seed must be >= 0 (a whole number), got '") +
                                                             text + "'";
          },
          "SEED"));
  cmd->add_option("--counts-per-unit", args->counts_per_unit,
                  "quantize the measurement to 1/N output units (0: the model's value)")->capture_default_str();
  args->sample_time_option = cmd->add_option("--sample-time", args->sample_time,
                  "sample time [s] (required for --input; overrides the gains' Ts)");
  cmd->add_option("--initial-position", args->initial_position, "initial angle [output units]")->capture_default_str();
  cmd->add_option("-o,--output", args->output_path, "output CSV ('-' for stdout)")->required();
  cmd->callback([args, &context] { run(*args, context); });
}

}  // namespace motortune::cli
