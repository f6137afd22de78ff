// motortune metrics — step-response figures (MATLAB stepinfo conventions) of a logged or simulated run.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "motortune/error.hpp"
#include "motortune/format.hpp"
#include "motortune/io/csv.hpp"
#include "motortune/io/files.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/metrics.hpp"

namespace motortune::cli {
namespace {

struct MetricsArgs {
  std::string log_path;
  std::string time_column = "time";  // the names `simulate` writes
  std::string reference_column = "reference";
  std::string output_column = "output";
  std::string input_column = "input";
  const CLI::Option* input_option = nullptr;
  double u_max = std::numeric_limits<double>::infinity();
  double settling_band = 0.02;
  std::string output_unit = "rad";
  std::string input_unit = "V";
  bool json = false;
};

bool same_name(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

constexpr NonFiniteText kNotAvailable{"n/a"};
std::string fmt(double value, int significant = 6) { return format_number(value, significant, kNotAvailable); }

// 1-based column of the time selector, for "FILE:LINE:COLUMN" messages.
std::size_t time_column_number(const io::CsvData& data, const std::string& selector) {
  for (std::size_t i = 0; i < data.header.size(); ++i)
    if (data.header[i] == data.numeric_names[0]) return i + 1;
  try {
    return static_cast<std::size_t>(std::stoul(selector));
  } catch (const std::exception&) {
    return 1;
  }
}

// Problems step_metrics would report as InvalidArgument are defects of the file here: name its lines.
void check_log(const io::CsvData& data, const std::string& time_selector) {
  if (data.rows() < 3)
    throw DataError(data.source + ": step metrics need at least 3 data rows (found " +
                    std::to_string(data.rows()) + ")");
  const std::vector<double>& t = data.numeric[0];
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1])) {
      throw DataError(data.source + ":" + std::to_string(data.line[i]) + ":" +
                      std::to_string(time_column_number(data, time_selector)) + ": " + data.numeric_names[0] +
                      " must be strictly increasing (" + fmt(t[i], 17) + " after " + fmt(t[i - 1], 17) + " on line " +
                      std::to_string(data.line[i - 1]) + ")");
    }
  }
}

void print_row(std::ostream& out, const std::string& label, const std::string& value) {
  char line[256];
  std::snprintf(line, sizeof line, "  %-26s %s\n", label.c_str(), value.c_str());
  out << line;
}

std::string with_unit(double value, const std::string& unit) {
  return std::isnan(value) ? std::string("n/a") : fmt(value) + " " + unit;
}

void run(const MetricsArgs& a, const Context& context) {
  if (std::isnan(a.u_max) || !(a.u_max > 0.0))
    throw InvalidArgument("--u-max must be > 0 (here " + fmt(a.u_max) + ")");
  if (!(a.settling_band > 0.0 && a.settling_band < 1.0))
    throw InvalidArgument("--settling-band must be in (0, 1) (here " + fmt(a.settling_band) + ")");
  if (context.parse_only) return;

  const std::string content = io::read_text_file(a.log_path, io::kMaxLogBytes);
  io::CsvRequest request;
  request.numeric = {a.time_column, a.reference_column, a.output_column};
  bool with_input = a.input_option->count() > 0;
  if (with_input) request.numeric.push_back(a.input_column);
  io::CsvData data = io::parse_csv(content, a.log_path, request);
  if (!with_input) {
    // The default input column is used when the log has it (simulate's logs do), skipped otherwise.
    for (const std::string& name : data.header) {
      if (same_name(name, a.input_column)) {
        with_input = true;
        request.numeric.push_back(a.input_column);
        data = io::parse_csv(content, a.log_path, request);
        break;
      }
    }
  }
  check_log(data, a.time_column);

  StepMetricsOptions options;
  options.u_max = a.u_max;
  options.settling_band = a.settling_band;
  const std::vector<double> no_input;
  const StepMetrics m = step_metrics(data.numeric[0], data.numeric[1], data.numeric[2],
                                     with_input ? data.numeric[3] : no_input, options);

  if (a.json) {
    nlohmann::json out = {{"rise_time", m.rise_time},
                          {"settling_time", m.settling_time},
                          {"overshoot_percent", m.overshoot_percent},
                          {"peak", m.peak},
                          {"peak_time", m.peak_time},
                          {"steady_state_error", m.steady_state_error},
                          {"iae", m.iae},
                          {"ise", m.ise},
                          {"itae", m.itae},
                          {"max_abs_input", m.max_abs_input},
                          {"saturated_fraction", m.saturated_fraction},
                          {"hold_input_stddev", m.hold_input_stddev},
                          {"hold_input_total_variation", m.hold_input_total_variation},
                          {"step_time", m.step_time},
                          {"initial_value", m.initial_value},
                          {"final_value", m.final_value},
                          {"notes", m.notes}};
    context.out() << io::dump_json(out);  // NaN → null
    flush_stdout(context);
    return;
  }

  const std::string& y = a.output_unit;
  context.out() << "step response of " << a.log_path << " (" << data.rows() << " samples; output '"
            << data.numeric_names[2] << "', reference '" << data.numeric_names[1] << "')\n";
  print_row(context.out(), "step at", with_unit(m.step_time, "s"));
  print_row(context.out(), "initial -> final value", fmt(m.initial_value) + " -> " + with_unit(m.final_value, y));
  print_row(context.out(),
            "rise time (" + fmt(100.0 * options.rise_low, 6) + "-" + fmt(100.0 * options.rise_high, 6) + " %)",
            with_unit(m.rise_time, "s"));
  print_row(context.out(), "settling time (" + fmt(100.0 * options.settling_band, 6) + " %)",
            with_unit(m.settling_time, "s"));
  print_row(context.out(), "overshoot", with_unit(m.overshoot_percent, "%"));
  print_row(context.out(), "peak", with_unit(m.peak, y) + (std::isnan(m.peak_time) ? "" : " at " + with_unit(m.peak_time, "s")));
  print_row(context.out(), "steady-state error", with_unit(m.steady_state_error, y));
  print_row(context.out(), "IAE", with_unit(m.iae, y + "*s"));
  print_row(context.out(), "ISE", with_unit(m.ise, y + "^2*s"));
  print_row(context.out(), "ITAE", with_unit(m.itae, y + "*s^2"));
  print_row(context.out(), "max |input|", with_input ? with_unit(m.max_abs_input, a.input_unit) : "n/a (no input column)");
  if (std::isfinite(a.u_max))
    print_row(context.out(), "saturated (|u| >= " + fmt(a.u_max) + ")",
              std::isnan(m.saturated_fraction)
                  ? "n/a"
                  : format_fixed(100.0 * m.saturated_fraction, 2, kNotAvailable) + " % of samples");
  if (with_input)
    print_row(context.out(), "input noise (second half)", "sigma " + with_unit(m.hold_input_stddev, a.input_unit) +
                                               ", total variation " +
                                               with_unit(m.hold_input_total_variation, a.input_unit + "/s"));
  for (const std::string& note : m.notes) context.out() << "note: " << note << "\n";
}

}  // namespace

void add_metrics_command(CLI::App& app, Context& context) {
  auto args = std::make_shared<MetricsArgs>();
  CLI::App* cmd = app.add_subcommand(
      "metrics",
      "Step-response metrics of a CSV log (rise/settling time, overshoot, error integrals, saturation), "
      "MATLAB stepinfo conventions.");
  cmd->add_option("log", args->log_path, "CSV log (e.g. written by `motortune simulate`)")->required();
  cmd->add_option("--time", args->time_column, "time column: header name or 1-based index")->capture_default_str();
  cmd->add_option("--reference", args->reference_column, "reference column")->capture_default_str();
  cmd->add_option("--output", args->output_column, "measured output column")->capture_default_str();
  args->input_option = cmd->add_option("--input", args->input_column,
                                       "controller output column (default 'input', used when present)");
  cmd->add_option("--u-max", args->u_max, "input limit for the saturated fraction [input units]");
  cmd->add_option("--settling-band", args->settling_band, "settling band, fraction of the change")
      ->capture_default_str();
  cmd->add_option("--output-unit", args->output_unit, "unit of the output column (for the table)")
      ->capture_default_str();
  cmd->add_option("--input-unit", args->input_unit, "unit of the input column (for the table)")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print the metrics as JSON (NaN as null)");
  cmd->callback([args, &context] { run(*args, context); });
}

}  // namespace motortune::cli
