#include "tune_options.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <iterator>
#include <sstream>

#include "cli_common.hpp"
#include "motortune/error.hpp"
#include "motortune/format.hpp"
#include "motortune/feedforward.hpp"
#include "motortune/io/gain_export.hpp"
#include "motortune/io/signal_spec.hpp"
#include "motortune/io/tune_json.hpp"
#include "motortune/presets.hpp"
#include "motortune/tune_fields.hpp"

namespace motortune::cli {
namespace {

constexpr int kAutotuneTradeoffPoints = 10;  // the "about 10 re-tuned points"
constexpr int kMaxRobustPlants = 1000;        // each one a simulation per evaluation
constexpr int kMaxEvaluationsFlag = 100000;   // ≈ 2 min of a default tune

std::string number(double x, int digits = 4) { return format_number(x, digits, {"-"}); }

std::string pad(const std::string& s, std::size_t width) {
  return s.size() >= width ? s + " " : s + std::string(width - s.size(), ' ');
}

/// The command-line name of a spec field's flag ("--controller-sample-time" under autotune).
/// The option registered for a spec field, or null.
const CLI::Option* find_flag(const TuneFlags& flags, double TuneSpec::*field) {
  for (const TuneFlags::NumberFlag& flag : flags.numbers)
    if (flag.field == field && flag.option != nullptr) return flag.option;
  return nullptr;
}

std::string flag_name(const TuneFlags& flags, double TuneSpec::*field) {
  const CLI::Option* option = find_flag(flags, field);
  return option != nullptr ? option->get_name() : "?";
}

std::string unit_of(const Requirement& q, const io::Units& units) {
  return q.unit == "out" ? units.output : q.unit;
}

}  // namespace

void add_tune_flags(CLI::App& cmd_ref, TuneFlags& flags, bool log_flags_too) {
  CLI::App* cmd = &cmd_ref;
  cmd->add_option("--spec", flags.spec_path, "spec.json with the flags below as keys; flags override it");
  cmd->add_option("--target", flags.target,
                  "the controller the gains will run on: " + target_names() +
                      "; sets its loop period, derivative form, filter, integral and measurement delay "
                      "(--spec and the flags override each)");
  const TuneSpec defaults;
  // CLI11 keeps a reference to each value: no reallocation after the first add_option.
  flags.numbers.reserve(spec_fields().size());
  for (const SpecField& field : spec_fields()) {
    if (field.flag == nullptr) continue;
    // Beside the log's flags (autotune) two names would clash: the log's --sample-time (no time column)
    // and identify's --horizon (shooting segments).
    std::string name = field.flag;
    if (log_flags_too && name == "--horizon") name = "--step-horizon";
    if (log_flags_too && name == "--sample-time") name = "--controller-sample-time";
    flags.numbers.push_back({nullptr, defaults.*field.number, field.number, &field});
    flags.numbers.back().option =
        cmd->add_option(name, flags.numbers.back().value, std::string(field.help) + " " + field_help(field));
  }
  flags.tf_option = cmd->add_option("--tf", flags.tf, "derivative filter time constant [s], or 'auto' to tune it (default auto)");
  flags.uncertainty_option = cmd->add_option(
      "--uncertainty", flags.uncertainty,
      "what the model lacks, on which the step requirements must hold too: K=20%,tau=20%,delay=1,lag=0.001 "
      "(delay in controller samples, lag in s; default K=20%,tau=20%,delay=1,lag=Ts), or none");
  flags.anti_windup_option =
      cmd->add_option("--anti-windup", flags.anti_windup, "none | clamping | back-calculation (default clamping)");
  flags.structure_option = cmd->add_option(
      "--structure", flags.structure,
      "pid | cascade: a 2-DOF PID, or position P -> velocity PI (ODrive, SimpleFOC) tuned in its own "
      "parameters with its velocity filter (default pid)");
  flags.loop_option = cmd->add_option(
      "--loop", flags.loop,
      "position | velocity: velocity tunes a PI(D) on the velocity estimated from the angle against a "
      "velocity step of --step [output units/s] (default position)");
  flags.reference_option = cmd->add_option(
      "--reference", flags.reference,
      "a move to track instead of a step, with feedforward: trapezoid:distance=D,velocity=V,acceleration=A "
      "or s-curve:distance=D,velocity=V,acceleration=A,jerk=J");
  flags.feedforward_option = cmd->add_option(
      "--feedforward", flags.feedforward,
      "on | off: with --reference, add kS sign(v) + kV v + kA a (+ kG) from the model before the clamp (default on)");
  flags.disturbance_option = cmd->add_option("--disturbance", flags.disturbance,
                                             "load-disturbance step TIME,AMPLITUDE [s, input units] (second run)")
                                 ->delimiter(',')
                                 ->expected(2);
  cmd->add_option("--algorithm", flags.options.algorithm, "global stage: direct-l | direct | mlsl-lds | crs2 | isres | none")
      ->capture_default_str();
  cmd->add_option("--local-algorithm", flags.options.local_algorithm, "local polish: sbplx | neldermead | bobyqa | none")
      ->capture_default_str();
  cmd->add_option("--max-evaluations", flags.options.max_evaluations, "cost-evaluation budget")->capture_default_str();
  cmd->add_option("--seed", flags.options.seed, "seed of NLopt and of --robust sampling")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& text) {
            return text.find('-') == std::string::npos ? std::string()
                                                       : "--seed must be >= 0 (a whole number), got '" + text + "'";
          },
          "SEED"));
  // autotune draws the front for its report by default; tune only when asked.
  flags.tradeoff = log_flags_too ? kAutotuneTradeoffPoints : 0;
  cmd->add_option("--tradeoff", flags.tradeoff,
                  "also re-tune N points over the standstill noise limit (1/4 to 4 x) and write the settling-time vs "
                  "noise vs Ms front to gains.json (\"tradeoff\") and the report; 0 = none")
      ->capture_default_str();
  cmd->add_option("--robust", flags.robust,
                  "tune the worst case over N plants drawn from the model's stddev and correlation");
}

namespace {

void apply_structure_flags(const TuneFlags& flags, TuneSpec& spec) {
  if (flags.structure_option->count() > 0) {
    if (flags.structure == "pid") spec.structure = TuneSpec::Structure::kPid;
    else if (flags.structure == "cascade") spec.structure = TuneSpec::Structure::kCascade;
    else throw InvalidArgument("--structure must be pid or cascade, got '" + flags.structure + "'");
  }
  if (flags.loop_option->count() > 0) {
    if (flags.loop == "position") spec.loop = TuneSpec::Loop::kPosition;
    else if (flags.loop == "velocity") spec.loop = TuneSpec::Loop::kVelocity;
    else throw InvalidArgument("--loop must be position or velocity, got '" + flags.loop + "'");
  }
  if (flags.reference_option->count() > 0) {
    try {
      spec.reference = io::parse_motion_profile(flags.reference);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(std::string("--reference: ") + e.what());
    }
  }
  if (flags.feedforward_option->count() > 0) {
    if (flags.feedforward == "on") spec.feedforward = true;
    else if (flags.feedforward == "off") spec.feedforward = false;
    else throw InvalidArgument("--feedforward must be on or off, got '" + flags.feedforward + "'");
  }
  if (spec.loop == TuneSpec::Loop::kVelocity && spec.structure == TuneSpec::Structure::kCascade)
    throw InvalidArgument("--loop velocity tunes the velocity PID alone: it takes --structure pid, not cascade");
  if (spec.loop == TuneSpec::Loop::kVelocity && spec.reference.kind != MotionProfile::Kind::kNone)
    throw InvalidArgument("--reference is a position move: it needs --loop position");
  if (std::isfinite(spec.max_tracking_error) && spec.reference.kind == MotionProfile::Kind::kNone)
    throw InvalidArgument("--max-tracking-error needs --reference (a move to track)");
}

}  // namespace

TuneSpec build_spec(const TuneFlags& flags, bool read_spec_file) {
  TuneSpec spec;
  if (!flags.target.empty()) {
    const TargetPreset* preset = find_target(flags.target);
    if (preset == nullptr)
      throw InvalidArgument("--target must be one of " + target_names() + ", got '" + flags.target + "'");
    spec = apply_target(*preset, spec);
  }
  if (!flags.spec_path.empty() && read_spec_file) spec = io::read_tune_spec_file(flags.spec_path, spec);
  for (const TuneFlags::NumberFlag& flag : flags.numbers) {
    if (flag.option->count() == 0) continue;
    // The row's domain, named by the flag typed (validate_spec would name the field only).
    if (const std::string problem = field_problem(*flag.row, flag.value); !problem.empty())
      throw InvalidArgument(flag.option->get_name() + ": " + flag.row->key + " " + problem);
    spec.*flag.field = flag.value;
  }
  if (flags.tf_option->count() > 0) {
    if (flags.tf == "auto") {
      spec.tune_filter = true;
    } else {
      std::size_t used = 0;
      double value = 0.0;
      try {
        value = std::stod(flags.tf, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != flags.tf.size()) throw InvalidArgument("--tf must be a number >= 0 or 'auto', got '" + flags.tf + "'");
      spec.Tf = value;
      spec.tune_filter = false;
    }
  }
  if (flags.uncertainty_option->count() > 0) {
    try {
      io::apply_uncertainty_spec(flags.uncertainty, spec);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(std::string("--uncertainty: ") + e.what());
    }
  }
  if (flags.anti_windup_option->count() > 0 && !parse_anti_windup(flags.anti_windup, spec.anti_windup))
    throw InvalidArgument("--anti-windup must be none, clamping or back-calculation, got '" + flags.anti_windup + "'");
  apply_structure_flags(flags, spec);
  if (flags.disturbance_option->count() > 0) {
    if (flags.disturbance.size() != 2) throw InvalidArgument("--disturbance takes TIME,AMPLITUDE");
    spec.disturbance_time = flags.disturbance[0];
    spec.disturbance_amplitude = flags.disturbance[1];
  }
  // Named by its flags here: validate_spec would only see the consequence (a horizon of 10 settling
  // limits covering fewer than 10 samples).
  if (std::isfinite(spec.max_settling_time) && std::isfinite(spec.sample_time) && spec.sample_time > 0.0 &&
      spec.max_settling_time > 0.0 && spec.max_settling_time <= spec.sample_time)
    throw InvalidArgument(flag_name(flags, &TuneSpec::max_settling_time) + " (" + number(spec.max_settling_time) +
                          " s) must be longer than the controller sample time " +
                          flag_name(flags, &TuneSpec::sample_time) + " (" + number(spec.sample_time) + " s)");
  try {
    validate_spec(spec);
  } catch (const InvalidArgument& e) {
    // Name the flag the user typed where the library names a field.
    const std::string what = e.what();
    if (what.rfind("disturbance", 0) == 0 && flags.disturbance_option->count() > 0)
      throw InvalidArgument("--disturbance: " + what);
    if (what.rfind("u_max", 0) == 0 && flag_given(flags, &TuneSpec::u_max))
      throw InvalidArgument("--u-max: " + what);
    throw;
  }
  return spec;
}

PlantModel tuning_plant(const TuneFlags& flags, const PlantModel& plant, std::string& notes) {
  const TargetPreset* preset = flags.target.empty() ? nullptr : find_target(flags.target);
  if (preset == nullptr || preset->measurement_delay == 0.0) return plant;
  notes += "note: --target " + flags.target + ": the tuning adds the target's measurement delay of " +
           number(preset->measurement_delay) + " s to the model's delay\n";
  return target_plant(*preset, plant);
}

Feedforward model_feedforward(const io::ModelDocument& model, const std::string& model_path) {
  PlantUncertainty uncertainty;
  bool correlated = false;
  if (!io::read_plant_uncertainty(model.document, model_path, uncertainty, correlated))
    return plant_feedforward(model.plant);
  return plant_feedforward(model.plant, uncertainty.names, uncertainty.stddev, uncertainty.correlation);
}

bool flag_given(const TuneFlags& flags, double TuneSpec::*field) {
  const CLI::Option* option = find_flag(flags, field);
  return option != nullptr && option->count() > 0;
}

void apply_model_measurement(const TuneFlags& flags, const io::ModelDocument& model, TuneSpec& spec,
                             const std::string& model_path, std::string& notes) {
  if (std::isnan(spec.max_settling_time) && spec.horizon == 0.0) {
    const double settling = 5.0 * model.plant.tau + 10.0 * model.plant.delay;
    if (settling < spec.sample_time)
      throw InvalidArgument(flag_name(flags, &TuneSpec::max_settling_time) + ": the default 5 tau + 10 delay of " +
                            model_path + " (" + number(settling) + " s; plant.tau " + number(model.plant.tau) +
                            " s) is shorter than one controller sample: give " +
                            flag_name(flags, &TuneSpec::max_settling_time) + " or check the model's time unit");
  }
  if (!flag_given(flags, &TuneSpec::noise_stddev) && spec.noise_stddev == 0.0) spec.noise_stddev = model.noise_stddev;
  if (spec.measurement_refresh == 0.0) spec.measurement_refresh = model.refresh_period;
  if (spec.measurement_refresh > spec.sample_time * 1.5)
    notes += "note: " + model_path + " records a sensor that refreshes every " + number(spec.measurement_refresh) +
             " s (held samples): the tuning simulates the controller seeing each value for " +
             number(std::round(spec.measurement_refresh / spec.sample_time)) + " samples\n";
  if (!std::isfinite(effective_u_max(spec, model.plant)))
    throw InvalidArgument("u_max: " + model_path +
                          " has no plant.u_max and no --u-max was given: the controller output limit is needed "
                          "(gains tuned for an unlimited actuator saturate on a real one), e.g. --u-max 12, in the model's input "
                          "unit '" + model.units.input + "' (a supply voltage, or a current or torque drive's limit)");
  if (model.log_sample_time > 0.0 &&
      std::fabs(model.log_sample_time - spec.sample_time) > 0.01 * spec.sample_time)
    notes += "note: the controller sample time " + flag_name(flags, &TuneSpec::sample_time) + " " +
             number(spec.sample_time) + " s differs from the log's sample time " + number(model.log_sample_time) +
             " s: the gains are tuned for " + number(spec.sample_time) + " s; give the rate the controller runs at\n";
}

void validate_robust_flag(const TuneFlags& flags) {
  if (flags.robust < 0) throw InvalidArgument("--robust must be >= 0");
  if (flags.robust > kMaxRobustPlants) throw InvalidArgument("--robust must be <= 1000 plants");
  if (flags.options.max_evaluations > kMaxEvaluationsFlag)
    throw InvalidArgument("--max-evaluations must be <= 100000 (default 800)");
  if (flags.tradeoff < 0 || flags.tradeoff == 1 || flags.tradeoff > 50)
    throw InvalidArgument("--tradeoff must be 0 (none) or 2..50 points");
}

bool prepare_robust(TuneFlags& flags, const io::ModelDocument& model, const std::string& model_path,
                    std::string& notes_out) {
  bool correlated = false;
  std::ostringstream notes;
  validate_robust_flag(flags);
  if (flags.robust > 0) {
    PlantUncertainty uncertainty;
    if (!io::read_plant_uncertainty(model.document, model_path, uncertainty, correlated))
      throw InvalidArgument("--robust needs the model's uncertainty, but " + model_path +
                            " has no \"stddev\" (write the model with motortune identify)");
    if (uncertainty.names.empty())
      throw InvalidArgument("--robust: every stddev in " + model_path + " is null (not available)");
    if (!correlated)
      notes << "note: " << model_path << " has no \"correlation\": parameters are drawn independently\n";
    flags.options.robust_plants = sample_plants(model.plant, uncertainty, flags.robust, flags.options.seed);
  }

  notes_out += notes.str();
  return correlated;
}

void print_tune_summary(std::ostream& out, const std::string& model_path, const io::ModelDocument& model,
                        const TuneResult& r) {
  const PlantModel& p = model.plant;
  out << "model " << model_path << ": K " << number(p.K) << ", tau " << number(p.tau) << " s, coulomb "
      << number(p.coulomb) << ", static " << number(p.static_friction) << ", offset " << number(p.offset)
      << ", delay " << number(p.delay) << " s, u_max " << number(p.u_max) << " " << model.units.input << "\n";
  out << "tuned (" << (r.satisfied ? "spec met" : "spec NOT met: best compromise") << "): kp " << number(r.gains.kp, 6)
      << "  ki " << number(r.gains.ki, 6) << "  kd " << number(r.gains.kd, 6) << "  Tf " << number(r.gains.Tf, 6)
      << " s  Ts " << number(r.gains.Ts) << " s\n";
  if (r.spec.structure == TuneSpec::Structure::kCascade)
    out << "cascade: position_p " << number(r.cascade.position_p, 6) << " 1/s  velocity_p "
        << number(r.cascade.velocity_p, 6) << "  velocity_i " << number(r.cascade.velocity_i, 6)
        << "  velocity_filter_tf " << number(r.cascade.velocity_filter_tf, 6)
        << " s (the kp ki kd above: its 2-DOF PID equivalent, set-point weight " << number(r.gains.setpoint_weight, 4)
        << ")\n";
  if (r.spec.loop == TuneSpec::Loop::kVelocity)
    out << "velocity loop: kp, ki, kd act on the velocity error; Tf is the velocity low-pass\n";
  if (r.spec.reference.kind != MotionProfile::Kind::kNone && !r.tracking_error_feedforward.empty()) {
    const MotionPlan plan(r.spec.reference);
    double with = 0.0, without = 0.0;
    for (std::size_t k = 0; k < r.tracking_time.size() && r.tracking_time[k] <= plan.duration() + 1e-9; ++k) {
      with = std::max(with, std::fabs(r.tracking_error_feedforward[k]));
      without = std::max(without, std::fabs(r.tracking_error_feedback_only[k]));
    }
    out << "tracking " << to_string(r.spec.reference.kind) << " (" << number(plan.duration()) << " s): max |r - y| "
        << number(with) << " with feedforward, " << number(without) << " without (nominal model, noise-free)\n";
  }
  out << "cost " << number(r.cost, 6) << " (objective " << number(r.nominal_score.objective, 6) << ") after "
      << r.evaluations << " evaluations; " << r.optimizer_message << "\n";
  if (const std::string end = io::search_termination(r); end != "converged")
    out << "note: the search did not converge (" << (end == "budget" ? "it ran out of evaluations" : "NLopt stopped")
        << "): these are the best gains found so far, not an optimum; raise --max-evaluations\n";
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
}


std::string describe_misses(const TuneResult& result, const io::Units& units) {
  std::string text;
  for (const Requirement& q : result.requirements)
    if (!q.met) text += " " + q.name + " misses by " + number(q.miss) + " " + unit_of(q, units) + ";";
  return text;
}

TuneFollowUp follow_up(const PlantModel& plant, const TuneSpec& spec, const TuneFlags& flags, const TuneResult& result) {
  TuneFollowUp f;
  f.diagnosis = diagnose_infeasible(plant, spec, flags.options, result);
  // A spec without a finite noise limit has no front to sweep.
  if (flags.tradeoff > 0 && std::isfinite(result.spec.max_input_noise))
    f.tradeoff = tradeoff_front(plant, spec, flags.options, flags.tradeoff, result);
  return f;
}

nlohmann::json tuned_gains_json(const TuneResult& result, const TuneFlags& flags, bool correlated,
                                const TuneFollowUp& follow) {
  nlohmann::json doc = io::tune_result_to_json(result, result.spec, flags.options, correlated);
  if (follow.diagnosis.binding != InfeasibilityDiagnosis::Binding::kNone) {
    const char* names[] = {"none", "noise", "unmodelled", "step"};
    doc["diagnosis"] = {{"binding", names[static_cast<int>(follow.diagnosis.binding)]},
                        {"message", follow.diagnosis.message}};
    if (follow.diagnosis.binding == InfeasibilityDiagnosis::Binding::kNoise)
      doc["diagnosis"]["needed_input_noise"] = follow.diagnosis.needed_input_noise;
  }
  if (!follow.tradeoff.empty()) doc["tradeoff"] = io::tradeoff_to_json(follow.tradeoff);
  return doc;
}

int report_infeasible(std::ostream& err, const TuneResult& result, const io::Units& units,
                      const InfeasibilityDiagnosis& diagnosis) {
  if (result.satisfied) return kExitOk;
  err << "motortune: the spec cannot be met:" << describe_misses(result, units)
            << " best compromise written with \"satisfied\": false\n";
  if (!diagnosis.message.empty()) err << "motortune: " << diagnosis.message << "\n";
  return kExitInfeasible;
}

}  // namespace motortune::cli
