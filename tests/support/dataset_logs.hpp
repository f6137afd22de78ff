// The bundled and shared datasets' logs as Experiments, read by io::read_logs as the command line reads
// them, with the columns and scales their README / SOURCE.txt give. `dir` is the folder of the
// datasets (MOTORTUNE_SOURCE_DIR "/datasets" or MOTORTUNE_SHARED_DATASETS).
#pragma once

#include <string>
#include <vector>

#include "motortune/error.hpp"
#include "motortune/io/log_reader.hpp"

namespace motortune::test_support {

/// datasets/FILE (time, input [V], output [rad]).
inline std::vector<Experiment> bundled_log(const std::string& dir, const std::string& file) {
  return io::read_logs({}, {dir + "/" + file});
}

/// frc-sysidopt-simple/sysid_data.csv: the runs of the `test` column named in `tests`, in that order.
inline std::vector<Experiment> frc_log(const std::string& dir, const std::vector<std::string>& tests) {
  const std::string path = dir + "/frc-sysidopt-simple/sysid_data.csv";
  io::LogSpec spec;
  spec.time = "t_s";
  spec.input = "voltage_V";
  spec.output = "position_rad";
  spec.segment = "test";
  const std::vector<Experiment> all = io::read_logs(spec, {path});
  std::vector<Experiment> kept;
  for (const std::string& test : tests) {
    const std::size_t before = kept.size();
    for (const Experiment& e : all)
      if (e.source == path + " [test=" + test + "]") kept.push_back(e);
    if (kept.size() == before) throw DataError(path + ": no test '" + test + "'");
  }
  return kept;
}

/// rob421-drive-pwm-steps/steps.csv: time in µs, 8-bit PWM on a 12 V supply, one motor's velocity
/// column (`column`, e.g. "vel1_in_per_s"; OutputKind::kVelocity).
inline std::vector<Experiment> rob421_log(const std::string& dir, const std::string& column) {
  io::LogSpec spec;
  spec.time = "t_us";
  spec.time_scale = 1e-6;
  spec.input = "pwm_cmd";
  spec.input_scale = 12.0 / 255.0;
  spec.output = column;
  spec.output_kind = OutputKind::kVelocity;
  return io::read_logs(spec, {dir + "/rob421-drive-pwm-steps/steps.csv"});
}

/// gkeiel-dc-motor-position/FILE: no time column (500 Hz), input % PWM (channel 4), angle in degrees
/// (channel 2) as rad.
inline std::vector<Experiment> gkeiel_log(const std::string& dir, const std::string& file) {
  io::LogSpec spec;
  spec.sample_time = 0.002;
  spec.input = "Channel 4";
  spec.output = "Channel 2";
  std::vector<Experiment> runs = io::read_logs(spec, {dir + "/gkeiel-dc-motor-position/" + file});
  // θ·π/180 in that order, not θ·(π/180) as --output-scale would: the last bit differs, and the
  // weakly determined closed-loop fit moves by up to 3 % (K 0.02711 vs 0.02709, σ(K) +3 %).
  for (Experiment& e : runs)
    for (double& y : e.output) y = y * 3.14159265358979323846 / 180.0;
  return runs;
}

}  // namespace motortune::test_support
