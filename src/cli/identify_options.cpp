#include "identify_options.hpp"

#include <cmath>

#include "motortune/error.hpp"
#include "motortune/format.hpp"
#include "motortune/io/identify_json.hpp"

namespace motortune::cli {
void add_identify_flags(CLI::App& cmd, IdentifyFlags& flags, bool with_u_max) {
  cmd.add_option("--friction", flags.friction,
                 "auto | none | coulomb | stiction | asymmetric (auto: none, coulomb and stiction fitted, the one "
                 "the log supports kept: lowest BIC, or best prediction of the --validate log)")
      ->capture_default_str();
  cmd.add_flag("--no-offset", flags.no_offset, "do not fit an input offset");
  // The field table's flagged rows (identify_fields.hpp). autotune takes --u-max from its tuning flags
  // (one value serves both stages), and names --horizon --fit-horizon (--horizon is the step run's).
  for (const IdentifyField& field : identify_fields()) {
    if (field.flag == nullptr) continue;
    std::string name = field.flag;
    if (name == "--u-max" && !with_u_max) continue;
    if (name == "--horizon" && !with_u_max) name = "--fit-horizon";
    const std::string help = std::string(field.help) + " " + field_help(field);
    CLI::Option* option = field.number != nullptr ? cmd.add_option(name, flags.values.*field.number, help)
                                                  : cmd.add_option(name, flags.values.*field.whole, help);
    flags.registered.emplace_back(&field, option);
  }
  cmd.add_option("--window", flags.window, "fit only START,END [s]")->delimiter(',')->expected(2);
  cmd.add_option("--validate-horizon", flags.validate_horizon,
                 "--validate: open-loop prediction horizon after each state window [s]; 0 = to the end of each stretch")
      ->capture_default_str();
  if (with_u_max) {
    // autotune takes these from its tuning flags of the same names (one value serves both stages).
    cmd.add_option("--counts-per-unit", flags.measurement.counts_per_unit,
                   "sensor quantization to record [counts per output unit] (default: detected from the log; 0 = none)");
    cmd.add_option("--noise", flags.measurement.noise_stddev,
                   "sensor noise sigma to record [output units] (default: from the fit's residual)");
  }
  cmd.add_option("--input-unit", flags.input_unit,
                 "unit name of the (scaled) input: V (a voltage drive), A (a current-controlled drive) or Nm (a "
                 "torque drive) decide the exports (tune --export); another name is recorded as given")->capture_default_str();
  cmd.add_option("--output-unit", flags.output_unit, "unit name of the (scaled) output")->capture_default_str();
}

IdentifyOptions identify_options(const IdentifyFlags& flags, const LogOptions& log) {
  IdentifyOptions options;
  if (!parse_friction_model(flags.friction, options.friction))
    throw InvalidArgument("--friction: '" + flags.friction + "' is not auto, none, coulomb, stiction or asymmetric");
  options.output_kind = log_output_kind(log);
  options.fit_offset = !flags.no_offset;
  for (const IdentifyField& field : identify_fields()) set_field(field, options, get_field(field, flags.values));
  // A flag outside its row's domain, named as typed (validate_options would name the option only).
  for (const auto& [field, option] : flags.registered)
    if (const std::string problem = field_problem(*field, get_field(*field, flags.values)); !problem.empty())
      throw InvalidArgument(option->get_name() + ": " + field->key + " " + problem);
  if (!std::isfinite(flags.validate_horizon) || flags.validate_horizon < 0.0)
    throw InvalidArgument("--validate-horizon must be finite and >= 0 (0 = to the end of each stretch)");
  const double counts = flags.measurement.counts_per_unit, noise = flags.measurement.noise_stddev;
  if (!std::isnan(counts) && !(std::isfinite(counts) && counts >= 0.0))
    throw InvalidArgument("--counts-per-unit must be finite and >= 0 (0 = no quantization)");
  if (!std::isnan(noise) && !(std::isfinite(noise) && noise >= 0.0))
    throw InvalidArgument("--noise must be finite and >= 0");
  if (!flags.window.empty()) {
    if (flags.window.size() != 2) throw InvalidArgument("--window takes START,END [s]");
    options.window_start = flags.window[0];
    options.window_end = flags.window[1];
  }
  return options;
}

io::Units identify_units(const IdentifyFlags& flags) {
  io::Units units;
  units.input = flags.input_unit;
  units.output = flags.output_unit;
  return units;
}

MeasurementModel identify_measurement(const std::vector<Experiment>& experiments, const IdentifyResult& result,
                                      const MeasurementOverrides& overrides) {
  std::vector<const std::vector<double>*> outputs, times;
  for (const Experiment& e : experiments) {
    outputs.push_back(&e.output);
    times.push_back(&e.time);
  }
  return estimate_measurement(outputs, result.residual_stddev, overrides, times);
}

nlohmann::json identified_model_json(const IdentifyResult& result, const MeasurementModel& measurement,
                                     const io::Units& units, const std::vector<std::string>& sources,
                                     const ValidationFigures* validation) {
  IdentifyResult recorded = result;
  // The tuner's sensor reads the position: a velocity log's lattice is recorded but not simulated.
  if (result.output_kind == OutputKind::kPosition) recorded.plant.counts_per_unit = measurement.counts_per_unit;
  nlohmann::json doc = io::identify_result_to_json(recorded, units, sources, validation);
  doc["measurement"] = io::measurement_to_json(measurement);
  return doc;
}

void print_measurement_summary(std::ostream& out, const MeasurementModel& m, const io::Units& units) {
  out << "measurement: ";
  if (m.quantum > 0.0)
    out << "quantum " << format_number(m.quantum, 6) << " " << units.output << " ("
        << format_number(m.counts_per_unit, 6) << " counts/" << units.output << ")";
  else
    out << "no quantization found";
  out << ", noise " << format_number(m.noise_stddev, 3) << " " << units.output << "\n  quantum: " << m.quantum_method
      << "\n  noise: " << m.noise_method << "\n";
}

IdentifyResult identify_validated(const std::vector<Experiment>& experiments, const std::vector<Experiment>& held_out,
                                  const IdentifyOptions& options, const IdentifyFlags& flags,
                                  ValidationFigures& validation) {
  if (held_out.empty()) return identify(experiments, options);
  ValidationOptions v;
  v.horizon = flags.validate_horizon;
  return identify(experiments, options, held_out, v, validation);
}

void print_identify_summary(std::ostream& out, const IdentifyResult& r, const ValidationFigures* validation) {
  out << "identified (" << to_string(r.friction)
      << (r.model_choice.candidates.empty() ? " friction, "
          : r.model_choice.criterion == "validation" ? " friction chosen by validation, "
                                                     : " friction chosen by BIC, ")
      << to_string(r.output_kind) << " output, " << r.fit.samples << " samples, " << r.fit.segments << " segments of "
      << format_number(r.fit.horizon, 3) << " s): " << to_string(r.status) << "\n";
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    out << "  " << r.names[i] << " = " << format_number(r.values[i], 6);
    if (std::isfinite(r.stddev[i])) out << " ± " << format_number(r.stddev[i], 2);
    if (i < r.stddev_source.size() && r.stddev_source[i] == StddevSource::kEmpirical && i < r.stddev_linearized.size() &&
        std::isfinite(r.stddev_linearized[i]))
      out << " (empirical; linearized " << format_number(r.stddev_linearized[i], 2) << ")";
    out << "\n";
  }
  out << "  delay = " << format_number(r.plant.delay, 6) << " s (" << r.delay_samples << " steps of "
      << format_number(r.delay_step, 3) << " s)\n";
  out << "fit: " << format_fixed(r.fit.nrmse_fit_percent, 2) << " % (rmse " << format_number(r.fit.rmse, 4) << ", "
      << r.iterations << " iterations)\n";
  if (validation) {
    const ValidationFigures& v = *validation;
    out << "validation: prediction rmse " << format_number(v.prediction_rmse, 4) << " ("
        << format_fixed(v.prediction_nrmse_percent, 2) << " %, open loop over "
        << (v.horizon > 0.0 ? format_number(v.horizon, 3) + " s" : std::string("each stretch")) << " from a "
        << format_number(v.state_window, 3) << " s state window, " << v.prediction_samples << " samples) vs fit rmse "
        << format_number(v.fit.rmse, 4) << " (" << format_fixed(v.fit.nrmse_fit_percent, 2)
        << " %, states refitted per " << format_number(v.fit.horizon, 3) << " s segment)\n";
    out << "  whiteness: Ljung-Box Q " << format_number(v.ljung_box_q, 4) << " over " << v.lags << " lags, p "
        << format_number(v.p_value, 3) << ", " << format_fixed(100.0 * v.outside_fraction, 0)
        << " % of the lags outside the noise band: " << v.verdict << "\n";
  }
  if (!r.model_choice.candidates.empty())
    out << "friction auto (" << r.model_choice.criterion << "): " << r.model_choice.reason << "\n";
  for (const Warning& w : r.warnings) out << "warning: " << w.message << "\n";
}

}  // namespace motortune::cli
