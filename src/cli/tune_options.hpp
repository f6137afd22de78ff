// motortune CLI — the tuning flags, shared by `tune` and `autotune`.
//
// Spec flags (--max-overshoot, --max-settling-time, …, --tf, --anti-windup, --disturbance) layer over
// --spec FILE, which layers over the TuneSpec defaults; search flags (--algorithm, --max-evaluations,
// --seed, --robust) fill TuneOptions.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "motortune/feedforward.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/tune.hpp"
#include "motortune/tune_fields.hpp"

namespace motortune::cli {

struct TuneFlags {
  struct NumberFlag {
    CLI::Option* option = nullptr;
    double value = 0.0;
    double TuneSpec::*field = nullptr;
    const SpecField* row = nullptr;  ///< the field table's row (tune_fields.hpp): help and domain
  };
  std::string spec_path;
  std::string tf;
  std::string anti_windup;
  std::vector<double> disturbance;
  std::vector<NumberFlag> numbers;
  TuneOptions options;
  int robust = 0;
  int tradeoff = 0;  ///< --tradeoff N: points of the noise/settling front written to gains.json
  CLI::Option* tf_option = nullptr;
  CLI::Option* anti_windup_option = nullptr;
  CLI::Option* disturbance_option = nullptr;
  std::string uncertainty;
  CLI::Option* uncertainty_option = nullptr;
  std::string target;  ///< --target NAME (presets.hpp): the spec's controller fields before --spec and the flags
  // Structure, loop and profile tracking (#13): --structure pid|cascade, --loop position|velocity,
  // --reference trapezoid:…|s-curve:…, --feedforward on|off.
  std::string structure, loop, reference, feedforward;
  CLI::Option* structure_option = nullptr;
  CLI::Option* loop_option = nullptr;
  CLI::Option* reference_option = nullptr;
  CLI::Option* feedforward_option = nullptr;
};

/// Registers the spec and search flags on `cmd`. `flags` must outlive the parse. With `log_flags_too`
/// (autotune) --horizon is --step-horizon and --sample-time is --controller-sample-time.
void add_tune_flags(CLI::App& cmd, TuneFlags& flags, bool log_flags_too = false);

/// The spec: defaults, then --spec FILE (skipped without `read_spec_file`: parse-only mode), then the
/// flags given. Validated (InvalidArgument).
TuneSpec build_spec(const TuneFlags& flags, bool read_spec_file = true);

/// The plant the tuning simulates: the model's, with --target's measurement delay added (and a note).
PlantModel tuning_plant(const TuneFlags& flags, const PlantModel& plant, std::string& notes);

/// The model's feedforward (feedforward.hpp), with σ from its "stddev" and "correlation" when it has them.
Feedforward model_feedforward(const io::ModelDocument& model, const std::string& model_path);

/// Whether the flag of a spec field was given on the command line.
bool flag_given(const TuneFlags& flags, double TuneSpec::*field);

/// The model's measurement (noise σ) into the spec unless --noise (or the spec file) set it; the
/// u_max check (InvalidArgument naming u_max, before any work); a note when the controller sample
/// time differs from the log's.
void apply_model_measurement(const TuneFlags& flags, const io::ModelDocument& model, TuneSpec& spec,
                             const std::string& model_path, std::string& notes);

/// The --robust count on its own (InvalidArgument when negative); prepare_robust starts with it.
void validate_robust_flag(const TuneFlags& flags);

/// With --robust N: draws the plants from the model's uncertainty into flags.options. Returns whether
/// the uncertainty had correlations; appends notes for the user. InvalidArgument without "stddev".
bool prepare_robust(TuneFlags& flags, const io::ModelDocument& model, const std::string& model_path,
                    std::string& notes);

/// The readable summary: tuned gains, spec vs achieved, margins, baselines.
void print_tune_summary(std::ostream& out, const std::string& model_path, const io::ModelDocument& model,
                        const TuneResult& result);

/// One line per missed requirement for stderr ("settling_time misses by 0.03 s; …").
std::string describe_misses(const TuneResult& result, const io::Units& units);

/// What tune and autotune add to a search: the diagnosis of an infeasible spec and, with --tradeoff N,
/// the front (both computed before anything is written).
struct TuneFollowUp {
  InfeasibilityDiagnosis diagnosis;
  std::vector<TradeoffPoint> tradeoff;
};
TuneFollowUp follow_up(const PlantModel& plant, const TuneSpec& spec, const TuneFlags& flags, const TuneResult& result);

/// gains.json: the result, plus "diagnosis" (infeasible) and "tradeoff" (--tradeoff).
nlohmann::json tuned_gains_json(const TuneResult& result, const TuneFlags& flags, bool correlated,
                                const TuneFollowUp& follow);

/// When the spec is not met: says which requirements miss and by how much on stderr, and the binding
/// trade-off, and returns the exit code for it (kExitInfeasible); kExitOk otherwise.
int report_infeasible(std::ostream& err, const TuneResult& result, const io::Units& units,
                      const InfeasibilityDiagnosis& diagnosis);

}  // namespace motortune::cli
